#pragma once
/// Seed kinds of the paper's Table 1 (shared/data/paper/seeds.csv) and their multi-sphere
/// templates (ellipsoid_fill.hpp), with the optional spread of the length-to-width ratio.
#include <expected>
#include <string>
#include <vector>

#include "dem/clump_template.hpp"
#include "particles/distributions.hpp"
#include "particles/ellipsoid_fill.hpp"

namespace dem::particles {

/// One row of Table 1 (SI units).
struct SeedSpec {
  std::string name;             ///< "soybean", "red_bean", "kidney_bean" (= material name)
  double moisturePct = 0.0;     ///< moisture content (unit: %)
  double length = 0.0;          ///< L (unit: m)
  double width = 0.0;           ///< W (unit: m)
  double thickness = 0.0;       ///< T (unit: m)
  double aspect = 0.0;          ///< mean L/W of the measured seeds (dimensionless)
  double aspectSd = 0.0;        ///< SD of L/W (dimensionless)
  double sphericityPct = 0.0;   ///< (unit: %)
  double density = 0.0;         ///< Table 1 density (unit: kg/m^3); Table 6 may differ (kidney bean)
  int spheres = 0;              ///< spheres in the paper's model (9, 9, 17)
};

/// Spread of the length-to-width ratio between seeds (Table 1's SD), switchable.
/// Seeds are represented by `variants` templates, one per equal-probability bin of
/// L/W ~ N(aspect, aspectSd) truncated at +-truncationSd SD; variant k has
/// L/W = (L0/W0) * s_k / aspect with s_k the bin's probability midpoint, the same thickness T,
/// and the same L*W (so the same ellipsoid volume). Drawing a variant uniformly per seed then
/// samples the (binned) distribution. With enabled = false (or variants = 1, or SD = 0) the
/// single template has Table 1's L, W, T.
struct AspectSpread {
  bool enabled = true;           ///< false = every seed has Table 1's L, W, T
  int variants = 5;              ///< number of templates (>= 1)
  double truncationSd = 2.0;     ///< truncation of the L/W normal (unit: SD, > 0)
};

/// The seed kinds read from a Table 1 CSV file.
class SeedCatalogue {
 public:
  /// Reads seeds.csv (header: seed, moisture_pct, L_mm, W_mm, T_mm, aspect_L_over_W, aspect_sd,
  /// sphericity_pct, density_kg_m3, spheres_in_model). Errors name the file, line and column.
  static std::expected<SeedCatalogue, std::string> load(const std::string& path);
  /// The catalogue of the shipped Table 1 file, SEEDLAB_SHARED_DIR/data/paper/seeds.csv given
  /// as `sharedDir` (e.g. "/work/shared").
  static std::expected<SeedCatalogue, std::string> loadDefault(const std::string& sharedDir);

  /// All kinds in file order.
  const std::vector<SeedSpec>& seeds() const { return mSeeds; }
  /// The spec of a kind, or an error listing the known kinds.
  std::expected<SeedSpec, std::string> find(const std::string& kind) const;

  /// The multi-sphere template of a kind: fillEllipsoid(L, W, T, nSpheres) with nSpheres = 0
  /// meaning Table 1's count; named after the kind; in its principal frame (x along L).
  std::expected<ClumpTemplate, std::string> seedTemplate(const std::string& kind, int nSpheres = 0,
                                                         const FillOptions& fill = {}) const;

  /// The L/W variants of a kind (see AspectSpread), each in its principal frame, named
  /// "<kind>_v<k>". One template if the spread is off.
  std::expected<std::vector<ClumpTemplate>, std::string> seedVariants(const std::string& kind,
                                                                      const AspectSpread& spread = {},
                                                                      int nSpheres = 0,
                                                                      const FillOptions& fill = {}) const;

  /// The (L, W, T) of the variants of `spec` (unit: m), L >= W >= T.
  static std::vector<Vec3> variantDimensions(const SeedSpec& spec, const AspectSpread& spread);

 private:
  std::vector<SeedSpec> mSeeds;
};

}  // namespace dem::particles
