#pragma once
/// The two baselines the issue compares on the paper's data: the naive one, whose parameters are
/// the directly measured values, and the paper's fudged calibration. Both are per seed kind,
/// stored in Model::baseParams as {"per_seed": {"soybean": {"materials.seed_soil.restitution":
/// ..., "materials.seed_soil.static_friction": ..., "materials.seed_soil.rolling_friction": ...}}}
/// for the rig adapter to apply to the runs of that seed.
#include <expected>
#include <filesystem>
#include <string>

#include "gap/effects.hpp"
#include "gap/lab_data.hpp"

namespace dem::gap {

/// The naive baseline: seed-soil restitution = the drop tower's apparent e; static friction =
/// the tilting box's tan(theta); rolling friction from the ramp by the energy balance of a seed
/// rolling with a constant resistance torque mu_r R N (impact and sliding neglected):
/// m g L sin(a) = mu_r m g (L cos(a) + S), i.e. mu_r = L sin(a) / (L cos(a) + S), a = 45 deg,
/// L = inclineLengthMm. Seeds missing a rig get no value for that parameter.
Model naiveBaseline(const LabDataSet& lab, double inclineLengthMm = 100.0);

/// The paper's calibrated ("fudged") parameters from lab_measurements.json: restitution 0.25
/// for every seed, the per-seed static and rolling friction of its calibration.
std::expected<Model, std::string> paperCalibratedBaseline(const std::filesystem::path& labMeasurementsJson);

}  // namespace dem::gap
