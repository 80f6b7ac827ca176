// The piling box's settings, geometry, soil bed, seeds and heap instrument, shared by our
// engine's PilingBox and the LIGGGHTS backend (rigs/piling_instrument.hpp).
#include "rigs/piling_instrument.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "media/overlay.hpp"
#include "media/png_io.hpp"
#include "particles/packing.hpp"
#include "render/scene_renderer.hpp"

namespace dem::rigs {

namespace {

const media::Color cSeedKey{0.10, 0.65, 0.15, 1.0};
const media::Color cSoilColour{0.55, 0.40, 0.25, 1.0};
const media::Color cBackground{1.0, 1.0, 1.0, 1.0};

/// Draws a fitted repose line (height = slope x + intercept over [fitFrom, fitTo], extended a
/// little) onto a photograph taken with `camera`.
void drawFit(media::Overlay& ov, const render::Camera& cam, const HeapProfile& h, double y, const media::LineStyle& st) {
  if (!std::isfinite(h.angleDeg)) return;
  const double ext = 0.15 * (h.fitTo - h.fitFrom);
  const double x0 = h.fitFrom - ext, x1 = h.fitTo + ext;
  auto a = cam.project(Vec3(x0, y, h.slope * x0 + h.intercept)).pixel;
  auto b = cam.project(Vec3(x1, y, h.slope * x1 + h.intercept)).pixel;
  ov.line({a.x(), a.y()}, {b.x(), b.y()}, st);
}

}  // namespace

double PilingSettings::settleSpeed() const { return std::max(stillSpeed, 0.02); }

std::expected<PilingSettings, std::string> pilingSettings(const ParamSet& p) {
  PilingSettings s;
  s.preset = p.text("run.preset");
  s.paper = s.preset == "paper";
  const bool paper = s.paper;
  s.bedKind = p.text("run.bed");
  if (s.bedKind == "live")
    return std::unexpected(std::string(
        "run.bed = live is not supported by piling_box yet (a live JKR + bond soil of the whole box is beyond the "
        "quick budget and not implemented); use run.bed = frozen (settled soil particles, fixed) or plane"));
  s.reps = static_cast<int>(p.integer("run.reps"));
  auto pick = [&](const std::string& key, double quick, double paperValue) {
    auto v = p.optionalReal(key);
    double value = v ? *v : (paper ? paperValue : quick);
    if (!v) s.presetValues[key] = value;
    return value;
  };
  PilingGeometry& g = s.g;
  g.length = pick("piling.box_length_m", 0.15, 0.30);
  g.depth = pick("piling.box_depth_m", 0.025, 0.06);
  g.height = pick("piling.box_height_m", 0.15, 0.20);
  g.chargeLength = pick("piling.charge_length_m", 0.05, 0.10);
  g.chargeHeight = pick("piling.charge_height_m", 0.05, 0.10);
  s.settleMaxS = pick("piling.settle_max_s", 0.5, 1.5);
  s.maxTimeS = pick("piling.max_time_s", 3.0, 5.0);
  g.bedLayers = static_cast<int>(p.integer("piling.bed_layers"));
  if (g.bedLayers == 0) {
    g.bedLayers = paper ? 3 : 1;
    s.presetValues["piling.bed_layers"] = g.bedLayers;
  }
  const std::string sides = p.text("piling.side_walls");
  g.smoothSides = sides == "preset" ? !paper : sides == "smooth";
  if (sides == "preset") s.presetValues["piling.side_walls"] = g.smoothSides ? "smooth" : "acrylic";
  if (g.chargeLength >= 0.8 * g.length)
    return std::unexpected(fmt::format("piling.charge_length_m = {} m must be below 0.8 x piling.box_length_m = {} m",
                                       g.chargeLength, 0.8 * g.length));
  if (2.2 * g.chargeHeight >= g.height)
    return std::unexpected(fmt::format("piling.charge_height_m = {} m: the loose fill needs 2.2 x that height, below "
                                       "piling.box_height_m = {} m",
                                       g.chargeHeight, g.height));
  s.lowF = p.real("fit.low_fraction");
  s.highF = p.real("fit.high_fraction");
  if (s.highF <= s.lowF)
    return std::unexpected(fmt::format("fit.high_fraction = {} must exceed fit.low_fraction = {}", s.highF, s.lowF));
  s.volumeSd = p.real("piling.volume_sd");
  s.restS = p.real("piling.rest_s");
  s.liftSpeed = p.real("piling.lift_speed_m_s");
  s.stillSpeed = p.real("piling.still_speed_m_s");
  s.pixel = p.real("camera.pixel_mm") * 1e-3;
  return s;
}

std::expected<PilingMaterials, std::string> pilingMaterials(const ParamSet& p, const std::filesystem::path& dataDir,
                                                            const PilingSettings& s) {
  auto seed = seedModel(p, dataDir);
  if (!seed) return std::unexpected(seed.error());
  auto db = loadMaterials(p, {seed->material, "soil"}, {"acrylic"});
  if (!db) return std::unexpected(db.error());
  PilingMaterials m{std::move(*seed), std::move(*db), {}, {}, {}, "acrylic"};
  m.seedMat = *m.db.material(m.seed.material);
  m.soilMat = *m.db.material("soil");
  m.names = {m.seed.material, "soil", "acrylic"};
  if (s.g.smoothSides) {
    // Frictionless side walls: the acrylic's elastic values and restitution, no friction.
    Material smooth = *m.db.material("acrylic");
    smooth.name = "acrylic_smooth";
    if (auto ok = m.db.setMaterial(smooth); !ok) return std::unexpected(ok.error());
    for (const auto& name : {m.seed.material, std::string("soil")}) {
      InteractionParams ip = *m.db.interaction(name, "acrylic");
      ip.staticFriction = 0.0;
      ip.rollingFriction = 0.0;
      if (auto ok = m.db.setInteraction(name, "acrylic_smooth", ip); !ok) return std::unexpected(ok.error());
    }
    m.names.push_back("acrylic_smooth");
    m.sideMaterial = "acrylic_smooth";
  }
  return m;
}

double PilingBed::chargeTop(const PilingGeometry& g) const { return plateBottom + 2.2 * g.chargeHeight; }

std::expected<PilingBed, std::string> pilingBed(const ParamSet& p, const PilingSettings& s, const PilingMaterials& m,
                                                int threads, Progress& progress) {
  PilingBed out;
  const PilingGeometry& g = s.g;
  if (s.bedKind == "frozen") {
    progress.note(fmt::format("piling_box: settling a frozen soil bed of {} layer(s) over {:.0f} x {:.0f} mm{}",
                              g.bedLayers, g.length * 1e3, g.depth * 1e3,
                              std::max(g.length, g.depth) > cBedTileMax ? fmt::format(" (in tiles of at most {:.0f} mm)", cBedTileMax * 1e3) : std::string()));
    auto b = prepareFrozenBed(Vec3(0, 0, 0), Vec3(g.length, g.depth, 0), m.soilMat, *m.db.interaction("soil", "soil"),
                              g.bedLayers, static_cast<std::uint64_t>(p.integer("run.random_seed")), threads);
    if (!b) return std::unexpected("soil bed: " + b.error());
    out.bed = std::move(*b);
    for (std::size_t i = 0; i < out.bed->centres.size(); ++i)
      out.top = std::max(out.top, out.bed->centres[i].z() + out.bed->radii[i]);
  }
  const double plateGap = out.bed ? 0.5e-3 : 0.3e-3;  // plate bottom above the highest soil point (m)
  out.plateBottom = out.top + plateGap;
  return out;
}

PilingPlate pilingPlate(const PilingGeometry& g, double plateBottom) {
  const double plateH = g.height - plateBottom;
  return {Vec3(g.chargeLength + 0.5 * g.plateThickness, 0.5 * g.depth, plateBottom + 0.5 * plateH),
          Vec3(0.5 * g.plateThickness, 0.5 * g.depth + 2e-3, 0.5 * plateH)};
}

double pilingTimeStep(const ParamSet& p, const WorldSettings& ws, double seedRayleigh, double allRayleigh) {
  const double dt = p.real("engine.time_step_s");
  if (dt != 0.0) return dt;
  return std::min(p.real("engine.time_step_fraction") * seedRayleigh, 0.99 * ws.maxStableFraction * allRayleigh);
}

double pilingViewHeight(const PilingGeometry& g, double plateBottom) {
  return std::min(g.height, 1.3 * (plateBottom + 2.2 * g.chargeHeight));
}

std::expected<PilingSeeds, std::string> pilingSeeds(const ParamSet& p, const PilingSettings& s,
                                                    const PilingMaterials& m, const PilingBed& bed, int rep) {
  const PilingGeometry& g = s.g;
  std::vector<particles::InsertionTemplate> templates;
  for (const auto& v : m.seed.variants) templates.push_back(particles::makeInsertionTemplate(v, m.seedMat.density));
  particles::InsertionOptions opt;
  opt.seed = static_cast<std::uint64_t>(p.integer("run.random_seed") + rep);
  opt.randomOrientation = p.text("seed.orientation") == "random";
  if (s.volumeSd > 0.0) opt.volumeScale = particles::truncatedAround(1.0, s.volumeSd, 3.0);
  opt.wallGap = 0.2e-3;
  opt.minGap = 0.2e-3;
  particles::BoxRegion region{Vec3(0.0, 0.0, bed.plateBottom + 1e-3),
                              Vec3(g.chargeLength, g.depth, bed.plateBottom + 1e-3 + 2.2 * g.chargeHeight)};
  const long long wanted = p.integer("piling.seed_count");
  // Settled at about 60 % solid fraction over the charge height = 27 % of the loose region.
  auto target = wanted > 0 ? particles::InsertionTarget::count(static_cast<std::size_t>(wanted))
                           : particles::InsertionTarget::bulkDensity(0.6 / 2.2 * m.seedMat.density);
  std::vector<particles::ObstacleSphere> obstacles;
  auto ins = particles::insertParticles(templates, region, target, opt, obstacles);
  if (!ins) return std::unexpected("seed insertion: " + ins.error());
  if (wanted > 0 && !ins->reached)
    return std::unexpected(fmt::format("piling.seed_count = {}: only {} seeds fit into the charging box ({})", wanted,
                                       ins->placements.size(), ins->message));
  PilingSeeds out;
  for (const auto& pl : ins->placements) {
    PilingSeed sd;
    sd.clump = templates[static_cast<std::size_t>(pl.templateIndex)].clump;
    for (auto& c : sd.clump.centres) c *= pl.scale;
    for (auto& rad : sd.clump.radii) {
      rad *= pl.scale;
      out.minRadius = std::min(out.minRadius, rad);
    }
    sd.pose = pl.pose;
    sd.templateIndex = pl.templateIndex;
    sd.scale = pl.scale;
    out.spheres += sd.clump.radii.size();
    out.seeds.push_back(std::move(sd));
  }
  return out;
}

std::expected<PilingReading, std::string> readPilingHeap(render::SceneRenderer& renderer, const PilingSettings& s,
                                                         const PilingBed& bed, const HeapSpheres& spheres,
                                                         std::size_t seedCount, const std::string& seedKind, int rep,
                                                         std::span<const WallView> walls) {
  const PilingGeometry& g = s.g;
  const double pixel = s.pixel;
  const double viewHeight = pilingViewHeight(g, bed.plateBottom);
  // Materials of the photograph: 0 = seed, 1 = soil; one body per sphere.
  const std::size_t n = spheres.centres.size();
  std::vector<BodyIndex> body(n);
  std::vector<MaterialId> material(n);
  for (std::size_t i = 0; i < n; ++i) {
    body[i] = static_cast<BodyIndex>(i);
    material[i] = spheres.seed[i] ? 0 : 1;
  }
  WorldView v;
  v.spheres = {spheres.centres, spheres.radii, body, material};
  v.walls = walls;
  render::Camera cam = render::Camera::frontView(
      Vec3(0.5 * g.length, 0.5 * g.depth, 0.5 * viewHeight), 1.0 / pixel,
      2 * static_cast<int>(std::ceil(0.5 * 1.04 * g.length / pixel)), 2 * static_cast<int>(std::ceil(0.5 * viewHeight / pixel)));
  render::RenderStyle photoStyle;
  photoStyle.colorMode = render::ColorMode::ByMaterial;
  photoStyle.materialColors = {cSeedKey, cSoilColour};
  photoStyle.background = cBackground;
  photoStyle.lighting = false;
  photoStyle.showWalls = false;
  photoStyle.cullHidden = false;
  auto photo = renderer.render(v, cam, photoStyle);
  if (!photo) return std::unexpected("renderer: " + photo.error());
  HeapFitSettings fit{.lowFraction = s.lowF, .highFraction = s.highF, .rightFlank = true};
  // Floor line a pixel above the highest soil point, so that soil never counts as heap.
  const double floorLine = bed.top + pixel;
  PilingReading r;
  r.image = profileFromImage(*photo, cam, media::toRgba8(cBackground), 60, floorLine, fit);

  // Truth: the same fit on the seed spheres.
  std::vector<Vec3> centres;
  std::vector<double> radii;
  for (std::size_t i = 0; i < n; ++i)
    if (spheres.seed[i]) {
      centres.push_back(spheres.centres[i]);
      radii.push_back(spheres.radii[i]);
    }
  r.particles = profileFromParticles(centres, radii, pixel, floorLine, fit);
  if (!std::isfinite(r.image.angleDeg) || !std::isfinite(r.particles.angleDeg))
    return std::unexpected(fmt::format("replicate {}: no heap flank to fit ({} boundary points in the photograph, {} "
                                       "fitted); more seeds (piling.seed_count) or a longer run may help",
                                       rep, r.image.boundary.size(), r.image.points));

  // The photograph with the fitted lines (instrument solid, truth dashed).
  r.annotated = *photo;
  {  // the overlay writes into the photograph when it goes out of scope
    media::Overlay ov(r.annotated);
    media::LineStyle solid{.color = {0.85, 0.1, 0.1, 1.0}, .width = 3.0, .dash = {}};
    media::LineStyle dashed{.color = {0.1, 0.2, 0.8, 1.0}, .width = 2.0, .dash = {8.0, 6.0}};
    drawFit(ov, cam, r.image, 0.0, solid);
    drawFit(ov, cam, r.particles, 0.0, dashed);
    auto f0 = cam.project(Vec3(0.0, 0.0, floorLine)).pixel, f1 = cam.project(Vec3(g.length, 0.0, floorLine)).pixel;
    ov.line({f0.x(), f0.y()}, {f1.x(), f1.y()}, {.color = {0.3, 0.3, 0.3, 1.0}, .width = 1.0, .dash = {3.0, 3.0}});
    std::vector<std::string> lines = {
        fmt::format("piling box, {} x {} seeds, replicate {}", seedCount, seedKind, rep),
        fmt::format("photograph: angle of repose = {:.2f} deg (red)", r.image.angleDeg),
        fmt::format("particles (truth): {:.2f} deg (blue, dashed)", r.particles.angleDeg),
        fmt::format("fit between {:.0f} % and {:.0f} % of the heap height", 100 * s.lowF, 100 * s.highF)};
    ov.textBox({10.0, 10.0}, lines, {.size = 16.0});
    ov.commit();
  }
  return r;
}

PilingOutputs::PilingOutputs(const std::filesystem::path& outDir, RigResult& result)
    : mOut(outDir), mResult(result), mProfile(outDir / "heap_profile.csv"), mSummary(outDir / "piling_replicates.csv") {
  mProfile << "replicate,source,x_m,height_m\n";
  mResult.files.push_back("heap_profile.csv");
  mSummary << "replicate,seeds,angle_image_deg,angle_particles_deg,r2_image,r2_particles,lift_time_s,end_time_s,still\n";
  mResult.files.push_back("piling_replicates.csv");
}

std::expected<nlohmann::json, std::string> PilingOutputs::record(int rep, const PilingReading& r, std::size_t seeds,
                                                                 double liftTime, double endTime, bool still,
                                                                 std::uint64_t randomSeed, const nlohmann::json& extraKeys) {
  std::string profile;
  for (const auto& pt : r.image.boundary) profile += fmt::format("{},image,{:.6e},{:.6e}\n", rep, pt.x(), pt.y());
  for (const auto& pt : r.particles.boundary) profile += fmt::format("{},particles,{:.6e},{:.6e}\n", rep, pt.x(), pt.y());
  const std::string summary = fmt::format("{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n", rep, seeds, r.image.angleDeg,
                                          r.particles.angleDeg, r.image.r2, r.particles.r2, liftTime, endTime, still);
  const std::string photoName = fmt::format("heap_photo_r{}.png", rep);
  if (auto ok = media::writePng(mOut / photoName, r.annotated); !ok) return std::unexpected("png: " + ok.error());
  nlohmann::json entry = {{"seeds", seeds},
                          {"angle_image_deg", r.image.angleDeg},
                          {"angle_particles_deg", r.particles.angleDeg},
                          {"r2_image", r.image.r2},
                          {"r2_particles", r.particles.r2},
                          {"fit_points_image", r.image.points},
                          {"fit_points_particles", r.particles.points},
                          {"fit_from_m", r.image.fitFrom},
                          {"fit_to_m", r.image.fitTo},
                          {"lift_time_s", liftTime},
                          {"end_time_s", endTime},
                          {"still", still},
                          {"random_seed", randomSeed}};
  for (const auto& [k, val] : extraKeys.items()) entry[k] = val;
  nlohmann::json rec = {{"instrument", r.image.angleDeg}, {"truth", r.particles.angleDeg}, {"profile_rows", profile},
                        {"summary_row", summary},        {"photo", photoName},           {"entry", std::move(entry)}};
  replay(rec);
  return rec;
}

bool PilingOutputs::replay(const nlohmann::json& rec) {
  try {
    const double instrument = rec.at("instrument").get<double>(), truth = rec.at("truth").get<double>();
    const auto profile = rec.at("profile_rows").get<std::string>(), summary = rec.at("summary_row").get<std::string>();
    const auto photo = rec.at("photo").get<std::string>();
    const nlohmann::json& entry = rec.at("entry");
    mResult.instrument.values.push_back(instrument);
    mResult.truth.values.push_back(truth);
    mProfile << profile;
    mSummary << summary;
    mProfile.flush();
    mSummary.flush();
    mResult.files.push_back(photo);
    mResult.extra["replicates"].push_back(entry);
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

void pilingResultExtras(RigResult& result, const PilingSettings& s, const PilingMaterials& m, const PilingBed& bed) {
  const PilingGeometry& g = s.g;
  result.extra["preset_values"] = s.presetValues;
  result.extra["geometry_m"] = {{"box_length", g.length},         {"box_depth", g.depth},
                                {"box_height", g.height},         {"charge_length", g.chargeLength},
                                {"charge_height", g.chargeHeight}, {"plate_thickness", g.plateThickness},
                                {"plate_bottom", bed.plateBottom}, {"side_walls", g.smoothSides ? "smooth" : "acrylic"}};
  result.extra["bed"] = {{"kind", s.bedKind},
                         {"layers", bed.bed ? g.bedLayers : 0},
                         {"top_m", bed.top},
                         {"surface_m", bed.bed ? bed.bed->surfaceZ : 0.0},
                         {"spheres", bed.bed ? bed.bed->centres.size() : 0},
                         {"tiles", bed.bed ? bed.bed->tiles : 0},
                         {"settle_time_s", bed.bed ? bed.bed->settleTime : 0.0}};
  nlohmann::json mats = nlohmann::json::object(), inter = nlohmann::json::object();
  for (const auto& n : m.names) {
    auto mt = *m.db.material(n);
    mats[n] = {{"density_kg_m3", mt.density}, {"shear_modulus_Pa", mt.shearModulus}, {"poisson", mt.poisson}};
  }
  for (std::size_t i = 0; i < m.names.size(); ++i)
    for (std::size_t j = i; j < m.names.size(); ++j) {
      auto ip = m.db.interaction(m.names[i], m.names[j]);
      if (!ip) continue;
      inter[m.names[i] + "-" + m.names[j]] = {{"restitution", ip->restitution},
                                              {"static_friction", ip->staticFriction},
                                              {"rolling_friction", ip->rollingFriction},
                                              {"jkr_surface_energy_J_m2", ip->surfaceEnergy}};
    }
  result.extra["materials"] = mats;
  result.extra["interactions"] = inter;
  result.extra["camera_pixel_mm"] = s.pixel * 1e3;
  result.extra["fit"] = {{"low_fraction", s.lowF}, {"high_fraction", s.highF}, {"flank", "right (+x)"}};
}

}  // namespace dem::rigs
