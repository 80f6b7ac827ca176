#include "rig_film.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <fmt/format.h>

#include "media/overlay.hpp"
#include "media/png_io.hpp"

namespace dem::rigs {

namespace {
thread_local FilmDirector* tDirector = nullptr;
}  // namespace

void RigFilm::setDirector(FilmDirector* director) { tDirector = director; }
FilmDirector* RigFilm::director() { return tDirector; }

RigFilm::RigFilm(RunContext& ctx, std::string name) : mCtx(ctx), mName(std::move(name)) {
  const auto& p = ctx.params;
  mVideo = p.boolean("video.enabled");
  mWidth = static_cast<int>(p.integer("video.width")) & ~1;
  mHeight = static_cast<int>(p.integer("video.height")) & ~1;
  mFps = static_cast<int>(std::lround(p.real("video.fps")));
  mCapturePeriod = 1.0 / (p.real("video.fps") * p.real("video.slowmo"));
}

void RigFilm::begin(const WorldView& view, const Vec3& target, double viewHeight) {
  if (!mRenderer) {
    auto r = render::SceneRenderer::create();
    if (!r) throw std::runtime_error("renderer: " + r.error());
    mRenderer.emplace(std::move(*r));
  }
  mCamera = render::Camera::frontView(target, mHeight / viewHeight, mWidth, mHeight);
  mStyle.scaleBar = true;
  mStyle.background = {0.96, 0.96, 0.94, 1.0};
  mStyle.planeExtent = 0.6 * viewHeight * mWidth / mHeight;
  if (mVideo) {
    auto ok = mWriter.open(mCtx.outDir / (mName + ".mp4"), mWidth, mHeight, mFps);
    if (!ok) throw std::runtime_error("video: " + ok.error());
  }
  mNextCapture = view.time;
  mStarted = true;
  if (tDirector) tDirector->filmBegins(mWidth, mHeight, mFps);
}

media::Image RigFilm::draw(const WorldView& view, const std::string& label) {
  auto img = mRenderer->render(view, mCamera, mStyle);
  if (!img) throw std::runtime_error("renderer: " + img.error());
  if (!label.empty()) {
    media::Overlay ov(*img);
    media::TextStyle ts;
    ts.size = std::max(12.0, mHeight / 32.0);
    std::vector<std::string> lines = {label};
    ov.textBox({12.0, 12.0}, lines, ts);
    ov.commit();
  }
  return std::move(*img);
}

void RigFilm::frame(const WorldView& view, const std::string& label) {
  if (!mStarted || !mVideo || view.time + 1e-12 < mNextCapture) return;
  const auto t0 = std::chrono::steady_clock::now();
  mNextCapture += mCapturePeriod;
  auto img = draw(view, label);
  if (auto ok = mWriter.write(img); !ok) throw std::runtime_error("video: " + ok.error());
  ++mFrames;
  mSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (tDirector) tDirector->filmFrame(img, label, view.time);
}

void RigFilm::finish(const WorldView& view, const std::string& caption, std::vector<std::string>& files) {
  if (!mStarted) return;
  const auto t0 = std::chrono::steady_clock::now();
  auto img = draw(view, caption);
  if (auto ok = media::writePng(mCtx.outDir / (mName + ".png"), img); !ok) throw std::runtime_error("png: " + ok.error());
  files.push_back(mName + ".png");
  if (tDirector) tDirector->filmEnds(img, caption);
  if (mVideo) {
    if (auto ok = mWriter.close(); !ok) throw std::runtime_error("video: " + ok.error());
    files.push_back(mName + ".mp4");
  }
  mStarted = false;
  mSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

long long RigFilm::framesWritten() const { return mFrames; }

}  // namespace dem::rigs
