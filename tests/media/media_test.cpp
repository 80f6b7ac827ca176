// media/ tests: PNG round trip, MP4 read back through libavformat, overlays, plots and
// comparison views, each against an independent expectation.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <unistd.h>

#include "media/compare.hpp"
#include "media/jpeg_io.hpp"
#include "media/colormap.hpp"
#include "media/overlay.hpp"
#include "media/plot.hpp"
#include "media/png_io.hpp"
#include "media/video_writer.hpp"

using namespace dem::media;
namespace fs = std::filesystem;

namespace {

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("seedlab_media_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

Image noise(int w, int h, unsigned seed, bool opaque) {
  Image img = Image::filled(w, h);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = static_cast<std::uint8_t>(rng() & 255u);
  if (opaque)
    for (std::size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 255;
  return img;
}

int countDark(const Image& img, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x)
      if (img.at(x, y).r < 128) ++n;
  return n;
}

}  // namespace

TEST_CASE("PNG round trip is lossless", "[media]") {
  const fs::path dir = tempDir();
  const Image img = noise(37, 23, 3, false);  // odd sizes, random alpha
  REQUIRE(writePng(dir / "rt.png", img));
  auto back = readPng(dir / "rt.png");
  REQUIRE(back);
  CHECK(back->width == 37);
  CHECK(back->height == 23);
  CHECK(*back == img);
  fs::remove_all(dir);
}

TEST_CASE("PNG errors name the file", "[media]") {
  auto r = readPng("/nonexistent/dir/x.png");
  REQUIRE(!r);
  CHECK(r.error().find("/nonexistent/dir/x.png") != std::string::npos);
  Image bad;
  bad.width = 4;
  bad.height = 4;  // no pixels
  auto w = writePng(tempDir() / "bad.png", bad);
  REQUIRE(!w);
  CHECK(w.error().find("invalid image") != std::string::npos);
}

TEST_CASE("MP4 reads back as H.264 with the right size, frame count and duration", "[media]") {
  const fs::path dir = tempDir();
  for (const auto& [w, h] : {std::pair{64, 48}, std::pair{65, 49}}) {
    const fs::path path = dir / ("v" + std::to_string(w) + ".mp4");
    VideoWriter vw;
    REQUIRE(vw.open(path, w, h, 15));
    const int frames = 30;
    for (int f = 0; f < frames; ++f) {
      Image img = Image::filled(w, h, {static_cast<std::uint8_t>(f * 8), 100, 200, 255});
      for (int y = 0; y < h; ++y) img.set((f * 2) % w, y, {255, 255, 255, 255});  // moving bar
      REQUIRE(vw.write(img));
    }
    CHECK(vw.framesWritten() == frames);
    REQUIRE(vw.close());
    auto info = probeVideo(path);
    REQUIRE(info);
    CHECK(info->codec == "h264");
    CHECK(info->width == w + (w & 1));  // yuv420p needs even sizes: padded up
    CHECK(info->height == h + (h & 1));
    CHECK(info->frames == frames);
    CHECK(info->duration == Approx(frames / 15.0).margin(1.0 / 15.0 * 0.5));
    CHECK(info->fps == Approx(15.0));
  }
  fs::remove_all(dir);
}

TEST_CASE("VideoWriter rejects bad arguments", "[media]") {
  VideoWriter vw;
  auto r = vw.open(tempDir() / "x.mp4", 64, 48, 0);
  REQUIRE(!r);
  CHECK(r.error().find("fps") != std::string::npos);
  REQUIRE(vw.open(tempDir() / "y.mp4", 64, 48, 10));
  auto w = vw.write(Image::filled(32, 32));
  REQUIRE(!w);
  CHECK(w.error().find("32x32") != std::string::npos);
  (void)vw.close();
  CHECK(!probeVideo("/nonexistent.mp4"));
}

TEST_CASE("overlay text is drawn with a real font where anchored", "[media]") {
  Image img = Image::filled(300, 100, {255, 255, 255, 255});
  {
    Overlay ov(img);
    TextStyle ts;
    ts.size = 30;
    const TextExtent e = ov.measureText("t = 0.125 s", ts);
    CHECK(e.width > 100);  // ~11 glyphs of a 30 px font
    CHECK(e.width < 250);
    ts.anchor = Anchor::TopLeft;
    ov.text({10, 10}, "t = 0.125 s", ts);
  }
  CHECK(countDark(img, 10, 10, 260, 50) > 150);  // ink inside the text box
  CHECK(countDark(img, 0, 60, 300, 100) == 0);   // none below it
}

TEST_CASE("overlay lines, markers and the scale bar land on the expected pixels", "[media]") {
  Image img = Image::filled(200, 200, {255, 255, 255, 255});
  {
    Overlay ov(img);
    ov.line({20, 100}, {180, 100}, {{0, 0, 0, 1}, 3.0, {}});
    ov.marker({50, 50}, MarkerShape::Square, 10, {0, 0, 1, 1}, {0, 0, 1, 1});
    const Point traj[] = {{10, 190}, {100, 150}, {190, 190}};
    ov.polyline(traj, {{1, 0, 0, 1}, 2.0, {}});
    ov.scaleBar({20, 180}, 100, "10 mm");
  }
  CHECK(img.at(100, 100).r < 10);
  CHECK(img.at(100, 104).r == 255);
  const auto m = img.at(50, 50);
  CHECK((m.b == 255 && m.r == 0));
  CHECK(img.at(70, 177).r < 20);  // scale bar: 6 px tall from y = 174 to 180, x 20..120
  CHECK(img.at(125, 177).r > 150);
}

TEST_CASE("nice ticks are round and cover the range", "[media]") {
  const auto t = niceTicks(0.0, 1.0, 5);
  REQUIRE(t.size() == 6);
  CHECK(t.front() == Approx(0.0));
  CHECK(t[1] == Approx(0.2));
  CHECK(t.back() == Approx(1.0));
  const auto u = niceTicks(0.23, 0.87, 6);
  CHECK(u.front() == Approx(0.3));
  CHECK(u.back() == Approx(0.8));
}

TEST_CASE("plots write PNG and SVG and put the data where the axes say", "[media]") {
  const fs::path dir = tempDir();
  Plot p;
  p.title = "Restitution vs kn";
  p.xLabel = "x";
  p.yLabel = "y";
  p.xMin = 0;
  p.xMax = 10;
  p.yMin = 0;
  p.yMax = 10;
  p.legend = false;
  p.grid = false;
  auto& s = p.add("", {0, 10}, {0, 10}, SeriesKind::Line);
  s.color = {1, 0, 0, 1};
  p.bands.push_back({4.0, 6.0, "lab mean +/- SD", {0, 0, 1, 0.3}});
  REQUIRE(p.savePng(dir / "p.png"));
  REQUIRE(p.saveSvg(dir / "p.svg"));
  auto img = readPng(dir / "p.png");
  REQUIRE(img);
  CHECK(img->width == p.width);
  // The y = x line from (0,0) to (10,10) passes through the centre of the axes box, which is
  // inside the band: find a red pixel on the diagonal of the axes' interior.
  int redOnDiagonal = 0, bandPixels = 0;
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      const auto c = img->at(x, y);
      if (c.r > 200 && c.g < 60 && c.b < 60) ++redOnDiagonal;
      if (c.b > 200 && c.r < 200 && c.r > 150) ++bandPixels;
    }
  CHECK(redOnDiagonal > 300);
  CHECK(bandPixels > 1000);
  std::ifstream svg(dir / "p.svg");
  std::stringstream ss;
  ss << svg.rdbuf();
  CHECK(ss.str().find("<svg") != std::string::npos);
  Plot bad;
  bad.add("broken", {1, 2, 3}, {1, 2});
  CHECK(!bad.render());
  fs::remove_all(dir);
}

TEST_CASE("alignment from two point pairs maps both points exactly", "[media]") {
  const Point sa{10, 20}, sb{110, 20}, la{50, 60}, lb{50, 260};  // 2x scale, 90 deg turn
  auto a = Alignment::fromPointPairs(sa, sb, la, lb);
  REQUIRE(a);
  CHECK(a->scale == Approx(2.0));
  const Point pa = a->apply(sa), pb = a->apply(sb);
  CHECK(pa.x == Approx(la.x).margin(1e-9));
  CHECK(pa.y == Approx(la.y).margin(1e-9));
  CHECK(pb.x == Approx(lb.x).margin(1e-9));
  CHECK(pb.y == Approx(lb.y).margin(1e-9));
  CHECK(!Alignment::fromPointPairs(sa, sa, la, lb));
}

TEST_CASE("blend, side by side and montage compose as specified", "[media]") {
  const Image white = Image::filled(40, 30, {255, 255, 255, 255});
  const Image black = Image::filled(80, 60, {0, 0, 0, 255});
  // White sim at half opacity over a black lab image, placed at (10, 10) with scale 1.
  const Image b = blend(white, black, 0.5, Alignment::scaleOffset(1.0, {10, 10}));
  CHECK(b.width == 80);
  CHECK(std::abs(b.at(30, 25).r - 128) <= 1);
  CHECK(b.at(5, 5).r == 0);     // outside the placed sim image
  CHECK(b.at(55, 45).r == 0);   // beyond its 40 x 30 px
  const Image sbs = sideBySide(black, white, "", "");
  CHECK(sbs.height == 60);
  CHECK(sbs.width == 80 + 4 + 80);  // white scaled to height 60 -> 80 wide
  std::vector<Image> tiles{white, black, white};
  const std::vector<std::string> labels{"a", "b", "c"};
  auto m = montage(tiles, 2, labels, 40, 30);
  REQUIRE(m);
  CHECK(m->width == 80);
  CHECK(m->height == 60);
  CHECK(m->at(60, 15).r == 0);     // tile 2 (black) at top right
  CHECK(m->at(20, 45).r == 255);   // tile 3 (white) bottom left
  CHECK(!montage({}, 2));
}

TEST_CASE("montage video encodes one grid frame per write", "[media]") {
  const fs::path dir = tempDir();
  MontageVideo mv;
  REQUIRE(mv.open(dir / "m.mp4", 3, 2, 64, 48, 10, {"kn=1e5", "kn=1e6", "kn=1e7"}));
  std::vector<Image> frames(3, Image::filled(64, 48, {200, 100, 50, 255}));
  for (int i = 0; i < 5; ++i) REQUIRE(mv.write(frames));
  CHECK(!mv.write(std::span<const Image>(frames.data(), 2)));
  REQUIRE(mv.close());
  auto info = probeVideo(dir / "m.mp4");
  REQUIRE(info);
  CHECK(info->width == 128);
  CHECK(info->height == 96);
  CHECK(info->frames == 5);
  fs::remove_all(dir);
}

TEST_CASE("colour maps hit their published end points", "[media]") {
  const Color v0 = colormap(Colormap::Viridis, 0.0), v1 = colormap(Colormap::Viridis, 1.0);
  CHECK(v0.r == Approx(0.267004));
  CHECK(v1.g == Approx(0.906157));
  CHECK(colormap(Colormap::Grey, 0.25).r == Approx(0.25));
  CHECK(colormap(Colormap::Grey, 7.0).r == Approx(1.0));  // clamped
}

TEST_CASE("JPEG round trip is close and readImage picks the format by content", "[media]") {
  const fs::path dir = tempDir();
  // A smooth gradient with a sharp square: JPEG keeps it within a few levels.
  Image img = Image::filled(96, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      const bool in = x > 30 && x < 60 && y > 20 && y < 44;
      img.set(x, y, {static_cast<std::uint8_t>(x * 2), static_cast<std::uint8_t>(y * 3),
                     static_cast<std::uint8_t>(in ? 250 : 20), 255});
    }
  REQUIRE(writeJpeg(dir / "photo.jpg", img, 95));
  auto back = readImage(dir / "photo.jpg");
  REQUIRE(back);
  REQUIRE(back->width == 96);
  REQUIRE(back->height == 64);
  double err = 0.0;
  for (std::size_t i = 0; i < img.rgba.size(); ++i) err += std::abs(int(img.rgba[i]) - int(back->rgba[i]));
  CHECK(err / static_cast<double>(img.rgba.size()) < 3.0);  // mean absolute error (levels)
  REQUIRE(writePng(dir / "photo.data", img));                // PNG under a misleading name
  auto png = readImage(dir / "photo.data");
  REQUIRE(png);
  CHECK(*png == img);
  CHECK(!readJpeg(dir / "photo.data"));
  fs::remove_all(dir);
}
