#pragma once
/// Ready-made inputs for insertParticles: the paper's soil (six shapes, shape mix, normal
/// distribution of volume) and a seed kind (Table 1 template with its L/W variants).
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include "particles/distributions.hpp"
#include "particles/packing.hpp"
#include "particles/seed_catalogue.hpp"
#include "particles/soil_shapes.hpp"

namespace dem::particles {

/// Templates plus the per-particle volume scale, to pass to insertParticles (set
/// InsertionOptions::volumeScale = set.volumeScale).
struct ParticleSet {
  std::vector<InsertionTemplate> templates;
  std::optional<TruncatedNormal> volumeScale;  ///< V / V_template; none = fixed size
};

/// The soil: one template per shape with a non-zero weight (weight = its mix weight), each at
/// the reference size cbrt(mean of size^3), and volumeScale = (size^3 / mean) ~ the truncated
/// normal of VolumeSizeDistribution divided by its mean, so every particle's size (by
/// `size.measure`) lies in [minSize, maxSize] and its volume is normally distributed (truncated).
/// `density` (kg/m^3) must be the soil material's; `material` is copied to the placements.
std::expected<ParticleSet, std::string> soilParticleSet(const ShapeMix& mix = {},
                                                        const VolumeSizeDistribution& size = {},
                                                        double density = 1950.0, int material = 0);

/// A seed kind: its L/W variants (equal weights) at Table 1 size, optionally with a volume
/// scale distribution (the paper generates seeds "with a normal distribution of the volume"
/// but gives no spread; none = Table 1 size). `density` (kg/m^3) should be Table 6's.
std::expected<ParticleSet, std::string> seedParticleSet(const SeedCatalogue& catalogue, const std::string& kind,
                                                        double density, const AspectSpread& spread = {},
                                                        std::optional<TruncatedNormal> volumeScale = std::nullopt,
                                                        int nSpheres = 0, int material = 0);

}  // namespace dem::particles
