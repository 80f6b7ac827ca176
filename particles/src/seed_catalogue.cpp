// Table 1 loader and seed templates. The CSV is tiny and fixed-schema, so it is read here
// with a strict column check rather than through a general CSV library.
#include "particles/seed_catalogue.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace dem::particles {
namespace {

constexpr std::array<const char*, 10> cColumns{"seed",          "moisture_pct",    "L_mm",
                                               "W_mm",          "T_mm",            "aspect_L_over_W",
                                               "aspect_sd",     "sphericity_pct",  "density_kg_m3",
                                               "spheres_in_model"};

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::expected<double, std::string> parseNumber(const std::string& s) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
    return std::unexpected(fmt::format("'{}' is not a number", s));
  return v;
}

}  // namespace

std::expected<SeedCatalogue, std::string> SeedCatalogue::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::unexpected(fmt::format("{}: cannot open the seed table", path));
  std::string line;
  if (!std::getline(in, line)) return std::unexpected(fmt::format("{}: empty file", path));
  const auto header = splitCsv(line);
  if (header.size() != cColumns.size() || !std::equal(header.begin(), header.end(), cColumns.begin()))
    return std::unexpected(fmt::format("{}:1: header must be '{}'", path, fmt::join(cColumns, ",")));
  SeedCatalogue cat;
  int lineNo = 1;
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = splitCsv(line);
    if (cells.size() != cColumns.size())
      return std::unexpected(fmt::format("{}:{}: expected {} columns, found {}", path, lineNo, cColumns.size(),
                                         cells.size()));
    std::array<double, 10> v{};
    for (std::size_t k = 1; k < cells.size(); ++k) {
      auto x = parseNumber(cells[k]);
      if (!x) return std::unexpected(fmt::format("{}:{}: column '{}': {}", path, lineNo, cColumns[k], x.error()));
      v[k] = *x;
    }
    SeedSpec s;
    s.name = cells[0];
    s.moisturePct = v[1];
    s.length = v[2] * 1e-3;
    s.width = v[3] * 1e-3;
    s.thickness = v[4] * 1e-3;
    s.aspect = v[5];
    s.aspectSd = v[6];
    s.sphericityPct = v[7];
    s.density = v[8];
    s.spheres = static_cast<int>(std::lround(v[9]));
    auto bad = [&](const char* col, const char* range) {
      return std::unexpected(fmt::format("{}:{}: seed '{}': column '{}' must be {}", path, lineNo, s.name, col, range));
    };
    if (s.name.empty()) return bad("seed", "a non-empty name");
    if (!(s.thickness > 0.0)) return bad("T_mm", "> 0");
    if (!(s.width >= s.thickness)) return bad("W_mm", ">= T_mm");
    if (!(s.length >= s.width)) return bad("L_mm", ">= W_mm");
    if (!(s.aspect > 0.0)) return bad("aspect_L_over_W", "> 0");
    if (!(s.aspectSd >= 0.0)) return bad("aspect_sd", ">= 0");
    if (!(s.density > 0.0)) return bad("density_kg_m3", "> 0");
    if (s.spheres < 1 || std::abs(v[9] - s.spheres) > 1e-9) return bad("spheres_in_model", "an integer >= 1");
    cat.mSeeds.push_back(s);
  }
  if (cat.mSeeds.empty()) return std::unexpected(fmt::format("{}: no seed rows", path));
  return cat;
}

std::expected<SeedCatalogue, std::string> SeedCatalogue::loadDefault(const std::string& sharedDir) {
  return load(sharedDir + "/data/paper/seeds.csv");
}

std::expected<SeedSpec, std::string> SeedCatalogue::find(const std::string& kind) const {
  for (const SeedSpec& s : mSeeds)
    if (s.name == kind) return s;
  std::vector<std::string> names;
  for (const SeedSpec& s : mSeeds) names.push_back(s.name);
  return std::unexpected(fmt::format("unknown seed kind '{}' (known: {})", kind, fmt::join(names, ", ")));
}

std::expected<ClumpTemplate, std::string> SeedCatalogue::seedTemplate(const std::string& kind, int nSpheres,
                                                                      const FillOptions& fill) const {
  auto spec = find(kind);
  if (!spec) return std::unexpected(spec.error());
  auto t = fillEllipsoid(spec->length, spec->width, spec->thickness, nSpheres > 0 ? nSpheres : spec->spheres, fill);
  if (!t) return std::unexpected(fmt::format("seed '{}': {}", kind, t.error()));
  t->name = kind;
  return t;
}

std::vector<Vec3> SeedCatalogue::variantDimensions(const SeedSpec& spec, const AspectSpread& spread) {
  if (!spread.enabled || spread.variants <= 1 || spec.aspectSd <= 0.0)
    return {Vec3(spec.length, spec.width, spec.thickness)};
  const TruncatedNormal dist = truncatedAround(spec.aspect, spec.aspectSd, spread.truncationSd);
  const double area = spec.length * spec.width;
  const double ratio0 = spec.length / spec.width;
  std::vector<Vec3> out;
  for (double s : dist.binMidpoints(spread.variants)) {
    const double ratio = ratio0 * s / spec.aspect;
    Vec3 d(std::sqrt(area * ratio), std::sqrt(area / ratio), spec.thickness);
    std::sort(d.data(), d.data() + 3, std::greater<>());  // a slim variant may have W < T
    out.push_back(d);
  }
  return out;
}

std::expected<std::vector<ClumpTemplate>, std::string> SeedCatalogue::seedVariants(const std::string& kind,
                                                                                    const AspectSpread& spread,
                                                                                    int nSpheres,
                                                                                    const FillOptions& fill) const {
  auto spec = find(kind);
  if (!spec) return std::unexpected(spec.error());
  if (spread.variants < 1 || !(spread.truncationSd > 0.0))
    return std::unexpected(fmt::format("aspect spread: variants = {} must be >= 1 and truncationSd = {} > 0",
                                       spread.variants, spread.truncationSd));
  std::vector<ClumpTemplate> out;
  const auto dims = variantDimensions(*spec, spread);
  for (std::size_t k = 0; k < dims.size(); ++k) {
    auto t = fillEllipsoid(dims[k].x(), dims[k].y(), dims[k].z(), nSpheres > 0 ? nSpheres : spec->spheres, fill);
    if (!t) return std::unexpected(fmt::format("seed '{}' variant {}: {}", kind, k, t.error()));
    t->name = dims.size() == 1 ? kind : fmt::format("{}_v{}", kind, k);
    out.push_back(std::move(*t));
  }
  return out;
}

}  // namespace dem::particles
