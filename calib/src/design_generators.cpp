// Design generators. Every design is built in a fixed standard order so that a seed-free call
// gives the same table everywhere; the references for the constructions:
//  - Plackett & Burman (1946), "The design of optimum multifactorial experiments", Biometrika
//    33(4): cyclic generator rows for N = 12, 20, 24.
//  - Sylvester-Hadamard matrices for N = 8, 16 (H_2n = [H H; H -H]).
//  - Box & Behnken (1960), Technometrics 2(4): k = 3..5 from all factor pairs, k = 6 from six
//    3-factor blocks, k = 7 from the 7-block balanced incomplete block design (a Fano plane:
//    every pair of factors shares exactly one block).
//  - Montgomery, Design and Analysis of Experiments: fractional factorials and defining
//    relations (ch. 8), steepest ascent and central composite designs (ch. 11).
#include "calib/design_generators.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <set>

namespace dem::calib {

namespace {

Eigen::MatrixXd appendCentrePoints(const Eigen::MatrixXd& runs, int centrePoints) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(runs.rows() + centrePoints, runs.cols());
  out.topRows(runs.rows()) = runs;
  return out;
}

std::expected<void, std::string> checkCentrePoints(const char* what, int centrePoints) {
  if (centrePoints < 0 || centrePoints > 1000) {
    return std::unexpected(fmt::format("{}: centrePoints must be in [0, 1000], got {}", what, centrePoints));
  }
  return {};
}

// Runs of a 2^k full factorial in Yates order: bit j of the run index sets factor j high.
Eigen::MatrixXd twoLevelRuns(int k) {
  const Eigen::Index n = Eigen::Index{1} << k;
  Eigen::MatrixXd runs(n, k);
  for (Eigen::Index r = 0; r < n; ++r) {
    for (int j = 0; j < k; ++j) runs(r, j) = ((r >> j) & 1) != 0 ? 1.0 : -1.0;
  }
  return runs;
}

// A generator "D=ABC" / "E = -A*B*D" parsed to (target letter, sign, base letters).
struct ParsedGenerator {
  char target = 'A';
  int sign = 1;
  std::string letters;
};

std::expected<ParsedGenerator, std::string> parseGenerator(const std::string& text) {
  std::string s;
  for (char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '*') s += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  const auto eq = s.find('=');
  if (eq != 1 || s.size() < 3 || !std::isalpha(static_cast<unsigned char>(s[0]))) {
    return std::unexpected(fmt::format("generator '{}': expected the form D=ABC or E=-ABD", text));
  }
  ParsedGenerator g;
  g.target = s[0];
  std::size_t pos = 2;
  if (s[pos] == '-' || s[pos] == '+') {
    g.sign = s[pos] == '-' ? -1 : 1;
    ++pos;
  }
  std::set<char> letters;
  for (; pos < s.size(); ++pos) {
    if (!std::isalpha(static_cast<unsigned char>(s[pos]))) {
      return std::unexpected(fmt::format("generator '{}': '{}' is not a factor letter", text, s[pos]));
    }
    if (!letters.insert(s[pos]).second) {
      return std::unexpected(fmt::format("generator '{}': letter '{}' repeated", text, s[pos]));
    }
  }
  if (letters.empty()) return std::unexpected(fmt::format("generator '{}': no factor letters after '='", text));
  if (letters.count(g.target) != 0) {
    return std::unexpected(fmt::format("generator '{}': the generated factor appears on the right side", text));
  }
  g.letters.assign(letters.begin(), letters.end());
  return g;
}

DefiningWord multiply(const DefiningWord& a, const DefiningWord& b) {
  std::string out;
  std::set_symmetric_difference(a.letters.begin(), a.letters.end(), b.letters.begin(), b.letters.end(),
                                std::back_inserter(out));
  return DefiningWord{a.sign * b.sign, out};
}

// Sylvester-Hadamard matrix of order n (a power of two).
Eigen::MatrixXd sylvester(int n) {
  Eigen::MatrixXd h = Eigen::MatrixXd::Ones(1, 1);
  while (h.rows() < n) {
    const Eigen::Index m = h.rows();
    Eigen::MatrixXd next(2 * m, 2 * m);
    next << h, h, h, -h;
    h = next;
  }
  return h;
}

}  // namespace

std::expected<Design, std::string> fullFactorial2(std::vector<Factor> factors, int centrePoints) {
  const int k = static_cast<int>(factors.size());
  if (k < 1 || k > 20) return std::unexpected(fmt::format("full factorial 2^k: k must be in [1, 20], got {}", k));
  if (auto ok = checkCentrePoints("full factorial 2^k", centrePoints); !ok) return std::unexpected(ok.error());
  return makeDesign(fmt::format("Full factorial 2^{}", k), std::move(factors),
                    appendCentrePoints(twoLevelRuns(k), centrePoints));
}

std::expected<Design, std::string> fullFactorial3(std::vector<Factor> factors) {
  const int k = static_cast<int>(factors.size());
  if (k < 1 || k > 12) return std::unexpected(fmt::format("full factorial 3^k: k must be in [1, 12], got {}", k));
  Eigen::Index n = 1;
  for (int j = 0; j < k; ++j) n *= 3;
  Eigen::MatrixXd runs(n, k);
  for (Eigen::Index r = 0; r < n; ++r) {
    Eigen::Index rest = r;
    for (int j = 0; j < k; ++j) {
      runs(r, j) = static_cast<double>(rest % 3) - 1.0;
      rest /= 3;
    }
  }
  return makeDesign(fmt::format("Full factorial 3^{}", k), std::move(factors), std::move(runs));
}

std::expected<Design, std::string> fractionalFactorial(std::vector<Factor> factors,
                                                       const std::vector<std::string>& generators, int centrePoints) {
  const int k = static_cast<int>(factors.size());
  const int p = static_cast<int>(generators.size());
  if (k < 2 || k > 26) return std::unexpected(fmt::format("fractional factorial: k must be in [2, 26], got {}", k));
  if (p < 1 || p >= k) {
    return std::unexpected(fmt::format("fractional factorial: need 1 <= p < k generators, got p = {} for k = {}", p, k));
  }
  if (auto ok = checkCentrePoints("fractional factorial", centrePoints); !ok) return std::unexpected(ok.error());
  const int base = k - p;
  if (base > 20) return std::unexpected(fmt::format("fractional factorial: k - p must be <= 20, got {}", base));
  const Eigen::MatrixXd baseRuns = twoLevelRuns(base);
  Eigen::MatrixXd runs(baseRuns.rows(), k);
  runs.leftCols(base) = baseRuns;
  for (int g = 0; g < p; ++g) {
    auto parsed = parseGenerator(generators[static_cast<std::size_t>(g)]);
    if (!parsed) return std::unexpected(parsed.error());
    const char expected = static_cast<char>('A' + base + g);
    if (parsed->target != expected) {
      return std::unexpected(fmt::format("generator '{}': generator {} must define factor {} (the factors after the "
                                         "{} base factors, in order)",
                                         generators[static_cast<std::size_t>(g)], g + 1, expected, base));
    }
    Eigen::VectorXd col = Eigen::VectorXd::Constant(runs.rows(), static_cast<double>(parsed->sign));
    for (char c : parsed->letters) {
      const int j = c - 'A';
      if (j >= base) {
        return std::unexpected(fmt::format("generator '{}': letter {} is not a base factor (A..{})",
                                           generators[static_cast<std::size_t>(g)], c, static_cast<char>('A' + base - 1)));
      }
      col = col.cwiseProduct(runs.col(j));
    }
    runs.col(base + g) = col;
  }
  std::string gens;
  for (const auto& g : generators) gens += (gens.empty() ? "" : ", ") + g;
  return makeDesign(fmt::format("Fractional factorial 2^({}-{}) [{}]", k, p, gens), std::move(factors),
                    appendCentrePoints(runs, centrePoints));
}

std::expected<std::vector<DefiningWord>, std::string> definingRelation(const std::vector<std::string>& generators) {
  std::vector<DefiningWord> words;
  for (const auto& text : generators) {
    auto g = parseGenerator(text);
    if (!g) return std::unexpected(g.error());
    std::string letters = g->letters + g->target;
    std::sort(letters.begin(), letters.end());
    words.push_back(DefiningWord{g->sign, letters});
  }
  if (words.size() > 20) return std::unexpected(std::string("defining relation: at most 20 generators"));
  std::vector<DefiningWord> relation;
  const std::size_t combos = std::size_t{1} << words.size();
  for (std::size_t mask = 1; mask < combos; ++mask) {
    DefiningWord w{1, ""};
    for (std::size_t i = 0; i < words.size(); ++i) {
      if ((mask >> i) & 1U) w = multiply(w, words[i]);
    }
    relation.push_back(w);
  }
  return relation;
}

std::vector<DefiningWord> aliasesOf(const std::string& effect, const std::vector<DefiningWord>& relation) {
  std::string e = effect;
  std::sort(e.begin(), e.end());
  std::vector<DefiningWord> out;
  for (const auto& w : relation) out.push_back(multiply(DefiningWord{1, e}, w));
  return out;
}

std::expected<Design, std::string> plackettBurman(std::vector<Factor> factors, int runs, int centrePoints) {
  const int k = static_cast<int>(factors.size());
  if (auto ok = checkCentrePoints("Plackett-Burman", centrePoints); !ok) return std::unexpected(ok.error());
  Eigen::MatrixXd m;
  if (runs == 8 || runs == 16) {
    m = sylvester(runs).rightCols(runs - 1);
  } else if (runs == 12 || runs == 20 || runs == 24) {
    // Plackett & Burman (1946), first rows of the cyclic designs.
    const std::string gen = runs == 12   ? "++-+++---+-"
                            : runs == 20 ? "++--++++-+-+----++-"
                                         : "+++++-+-++--++--+-+----";
    const int c = runs - 1;
    m.resize(runs, c);
    for (int i = 0; i < c; ++i) {
      for (int j = 0; j < c; ++j) {
        m(i, j) = gen[static_cast<std::size_t>(((j - i) % c + c) % c)] == '+' ? 1.0 : -1.0;
      }
    }
    m.row(c).setConstant(-1.0);
  } else {
    return std::unexpected(fmt::format("Plackett-Burman: runs must be 8, 12, 16, 20 or 24, got {}", runs));
  }
  if (k < 1 || k > runs - 1) {
    return std::unexpected(fmt::format("Plackett-Burman N = {}: factors must be in [1, {}], got {}", runs, runs - 1, k));
  }
  return makeDesign(fmt::format("Plackett-Burman N={}", runs), std::move(factors),
                    appendCentrePoints(m.leftCols(k), centrePoints));
}

std::expected<Design, std::string> boxBehnken(std::vector<Factor> factors, int centrePoints) {
  const int k = static_cast<int>(factors.size());
  if (auto ok = checkCentrePoints("Box-Behnken", centrePoints); !ok) return std::unexpected(ok.error());
  std::vector<std::vector<int>> blocks;
  if (k >= 3 && k <= 5) {
    for (int i = 0; i < k; ++i) {
      for (int j = i + 1; j < k; ++j) blocks.push_back({i, j});
    }
  } else if (k == 6) {
    blocks = {{0, 1, 3}, {1, 2, 4}, {2, 3, 5}, {0, 3, 4}, {1, 4, 5}, {0, 2, 5}};
  } else if (k == 7) {
    blocks = {{0, 1, 3}, {1, 2, 4}, {2, 3, 5}, {3, 4, 6}, {0, 4, 5}, {1, 5, 6}, {0, 2, 6}};
  } else {
    return std::unexpected(fmt::format("Box-Behnken: k must be in [3, 7], got {}", k));
  }
  Eigen::Index n = 0;
  for (const auto& b : blocks) n += Eigen::Index{1} << b.size();
  Eigen::MatrixXd runs = Eigen::MatrixXd::Zero(n + centrePoints, k);
  Eigen::Index r = 0;
  for (const auto& b : blocks) {
    const Eigen::MatrixXd sub = twoLevelRuns(static_cast<int>(b.size()));
    for (Eigen::Index s = 0; s < sub.rows(); ++s, ++r) {
      for (std::size_t t = 0; t < b.size(); ++t) runs(r, b[t]) = sub(s, static_cast<Eigen::Index>(t));
    }
  }
  return makeDesign(fmt::format("Box-Behnken k={} ({} centre points)", k, centrePoints), std::move(factors),
                    std::move(runs));
}

std::expected<Design, std::string> centralComposite(std::vector<Factor> factors, const CcdOptions& options) {
  const int k = static_cast<int>(factors.size());
  if (k < 2 || k > 10) return std::unexpected(fmt::format("central composite: k must be in [2, 10], got {}", k));
  if (auto ok = checkCentrePoints("central composite", options.centrePoints); !ok) return std::unexpected(ok.error());
  double alpha = 1.0;
  switch (options.alphaKind) {
    case CcdAlpha::Rotatable: alpha = std::pow(std::ldexp(1.0, k), 0.25); break;
    case CcdAlpha::FaceCentred: alpha = 1.0; break;
    case CcdAlpha::Spherical: alpha = std::sqrt(static_cast<double>(k)); break;
    case CcdAlpha::Custom:
      if (!(options.alpha > 0.0 && std::isfinite(options.alpha))) {
        return std::unexpected(fmt::format("central composite: custom alpha must be > 0, got {}", options.alpha));
      }
      alpha = options.alpha;
      break;
  }
  const Eigen::MatrixXd corners = twoLevelRuns(k);
  Eigen::MatrixXd runs = Eigen::MatrixXd::Zero(corners.rows() + 2 * k + options.centrePoints, k);
  runs.topRows(corners.rows()) = corners;
  for (int j = 0; j < k; ++j) {
    runs(corners.rows() + 2 * j, j) = -alpha;
    runs(corners.rows() + 2 * j + 1, j) = alpha;
  }
  return makeDesign(fmt::format("Central composite k={} alpha={:.4g} ({} centre points)", k, alpha,
                                options.centrePoints),
                    std::move(factors), std::move(runs));
}

std::expected<Design, std::string> steepestAscentPath(std::vector<Factor> factors,
                                                      const std::vector<double>& linearCoefficients, double stepCoded,
                                                      int steps, bool descend) {
  const auto k = factors.size();
  if (k == 0 || linearCoefficients.size() != k) {
    return std::unexpected(fmt::format("steepest ascent: need one coefficient per factor ({} factors, {} coefficients)",
                                       k, linearCoefficients.size()));
  }
  if (!(stepCoded > 0.0 && std::isfinite(stepCoded))) {
    return std::unexpected(fmt::format("steepest ascent: stepCoded must be > 0, got {}", stepCoded));
  }
  if (steps < 1 || steps > 1000) return std::unexpected(fmt::format("steepest ascent: steps must be in [1, 1000], got {}", steps));
  double bMax = 0.0;
  for (double b : linearCoefficients) bMax = std::max(bMax, std::abs(b));
  if (!(bMax > 0.0) || !std::isfinite(bMax)) {
    return std::unexpected(std::string("steepest ascent: coefficients must be finite and not all zero"));
  }
  const double direction = descend ? -1.0 : 1.0;
  Eigen::MatrixXd runs(steps + 1, static_cast<Eigen::Index>(k));
  for (int s = 0; s <= steps; ++s) {
    for (std::size_t j = 0; j < k; ++j) {
      runs(s, static_cast<Eigen::Index>(j)) = direction * s * stepCoded * linearCoefficients[j] / bMax;
    }
  }
  return makeDesign(descend ? "Path of steepest descent" : "Path of steepest ascent", std::move(factors),
                    std::move(runs));
}

std::expected<Design, std::string> steepestAscentPath(const ResponseSurface& surface, double stepCoded, int steps,
                                                      bool descend) {
  const Eigen::VectorXd g = surface.gradient(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(surface.factors.size())));
  return steepestAscentPath(surface.factors, std::vector<double>(g.data(), g.data() + g.size()), stepCoded, steps,
                            descend);
}

std::expected<Design, std::string> explicitPath(std::vector<std::string> names, const std::vector<double>& start,
                                                const std::vector<double>& step, int steps) {
  if (names.empty() || start.size() != names.size() || step.size() != names.size()) {
    return std::unexpected(fmt::format("explicit path: need one start and one step per factor ({} names, {} starts, "
                                       "{} steps)", names.size(), start.size(), step.size()));
  }
  if (steps < 2 || steps > 1000) return std::unexpected(fmt::format("explicit path: steps must be in [2, 1000], got {}", steps));
  std::vector<Factor> factors;
  for (std::size_t j = 0; j < names.size(); ++j) {
    if (step[j] == 0.0 || !std::isfinite(step[j]) || !std::isfinite(start[j])) {
      return std::unexpected(fmt::format("explicit path: factor '{}' needs a finite non-zero step", names[j]));
    }
    factors.push_back(Factor{names[j], start[j], start[j] + step[j]});
  }
  Eigen::MatrixXd natural(steps, static_cast<Eigen::Index>(names.size()));
  for (int i = 0; i < steps; ++i) {
    for (std::size_t j = 0; j < names.size(); ++j) natural(i, static_cast<Eigen::Index>(j)) = start[j] + i * step[j];
  }
  return designFromNatural("Path of steepest ascent (explicit)", std::move(factors), natural);
}

std::expected<Design, std::string> singleFactorSweep(std::string name, const std::vector<double>& levels, int replicates) {
  if (levels.size() < 2) return std::unexpected(fmt::format("sweep '{}': need at least 2 levels, got {}", name, levels.size()));
  if (replicates < 1 || replicates > 1000) {
    return std::unexpected(fmt::format("sweep '{}': replicates must be in [1, 1000], got {}", name, replicates));
  }
  for (double v : levels) {
    if (!std::isfinite(v)) return std::unexpected(fmt::format("sweep '{}': levels must be finite", name));
  }
  const auto [lo, hi] = std::minmax_element(levels.begin(), levels.end());
  if (*lo == *hi) return std::unexpected(fmt::format("sweep '{}': levels must not all be equal", name));
  Factor f{name, *lo, *hi};
  Eigen::MatrixXd natural(static_cast<Eigen::Index>(levels.size()) * replicates, 1);
  Eigen::Index r = 0;
  for (double v : levels) {
    for (int rep = 0; rep < replicates; ++rep) natural(r++, 0) = v;
  }
  return designFromNatural(fmt::format("Single-factor sweep of {}", name), {f}, natural);
}

}  // namespace dem::calib
