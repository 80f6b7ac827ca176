// The tilting box's settings, box motion, walls and seed layout, shared by our engine's
// TiltingBox and the LIGGGHTS backend (rigs/tilt_instrument.hpp).
#include "rigs/tilt_instrument.hpp"

#include <algorithm>
#include <fstream>
#include <numbers>
#include <random>

#include <fmt/format.h>

namespace dem::rigs {

namespace {
constexpr double cDeg = std::numbers::pi / 180.0;
}  // namespace

std::expected<TiltSettings, std::string> tiltSettings(const ParamSet& p) {
  TiltSettings s;
  s.paper = p.text("run.preset") == "paper";
  const bool paper = s.paper;
  s.rateDeg = p.optionalReal("tilt.rate_deg_s").value_or(paper ? 1.0 : 2.0);
  s.boxLength = p.optionalReal("tilt.box_length_m").value_or(paper ? 0.2 : 0.08);
  s.boxWidth = p.optionalReal("tilt.box_width_m").value_or(paper ? 0.15 : 0.08);
  s.startDeg = p.optionalReal("tilt.start_deg").value_or(paper ? 0.0 : 15.0);
  s.maxDeg = p.real("tilt.max_deg");
  if (s.startDeg >= s.maxDeg)
    return std::unexpected(fmt::format("tilt.start_deg = {} must be below tilt.max_deg = {}", s.startDeg, s.maxDeg));
  s.seeds = static_cast<int>(p.integer("tilt.seeds"));
  s.threshold = p.real("tilt.threshold_m");
  s.inclinometerResolution = p.real("tilt.inclinometer_resolution_deg");
  s.settleTime = p.real("tilt.settle_s");
  s.fps = p.real("camera.fps");
  s.pixel = s.boxLength / static_cast<double>(p.integer("camera.width"));
  s.flatClump = p.text("tilt.check_body") == "flat_clump";
  return s;
}

BoxMotion tiltBoxMotion(const TiltSettings& s) {
  BoxMotion box;
  box.pivot = Vec3(-0.5 * s.boxLength, 0.0, 0.0);
  box.theta0 = s.startDeg * cDeg;
  box.rate = s.rateDeg * cDeg;
  return box;
}

std::array<std::pair<Vec3, Vec3>, 4> tiltBoxSides(const TiltSettings& s) {
  const double boxL = s.boxLength, boxW = s.boxWidth;
  const double wallH = cTiltWallHeight, wallT = cTiltWallThickness;
  const Vec3 centre = tiltBoxCentre(s);
  return {{
      {centre + Vec3(-0.5 * boxL - 0.5 * wallT, 0, 0.5 * wallH), Vec3(0.5 * wallT, 0.5 * boxW + wallT, 0.5 * wallH)},
      {centre + Vec3(0.5 * boxL + 0.5 * wallT, 0, 0.5 * wallH), Vec3(0.5 * wallT, 0.5 * boxW + wallT, 0.5 * wallH)},
      {centre + Vec3(0, -0.5 * boxW - 0.5 * wallT, 0.5 * wallH), Vec3(0.5 * boxL, 0.5 * wallT, 0.5 * wallH)},
      {centre + Vec3(0, 0.5 * boxW + 0.5 * wallT, 0.5 * wallH), Vec3(0.5 * boxL, 0.5 * wallT, 0.5 * wallH)},
  }};
}

void applyTiltCheckBody(const ParamSet& p, const TiltSettings& s, SeedModel& seed) {
  if (!s.flatClump) return;
  const double r = 0.5 * p.real("seed.diameter_m");
  seed.variants = {ClumpTemplate{"flat_clump", {Vec3(-r, -r, 0), Vec3(r, -r, 0), Vec3(-r, r, 0), Vec3(r, r, 0)},
                                 {r, r, r, r}}};
  seed.minRadius = r;
  seed.length = 4 * r;
}

std::expected<TiltGrid, std::string> tiltGrid(const TiltSettings& s, const SeedModel& seed) {
  TiltGrid g;
  const int nSeeds = s.seeds;
  const double boxL = s.boxLength, boxW = s.boxWidth;
  g.spacing = 1.6 * seed.length;
  const double spacing = g.spacing;
  g.cols = std::max(1, std::min(nSeeds, static_cast<int>(std::floor((boxW - spacing) / spacing)) + 1));
  g.rows = (nSeeds + g.cols - 1) / g.cols;
  if (g.rows * spacing > 0.8 * boxL)
    return std::unexpected(fmt::format("tilt.seeds = {} seeds of {:.1f} mm do not fit on a {:.0f} x {:.0f} mm box; "
                                       "enlarge tilt.box_length_m / tilt.box_width_m",
                                       nSeeds, seed.length * 1e3, boxL * 1e3, boxW * 1e3));
  return g;
}

std::vector<TiltSeedPose> tiltSeedLayout(const ParamSet& p, const TiltSettings& s, const TiltGrid& g,
                                         const SeedModel& seed, int rep, double bedTop) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(p.integer("run.random_seed") + rep));
  std::uniform_real_distribution<double> yawDist(0.0, 2.0 * std::numbers::pi);
  const bool randomYaw = p.text("seed.orientation") == "random";
  const Vec3 boxCentre = tiltBoxCentre(s);
  const int nSeeds = s.seeds, cols = g.cols, rows = g.rows;
  const double spacing = g.spacing;
  std::vector<TiltSeedPose> out;
  for (int i = 0; i < nSeeds; ++i) {
    const int row = i / cols, col = i % cols;
    const int inRow = std::min(cols, nSeeds - row * cols);
    const double yB = (col - 0.5 * (inRow - 1)) * spacing;
    const double xB = boxCentre.x() + (row - 0.5 * (rows - 1)) * spacing;
    TiltSeedPose sp;
    sp.tpl = &seed.variants[static_cast<std::size_t>(rng() % seed.variants.size())];
    sp.yaw = randomYaw ? yawDist(rng) : 0.0;
    const Mat3 qB = Eigen::AngleAxisd(sp.yaw, Vec3::UnitZ()).toRotationMatrix();
    double lowest = 1e300;
    for (std::size_t k = 0; k < sp.tpl->centres.size(); ++k)
      lowest = std::min(lowest, (qB * sp.tpl->centres[k]).z() - sp.tpl->radii[k]);
    sp.local.linear() = qB;
    sp.local.translation() = Vec3(xB, yB, bedTop + 1e-4 - lowest);
    out.push_back(sp);
  }
  return out;
}

nlohmann::json tiltDetectionTheory(const TiltSettings& s, double mu) {
  return {{"note", "after gross slip at theta_s a sliding seed accelerates as g (cos + mu sin) theta' t, so it covers the "
                   "threshold s after t = (6 s / (g (cos + mu sin) theta'))^(1/3): the reading lags by theta' t"},
          {"expected_lag_deg",
           s.rateDeg * std::cbrt(6.0 * s.threshold /
                                 (9.81 * (std::cos(std::atan(mu)) + mu * std::sin(std::atan(mu))) * s.rateDeg * cDeg))}};
}

std::expected<void, std::string> writeTiltCsv(const std::filesystem::path& path, std::size_t seeds,
                                              const std::vector<std::vector<double>>& rows) {
  std::ofstream csv(path);
  if (!csv) return std::unexpected(fmt::format("cannot write '{}'", path.string()));
  csv << "t_s,angle_true_deg,angle_inclinometer_deg";
  for (std::size_t k = 0; k < seeds; ++k) csv << ",disp_seed" << k << "_m";
  csv << "\n";
  for (const auto& row : rows) {
    for (std::size_t k = 0; k < row.size(); ++k) csv << (k ? "," : "") << fmt::format("{:.6g}", row[k]);
    csv << "\n";
  }
  if (!csv) return std::unexpected(fmt::format("cannot write '{}'", path.string()));
  return {};
}

}  // namespace dem::rigs
