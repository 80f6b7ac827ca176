#pragma once
/// Teaching demos (`seedlab demo RIG`): one replicate of a rig's quick preset with video on,
/// composed into demo.mp4 as title cards (what the apparatus does, what the instrument reads,
/// how the number comes out), the rig's own film with a banner and the stage caption on every
/// frame, and a result card (the measured value, truth, and the rig's closing formula, e.g.
/// "H2 = 7.4 mm, e = sqrt(H2/H1) = 0.19").
///
/// The frames come from the rig's RigFilm through a FilmDirector (rigs/src/rig_film.hpp), so
/// they are composed while the rig runs: nothing is decoded afterwards.
#include <atomic>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rigs/rig.hpp"
#include "store/run_store.hpp"

namespace dem::rigs {

/// One title card: a heading and a few lines of text.
struct DemoCard {
  std::string heading;             ///< e.g. "The instrument"
  std::vector<std::string> lines;  ///< short lines (wrapped by the author, not the renderer)
};

/// The teaching script of one rig.
struct DemoScript {
  std::string rig;                  ///< registry name
  std::string title;                ///< e.g. "Drop tower: seed-soil restitution"
  std::vector<DemoCard> cards;      ///< shown before the run
  nlohmann::json overrides = nlohmann::json::object();  ///< settings of the demo run (on top of quick, 1 rep, video)
};

/// The script of a rig, or null when the rig has none.
const DemoScript* demoScript(const std::string& rig);
/// Every rig with a script, in registry order.
std::vector<std::string> demoRigs();

/// What to demonstrate.
struct DemoRequest {
  std::string rigName;                       ///< registry name
  std::filesystem::path outDir;              ///< demo.mp4, demo_frame.png, demo_result.png; the run in outDir/run
  std::filesystem::path dataDir;             ///< the project's data folder (data/paper/materials.json)
  nlohmann::json overrides = nlohmann::json::object();  ///< extra settings (after the script's)
  store::RunStore* store = nullptr;          ///< null = the run is not recorded
  std::string codeVersion;                   ///< recorded with the run
  double cardSeconds = 3.0;                  ///< duration of each title card (unit: s)
  double resultSeconds = 4.0;                ///< duration of the result card (unit: s)
  Progress* progress = nullptr;              ///< the run's progress (null = silent)
  const std::atomic<bool>* stop = nullptr;   ///< Ctrl-C
};

/// What a demo produced.
struct DemoOutcome {
  std::filesystem::path video;               ///< outDir/demo.mp4
  long long frames = 0;                      ///< frames of demo.mp4
  long long rigFrames = 0;                   ///< frames of the rig's own film among them
  std::int64_t runId = 0;                    ///< 0 if not recorded
  RigResult result;                          ///< the rig's result
  double wallSeconds = 0.0;                  ///< wall-clock time of the whole demo (unit: s)
  std::vector<std::string> files;            ///< files written into outDir (relative names)
};

/// Runs the demo. Errors (unknown rig, no script, bad override, the rig failed, no video
/// encoder or renderer) are one clear line.
std::expected<DemoOutcome, std::string> runDemo(const DemoRequest& request);

}  // namespace dem::rigs
