// Design: coded runs plus factors; CSV round trip.
//
// The CSV keeps both natural and coded values so a reader needs no side file; fromCsv() rebuilds
// each factor's low/high from two rows with different coded values and checks the linear map on
// every row, so a hand-edited file with inconsistent columns is rejected rather than silently
// re-coded.
#include "calib/design.hpp"

#include "csv_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace dem::calib {

Factor Factor::fromCentreStep(std::string name, double centre, double step) {
  return Factor{std::move(name), centre - step, centre + step};
}

Eigen::MatrixXd Design::natural() const {
  Eigen::MatrixXd out = coded;  // a column without a factor (malformed design) stays coded
  const Eigen::Index k = std::min(coded.cols(), static_cast<Eigen::Index>(factors.size()));
  for (Eigen::Index j = 0; j < k; ++j) {
    for (Eigen::Index i = 0; i < coded.rows(); ++i) {
      out(i, j) = factors[static_cast<std::size_t>(j)].toNatural(coded(i, j));
    }
  }
  return out;
}

int Design::centrePointCount() const {
  int count = 0;
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    if (coded.row(i).cwiseAbs().maxCoeff() < 1e-12) ++count;
  }
  return count;
}

void Design::randomiseRunOrder(std::uint64_t seed) {
  runOrder.resize(static_cast<std::size_t>(runCount()));
  std::iota(runOrder.begin(), runOrder.end(), 0);
  std::mt19937_64 engine(seed);
  // Fisher-Yates with rejection sampling: std::shuffle and uniform_int_distribution are not
  // specified bit-for-bit by the standard, mt19937_64 is.
  for (std::size_t i = runOrder.size(); i > 1; --i) {
    const std::uint64_t bound = i;
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % bound;
    std::uint64_t draw = engine();
    while (draw >= limit) draw = engine();
    std::swap(runOrder[i - 1], runOrder[static_cast<std::size_t>(draw % bound)]);
  }
}

std::string Design::toCsv() const {
  std::string out = "run,std_order";
  for (const auto& f : factors) out += "," + f.name;
  for (const auto& f : factors) out += "," + f.name + "_coded";
  out += "\n";
  const Eigen::MatrixXd nat = natural();
  std::vector<int> order = runOrder;
  if (order.size() != static_cast<std::size_t>(runCount())) {
    order.resize(static_cast<std::size_t>(runCount()));
    std::iota(order.begin(), order.end(), 0);
  }
  for (std::size_t r = 0; r < order.size(); ++r) {
    const int row = order[r];
    out += fmt::format("{},{}", r + 1, row + 1);
    for (Eigen::Index j = 0; j < coded.cols(); ++j) out += fmt::format(",{:.17g}", nat(row, j));
    for (Eigen::Index j = 0; j < coded.cols(); ++j) out += fmt::format(",{:.17g}", coded(row, j));
    out += "\n";
  }
  return out;
}

std::expected<Design, std::string> Design::fromCsv(const std::string& csvText) {
  auto table = detail::parseCsv(csvText);
  if (!table) return std::unexpected(table.error());
  const auto& header = table->header;
  if (header.size() < 4 || header[0] != "run" || header[1] != "std_order" || (header.size() - 2) % 2 != 0) {
    return std::unexpected(std::string(
        "design CSV: header must be run,std_order,<factor names...>,<factor names>_coded..."));
  }
  const std::size_t k = (header.size() - 2) / 2;
  for (std::size_t j = 0; j < k; ++j) {
    if (header[2 + k + j] != header[2 + j] + "_coded") {
      return std::unexpected(fmt::format("design CSV: column {} is '{}', expected '{}_coded'", 3 + k + j,
                                         header[2 + k + j], header[2 + j]));
    }
  }
  const std::size_t n = table->rows.size();
  if (n == 0) return std::unexpected(std::string("design CSV: no runs"));
  Eigen::MatrixXd nat(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(k));
  Eigen::MatrixXd cod(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(k));
  std::vector<int> stdOrder(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& row = table->rows[i];
    if (row.size() != header.size()) {
      return std::unexpected(fmt::format("design CSV: line {} has {} fields, header has {}", i + 2, row.size(),
                                         header.size()));
    }
    auto so = detail::parseNumber(row[1]);
    if (!so || *so < 1 || *so > static_cast<double>(n) || std::floor(*so) != *so) {
      return std::unexpected(fmt::format("design CSV: line {}: std_order '{}' must be an integer in [1, {}]", i + 2,
                                         row[1], n));
    }
    stdOrder[i] = static_cast<int>(*so) - 1;
    for (std::size_t j = 0; j < k; ++j) {
      auto a = detail::parseNumber(row[2 + j]);
      auto c = detail::parseNumber(row[2 + k + j]);
      if (!a || !c) {
        return std::unexpected(fmt::format("design CSV: line {}: non-numeric value in column '{}'", i + 2,
                                           header[2 + j]));
      }
      nat(stdOrder[i], static_cast<Eigen::Index>(j)) = *a;
      cod(stdOrder[i], static_cast<Eigen::Index>(j)) = *c;
    }
  }
  std::vector<bool> seen(n, false);
  for (int s : stdOrder) {
    if (seen[static_cast<std::size_t>(s)]) {
      return std::unexpected(fmt::format("design CSV: std_order {} appears twice", s + 1));
    }
    seen[static_cast<std::size_t>(s)] = true;
  }
  Design design;
  design.kind = "from CSV";
  design.coded = cod;
  design.runOrder = stdOrder;
  for (std::size_t j = 0; j < k; ++j) {
    const auto col = static_cast<Eigen::Index>(j);
    Eigen::Index i0 = 0;
    Eigen::Index i1 = -1;
    for (Eigen::Index i = 0; i < cod.rows(); ++i) {
      if (std::abs(cod(i, col) - cod(i0, col)) > 1e-9) { i1 = i; break; }
    }
    if (i1 < 0) {
      return std::unexpected(fmt::format(
          "design CSV: factor '{}' has a single coded level, so its low/high cannot be recovered", header[2 + j]));
    }
    const double slope = (nat(i1, col) - nat(i0, col)) / (cod(i1, col) - cod(i0, col));
    const double centre = nat(i0, col) - slope * cod(i0, col);
    Factor f{header[2 + j], centre - slope, centre + slope};
    for (Eigen::Index i = 0; i < cod.rows(); ++i) {
      const double expect = f.toNatural(cod(i, col));
      if (std::abs(expect - nat(i, col)) > 1e-9 * std::max({1.0, std::abs(expect), std::abs(slope)})) {
        return std::unexpected(fmt::format(
            "design CSV: factor '{}': natural and coded values are not one linear map (std_order {})",
            header[2 + j], i + 1));
      }
    }
    design.factors.push_back(std::move(f));
  }
  return design;
}

std::expected<Design, std::string> makeDesign(std::string kind, std::vector<Factor> factors, Eigen::MatrixXd coded) {
  if (static_cast<Eigen::Index>(factors.size()) != coded.cols()) {
    return std::unexpected(fmt::format("design '{}': {} factors but {} columns", kind, factors.size(), coded.cols()));
  }
  for (const auto& f : factors) {
    if (!(std::isfinite(f.low) && std::isfinite(f.high)) || f.low == f.high) {
      return std::unexpected(fmt::format("design '{}': factor '{}' needs finite low != high (got {} and {})", kind,
                                         f.name, f.low, f.high));
    }
  }
  Design d;
  d.kind = std::move(kind);
  d.factors = std::move(factors);
  d.coded = std::move(coded);
  d.runOrder.resize(static_cast<std::size_t>(d.coded.rows()));
  std::iota(d.runOrder.begin(), d.runOrder.end(), 0);
  return d;
}

std::expected<Design, std::string> designFromNatural(std::string kind, std::vector<Factor> factors,
                                                     const Eigen::MatrixXd& natural) {
  if (static_cast<Eigen::Index>(factors.size()) != natural.cols()) {
    return std::unexpected(fmt::format("design '{}': {} factors but {} columns", kind, factors.size(), natural.cols()));
  }
  Eigen::MatrixXd coded(natural.rows(), natural.cols());
  for (Eigen::Index j = 0; j < natural.cols(); ++j) {
    for (Eigen::Index i = 0; i < natural.rows(); ++i) {
      coded(i, j) = factors[static_cast<std::size_t>(j)].toCoded(natural(i, j));
    }
  }
  return makeDesign(std::move(kind), std::move(factors), std::move(coded));
}

std::expected<Design, std::string> replicateDesign(const Design& design, int replicates) {
  if (replicates < 1 || replicates > 1000) {
    return std::unexpected(fmt::format("replicate design: replicates must be in [1, 1000], got {}", replicates));
  }
  Eigen::MatrixXd coded(design.coded.rows() * replicates, design.coded.cols());
  for (int c = 0; c < replicates; ++c) coded.middleRows(c * design.coded.rows(), design.coded.rows()) = design.coded;
  return makeDesign(replicates == 1 ? design.kind : fmt::format("{} x {} replicates", design.kind, replicates),
                    design.factors, std::move(coded));
}

}  // namespace dem::calib
