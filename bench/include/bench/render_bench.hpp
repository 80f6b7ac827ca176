#pragma once
/// Rendering and encoding benchmark (`seedlab bench render`): ms per frame at 1280x720 for
/// random beds of 5k, 20k and 50k spheres, and H.264 encode ms per frame.
#include <filesystem>
#include <string>
#include <vector>

namespace dem::bench {

/// Options of runRenderBench.
struct RenderBenchOptions {
  int width = 1280;                               ///< frame width (unit: px)
  int height = 720;                               ///< frame height (unit: px)
  std::vector<int> sphereCounts{5000, 20000, 50000};  ///< bed sizes to time
  int frames = 20;                                ///< frames timed per bed (after one warm-up)
  bool encode = true;                             ///< also time H.264 encoding of the frames
  bool cullHidden = true;                         ///< renderer's CPU occlusion culling
  unsigned seed = 1;                              ///< random bed seed
  /// Where to write a sample frame per bed and the test video (empty: a temporary folder;
  /// files are removed unless keepFiles).
  std::filesystem::path outputDir;
  bool keepFiles = false;                         ///< keep the sample PNGs and MP4
};

/// Runs the benchmark, printing one line per bed to stdout. Returns 0 on success, 1 when the
/// renderer or encoder cannot be created (the reason is printed to stderr).
int runRenderBench(const RenderBenchOptions& options = {});

}  // namespace dem::bench
