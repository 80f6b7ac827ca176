// Teaching demos: a FilmDirector that composes demo.mp4 around the rig's own film while the
// rig runs (title cards when the film begins, a banner and the rig's label on every frame, a
// result card after executeRun returns with the result).
#include "rigs/demo.hpp"

#include <chrono>
#include <map>

#include <fmt/format.h>

#include "media/overlay.hpp"
#include "media/png_io.hpp"
#include "media/video_writer.hpp"
#include "rig_film.hpp"
#include "rigs/run_pipeline.hpp"

namespace dem::rigs {

namespace fs = std::filesystem;

namespace {

const std::vector<DemoScript>& scripts() {
  static const std::vector<DemoScript> s = {
      {"drop_tower",
       "Drop tower: seed-soil restitution",
       {{"The apparatus", {"A seed is dropped from the height H1 onto the soil box", "and bounces off the soil."}},
        {"The instrument", {"A high-speed camera films the seed from the side;", "the tracker finds the seed in each frame",
                            "and the highest point after the first bounce is H2."}},
        {"The number", {"e = sqrt(H2 / H1)", "the rebound height over the drop height gives", "the apparent restitution coefficient."}}},
       nlohmann::json::object()},
      {"tilting_box",
       "Tilting soil box: seed-soil static friction",
       {{"The apparatus", {"Seeds lie on the soil in a box that is tilted", "slowly and uniformly about one axis."}},
        {"The instrument", {"An inclinometer reads the tilt angle;", "a slip detector watches the seeds and stops", "the tilt when they begin to slide."}},
        {"The number", {"mu = tan(theta)", "the tilt angle at slip gives the apparent", "static friction coefficient."}}},
       // Kidney beans: a soybean laid on the flat quick bed can roll into a rest and never slip
       // up to 60 deg (README, tilt sweeps), which would end the demo without a number.
       {{"run.seed_kind", "kidney_bean"}}},
      {"ramp_45",
       "45 degree ramp: seed-soil rolling friction",
       {{"The apparatus", {"A seed is released at the top of a 45 degree,", "100 mm incline and rolls out onto the soil."}},
        {"The instrument", {"A rest detector waits until the seed has stopped;", "a ruler reads its horizontal distance S", "from the foot of the incline."}},
        {"The number", {"S is compared with the lab's distance:", "more rolling friction, shorter S."}}},
       nlohmann::json::object()},
      {"direct_shear",
       "ZJ direct shear box: soil shear strength",
       {{"The apparatus", {"Soil in a split ring is pressed by a normal load", "and the lower half is sheared at constant speed."}},
        {"The instrument", {"A servo holds the normal load; a load cell reads", "the shear force against the displacement."}},
        {"The number", {"The peak shear stress at each normal load;", "tau = c + sigma tan(phi) gives the cohesion c", "and the friction angle phi."}}},
       // Three loads on a 20 x 10 mm sample (about 180 particles) sheared 3 mm at 0.05 m/s, so
       // that the demo fits its two minutes; the film (first load) runs 20 times slowed down.
       {{"shear.diameter_m", 0.02},
        {"shear.height_m", 0.01},
        {"shear.speed_m_s", 0.05},
        {"shear.displacement_m", 0.003},
        {"shear.normal_loads_kPa", {50.0, 100.0, 200.0}},
        {"shear.settle_max_s", 0.08},
        {"shear.consolidation_max_s", 0.1},
        {"video.slowmo", 20.0}}},
      {"piling_box",
       "Piling box: seed-soil angle of repose",
       {{"The apparatus", {"Seeds settle in a charging box on the soil;", "the insert plate is lifted at 0.5 m/s", "and the seeds flow out into a heap."}},
        {"The instrument", {"A front camera photographs the still heap;", "the heap's upper boundary is traced in the image."}},
        {"The number", {"A straight line fitted to the heap's flank", "(between 20 % and 80 % of its height)", "gives the angle of repose."}}},
       nlohmann::json{{"piling.seed_count", 120}, {"piling.max_time_s", 2.5}, {"piling.rest_s", 0.2}}},
      {"sphere_drop",
       "Sphere drop: a closed-form check",
       {{"The apparatus", {"A single sphere falls from the height H1", "onto a rigid plane and bounces."}},
        {"The instrument", {"A camera samples the sphere's lowest point", "at its frame rate; the highest point after", "the bounce is H2."}},
        {"The number", {"e = sqrt(H2 / H1)", "for a sphere on a plane this is exactly", "the restitution coefficient of the contact."}}},
       nlohmann::json::object()},
  };
  return s;
}

const media::Color cCardBackground{0.08, 0.16, 0.28, 1.0};
const media::Color cWhite{1.0, 1.0, 1.0, 1.0};

/// Composes demo.mp4: cards when the rig's film begins, captioned frames, the result card.
class DemoComposer final : public FilmDirector {
 public:
  DemoComposer(const DemoScript& script, fs::path path, double cardSeconds)
      : mScript(script), mPath(std::move(path)), mCardSeconds(cardSeconds) {}

  void filmBegins(int width, int height, int fps) override {
    mWidth = width;
    mHeight = height;
    mFps = fps;
    if (auto ok = mWriter.open(mPath, width, height, fps); !ok) throw std::runtime_error("demo video: " + ok.error());
    writeCard(titleCard(), mCardSeconds);
    for (std::size_t i = 0; i < mScript.cards.size(); ++i) writeCard(textCard(mScript.cards[i], i), mCardSeconds);
  }

  void filmFrame(const media::Image& frame, const std::string& label, double simTime) override {
    media::Image img = frame;
    caption(img, label, simTime);
    write(img);
    ++mRigFrames;
    if (mRigFrames == 1 || mRigFrames % 10 == 0) mMiddle = img;
  }

  void filmEnds(const media::Image& frame, const std::string& caption) override {
    mLast = frame;
    mClosing = caption;
    media::Image img = frame;
    {
      media::Overlay ov(img);
      ov.banner(mScript.title, caption);
    }
    mEnd = img;
  }

  bool begun() const { return mWriter.isOpen(); }

  /// The result card over the dimmed last frame; closes the video.
  std::expected<void, std::string> finish(const RigResult& r, double seconds) {
    media::Image card = mLast.valid() ? mLast : media::Image::filled(mWidth, mHeight, media::toRgba8(cCardBackground));
    {
      media::Overlay ov(card);
      ov.rectangle({0, 0}, mWidth, mHeight, {0.05, 0.08, 0.15, 0.72});
      const double s = mHeight / 720.0;
      ov.text({0.5 * mWidth, 0.22 * mHeight}, "The result", {.size = 44 * s, .color = cWhite, .bold = true, .anchor = media::Anchor::Centre});
      std::string unit = r.unit == "1" ? "" : " " + r.unit;
      std::vector<std::string> lines = {
          fmt::format("instrument: {} = {:.4g}{}", r.quantity, r.instrument.mean(), unit),
          fmt::format("truth (engine state): {:.4g}{}", r.truth.mean(), unit),
      };
      if (!mClosing.empty()) lines.push_back(mClosing);
      lines.insert(lines.end(), r.readingNotes.begin(), r.readingNotes.end());
      double y = 0.38 * mHeight;
      for (const auto& l : lines) {
        ov.text({0.5 * mWidth, y}, l, {.size = 30 * s, .color = cWhite, .anchor = media::Anchor::Centre});
        y += 60 * s;
      }
      ov.text({0.5 * mWidth, 0.88 * mHeight}, fmt::format("preset {}, one replicate; seedlab demo {}", r.preset, mScript.rig),
              {.size = 20 * s, .color = {0.8, 0.85, 0.9, 1.0}, .anchor = media::Anchor::Centre});
    }
    mResult = card;
    writeCard(card, seconds);
    return mWriter.close();
  }

  long long frames() const { return mFrames; }
  long long rigFrames() const { return mRigFrames; }
  const media::Image& middle() const { return mEnd.valid() ? mEnd : mMiddle; }
  const media::Image& resultCard() const { return mResult; }

 private:
  void write(const media::Image& img) {
    if (auto ok = mWriter.write(img); !ok) throw std::runtime_error("demo video: " + ok.error());
    ++mFrames;
  }
  void writeCard(const media::Image& img, double seconds) {
    const int n = std::max(1, static_cast<int>(std::lround(seconds * mFps)));
    for (int i = 0; i < n; ++i) write(img);
  }
  media::Image titleCard() const {
    auto img = media::Image::filled(mWidth, mHeight, media::toRgba8(cCardBackground));
    media::Overlay ov(img);
    const double s = mHeight / 720.0;
    ov.text({0.5 * mWidth, 0.42 * mHeight}, mScript.title, {.size = 48 * s, .color = cWhite, .bold = true, .anchor = media::Anchor::Centre});
    ov.text({0.5 * mWidth, 0.58 * mHeight}, "a virtual apparatus of seedlab",
            {.size = 26 * s, .color = {0.8, 0.85, 0.9, 1.0}, .anchor = media::Anchor::Centre});
    ov.commit();
    return img;
  }
  media::Image textCard(const DemoCard& c, std::size_t index) const {
    auto img = media::Image::filled(mWidth, mHeight, media::toRgba8(cCardBackground));
    media::Overlay ov(img);
    const double s = mHeight / 720.0;
    ov.text({0.08 * mWidth, 0.18 * mHeight}, fmt::format("{}. {}", index + 1, c.heading),
            {.size = 42 * s, .color = {1.0, 0.8, 0.4, 1.0}, .bold = true, .anchor = media::Anchor::CentreLeft});
    double y = 0.38 * mHeight;
    for (const auto& l : c.lines) {
      ov.text({0.08 * mWidth, y}, l, {.size = 32 * s, .color = cWhite, .anchor = media::Anchor::CentreLeft});
      y += 58 * s;
    }
    ov.text({0.92 * mWidth, 0.92 * mHeight}, mScript.title,
            {.size = 18 * s, .color = {0.7, 0.75, 0.8, 1.0}, .anchor = media::Anchor::CentreRight});
    ov.commit();
    return img;
  }
  void caption(media::Image& img, const std::string& label, double simTime) const {
    media::Overlay ov(img);
    ov.banner(mScript.title, label.empty() ? fmt::format("t = {:.3f} s", simTime) : label);
    ov.commit();
  }

  const DemoScript& mScript;
  fs::path mPath;
  double mCardSeconds;
  int mWidth = 1280, mHeight = 720, mFps = 30;
  media::VideoWriter mWriter;
  long long mRigFrames = 0, mFrames = 0;
  media::Image mLast, mEnd, mMiddle, mResult;
  std::string mClosing;
};

/// Installs a director for the calling thread and removes it on scope exit.
struct DirectorScope {
  explicit DirectorScope(FilmDirector* d) { RigFilm::setDirector(d); }
  ~DirectorScope() { RigFilm::setDirector(nullptr); }
  DirectorScope(const DirectorScope&) = delete;
  DirectorScope& operator=(const DirectorScope&) = delete;
};

}  // namespace

const DemoScript* demoScript(const std::string& rig) {
  for (const auto& s : scripts())
    if (s.rig == rig) return &s;
  return nullptr;
}

std::vector<std::string> demoRigs() {
  std::vector<std::string> out;
  for (const auto& r : rigRegistry())
    if (demoScript(r.name)) out.push_back(r.name);
  return out;
}

std::expected<DemoOutcome, std::string> runDemo(const DemoRequest& req) {
  const auto t0 = std::chrono::steady_clock::now();
  const RigInfo* info = findRig(req.rigName);
  if (!info) return std::unexpected(fmt::format("unknown rig '{}'", req.rigName));
  const DemoScript* script = demoScript(req.rigName);
  if (!script) return std::unexpected(fmt::format("rig '{}' has no demo script", req.rigName));
  auto schema = info->make()->schema();
  nlohmann::json o = script->overrides;
  o["run.reps"] = 1;
  o["video.enabled"] = true;
  if (schema.find("run.preset")) o["run.preset"] = "quick";
  for (const auto& [k, v] : req.overrides.items()) o[k] = v;
  if (schema.find("data.materials") && (!o.contains("data.materials") || o["data.materials"] == ""))
    o["data.materials"] = (req.dataDir / "paper" / "materials.json").string();
  auto params = resolveParams(schema, o, "demo");
  if (!params) return std::unexpected(params.error());

  std::error_code ec;
  fs::create_directories(req.outDir, ec);
  if (ec) return std::unexpected(fmt::format("demo folder {}: {}", req.outDir.string(), ec.message()));
  DemoOutcome out;
  out.video = req.outDir / "demo.mp4";
  DemoComposer composer(*script, out.video, req.cardSeconds);
  Progress silent = Progress::silent();
  RunRequest rr{.rigName = req.rigName,
                .params = *params,
                .outDir = req.outDir / "run",
                .replace = true,  // a demo's folder is remade on every showing (demo.mp4 too)
                .dataDir = req.dataDir,
                .store = req.store,
                .campaign = "demo",
                .pointKey = req.rigName,
                .codeVersion = req.codeVersion,
                .extraFiles = {},
                .progress = req.progress ? req.progress : &silent,
                .stop = req.stop};
  RunOutcome outcome;
  {
    DirectorScope scope(&composer);
    outcome = executeRun(rr);
  }
  out.runId = outcome.runId;
  if (!outcome.result) return std::unexpected(fmt::format("rig '{}' failed: {}", req.rigName, outcome.message));
  if (!composer.begun())
    return std::unexpected(fmt::format("rig '{}' made no film (its video.enabled run wrote no frames)", req.rigName));
  try {
    if (auto ok = composer.finish(*outcome.result, req.resultSeconds); !ok) return std::unexpected("demo video: " + ok.error());
  } catch (const std::exception& e) {
    return std::unexpected(std::string(e.what()));
  }
  out.frames = composer.frames();
  out.rigFrames = composer.rigFrames();
  out.result = *outcome.result;
  out.files.push_back("demo.mp4");
  if (composer.middle().valid()) {
    if (auto ok = media::writePng(req.outDir / "demo_frame.png", composer.middle()); !ok) return std::unexpected("png: " + ok.error());
    out.files.push_back("demo_frame.png");
  }
  if (composer.resultCard().valid()) {
    if (auto ok = media::writePng(req.outDir / "demo_result.png", composer.resultCard()); !ok) return std::unexpected("png: " + ok.error());
    out.files.push_back("demo_result.png");
  }
  out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace dem::rigs
