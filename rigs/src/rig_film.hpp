#pragma once
// RigFilm: the rigs' shared camera crew. It renders the world at a fixed simulated capture rate
// into an MP4 (streamed, never held in memory) and writes an annotated PNG of the last frame.
// Rendering failures (e.g. no OSMesa) turn into a clear rig error instead of a silent skip.
#include <optional>
#include <string>
#include <vector>

#include "dem/world_view.hpp"
#include "media/video_writer.hpp"
#include "render/camera.hpp"
#include "render/render_style.hpp"
#include "render/scene_renderer.hpp"
#include "rigs/rig.hpp"

namespace dem::rigs {

/// Receives every frame a RigFilm captures, e.g. to compose a teaching demo around a rig's own
/// film (title cards before, captions on the frames, a result card after). Installed per
/// thread with RigFilm::setDirector; RigFilms without a director behave exactly as before.
class FilmDirector {
 public:
  virtual ~FilmDirector() = default;
  /// The film starts: frame size (unit: px) and video frame rate (unit: 1/s).
  virtual void filmBegins(int width, int height, int fps) = 0;
  /// One captured frame with the rig's label for it (e.g. "stage 3 ... t = 1.20 s").
  virtual void filmFrame(const media::Image& frame, const std::string& label, double simTime) = 0;
  /// The film ends on this image with the rig's closing caption (how the number comes out).
  virtual void filmEnds(const media::Image& frame, const std::string& caption) = 0;
};

class RigFilm {
 public:
  /// Reads video.* settings from the context; `name` is the file stem ("sphere_drop").
  RigFilm(RunContext& ctx, std::string name);

  /// Frames the scene with an orthographic side camera looking along +y at `target`, showing
  /// `viewHeight` metres vertically; sets the capture period (video.fps * video.slowmo frames
  /// per simulated second). Throws std::runtime_error if the renderer or encoder cannot start.
  void begin(const WorldView& view, const Vec3& target, double viewHeight);
  /// Captures a frame if the simulated time has reached the next capture time.
  void frame(const WorldView& view, const std::string& label);
  /// Writes `<name>.png` (the current state, captioned) and closes the video; appends the
  /// names of the files written to `files`.
  void finish(const WorldView& view, const std::string& caption, std::vector<std::string>& files);

  render::Camera& camera() { return mCamera; }
  render::RenderStyle& style() { return mStyle; }
  long long framesWritten() const;
  /// Wall time spent rendering, annotating and encoding so far (unit: s).
  double seconds() const { return mSeconds; }

  /// Installs `director` for the RigFilms that run on the calling thread (null = none).
  static void setDirector(FilmDirector* director);
  /// The calling thread's director, or null.
  static FilmDirector* director();

 private:
  media::Image draw(const WorldView& view, const std::string& label);
  RunContext& mCtx;
  std::string mName;
  bool mVideo = false;
  int mWidth = 1280, mHeight = 720, mFps = 30;
  double mCapturePeriod = 1.0 / 30.0, mNextCapture = 0.0;
  std::optional<render::SceneRenderer> mRenderer;
  media::VideoWriter mWriter;
  render::Camera mCamera;
  render::RenderStyle mStyle;
  bool mStarted = false;
  long long mFrames = 0;
  double mSeconds = 0.0;
};

}  // namespace dem::rigs
