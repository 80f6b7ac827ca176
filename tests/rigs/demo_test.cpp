// Demo: the sphere drop's teaching video is an H.264 MP4 with more frames than the rig's own
// film (title cards and the result card are added around it).
#include <catch2/catch.hpp>

#include <filesystem>

#include "media/video_writer.hpp"
#include "rigs/demo.hpp"

using namespace dem;
using namespace dem::rigs;

TEST_CASE("demo of sphere_drop adds title and result cards to the rig's film", "[rig][demo]") {
  auto dir = std::filesystem::temp_directory_path() / "seedlab-demo-test";
  std::filesystem::remove_all(dir);
  DemoRequest req;
  req.rigName = "sphere_drop";
  req.outDir = dir;
  req.dataDir = SEEDLAB_SOURCE_DIR "/data";
  req.overrides = {{"video.width", 320}, {"video.height", 240}, {"drop.height_m", 0.05}};
  req.cardSeconds = 1.0;
  req.resultSeconds = 1.0;
  auto d = runDemo(req);
  REQUIRE(d);
  auto demo = media::probeVideo(dir / "demo.mp4");
  REQUIRE(demo);
  auto own = media::probeVideo(dir / "run" / "sphere_drop.mp4");
  REQUIRE(own);
  CHECK(demo->codec == "h264");
  CHECK(own->frames > 0);
  // Four cards of 1 s and a result card of 1 s at the rig's video.fps come on top.
  const auto cards = static_cast<long long>(5 * std::lround(own->fps));
  CHECK(demo->frames == own->frames + cards);
  CHECK(d->rigFrames == own->frames);
  CHECK(d->frames == demo->frames);
  CHECK(std::filesystem::exists(dir / "demo_frame.png"));
  CHECK(std::filesystem::exists(dir / "demo_result.png"));
  CHECK(std::filesystem::exists(dir / "run" / "result.json"));
}

TEST_CASE("demo names what is wrong", "[rig][demo]") {
  DemoRequest req;
  req.outDir = std::filesystem::temp_directory_path() / "seedlab-demo-bad";
  req.dataDir = SEEDLAB_SOURCE_DIR "/data";
  req.rigName = "no_such_rig";
  auto d = runDemo(req);
  REQUIRE_FALSE(d);
  CHECK(d.error().find("no_such_rig") != std::string::npos);
  req.rigName = "sphere_drop";
  req.overrides = {{"drop.hieght_m", 0.1}};
  d = runDemo(req);
  REQUIRE_FALSE(d);
  CHECK(d.error().find("drop.hieght_m") != std::string::npos);
}
