#include "particles/particle_sets.hpp"

#include <cmath>

#include <fmt/format.h>

namespace dem::particles {

std::expected<ParticleSet, std::string> soilParticleSet(const ShapeMix& mix, const VolumeSizeDistribution& size,
                                                        double density, int material) {
  if (auto ok = mix.validate(); !ok) return std::unexpected(ok.error());
  if (!(density > 0.0)) return std::unexpected(fmt::format("soil set: density = {} must be > 0 (kg/m^3)", density));
  auto q = size.cubeDistribution();
  if (!q) return std::unexpected(q.error());
  const double ref = std::cbrt(q->mean);
  ParticleSet set;
  for (std::size_t k = 0; k < cSoilShapeCount; ++k) {
    if (mix.weights[k] <= 0.0) continue;
    auto t = soilTemplate(cSoilShapes[k], ref, size.measure);
    if (!t) return std::unexpected(t.error());
    set.templates.push_back(makeInsertionTemplate(*t, density, mix.weights[k], material));
  }
  set.volumeScale = TruncatedNormal{1.0, q->sd / q->mean, q->lo / q->mean, q->hi / q->mean};
  return set;
}

std::expected<ParticleSet, std::string> seedParticleSet(const SeedCatalogue& catalogue, const std::string& kind,
                                                        double density, const AspectSpread& spread,
                                                        std::optional<TruncatedNormal> volumeScale, int nSpheres,
                                                        int material) {
  if (!(density > 0.0)) return std::unexpected(fmt::format("seed set: density = {} must be > 0 (kg/m^3)", density));
  if (volumeScale) {
    if (auto ok = volumeScale->validate(); !ok) return std::unexpected("seed set: volumeScale: " + ok.error());
    if (!(volumeScale->lo > 0.0) && volumeScale->sd > 0.0)
      return std::unexpected("seed set: volumeScale.lo must be > 0 (a volume ratio)");
  }
  auto variants = catalogue.seedVariants(kind, spread, nSpheres);
  if (!variants) return std::unexpected(variants.error());
  ParticleSet set;
  for (const ClumpTemplate& t : *variants) set.templates.push_back(makeInsertionTemplate(t, density, 1.0, material));
  set.volumeScale = volumeScale;
  return set;
}

}  // namespace dem::particles
