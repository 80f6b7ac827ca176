#pragma once
/// H.264 (libx264) video in an MP4 container through libavcodec/libavformat, and a probe that
/// reads a video's stream facts back through libavformat.
///
/// Frames are streamed: each write() converts one RGBA image to yuv420p (sws_scale) and hands
/// it to the encoder; nothing but the encoder's own look-ahead is held in memory.
#include <expected>
#include <filesystem>
#include <memory>
#include <string>

#include "media/image.hpp"

namespace dem::media {

/// Encoder settings beyond size and frame rate.
struct VideoSettings {
  int crf = 20;                     ///< x264 constant rate factor (0 = lossless .. 51; lower = better)
  std::string preset = "veryfast";  ///< x264 preset (ultrafast .. veryslow)
  int threads = 0;                  ///< encoder threads (0 = libavcodec's choice)
};

/// Writes an MP4 file (H.264, yuv420p, constant frame rate) one frame at a time.
/// Odd widths/heights are padded up to even (yuv420p needs even sizes) by repeating the last
/// column/row. Not copyable; movable. The destructor closes an open file (errors then ignored).
class VideoWriter {
 public:
  VideoWriter();
  ~VideoWriter();
  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Opens `path` for `width` x `height` px frames at `fps` frames/s (1..1000).
  /// Sizes must be 2..16384 px. Fails with a message naming the file or the bad argument.
  std::expected<void, std::string> open(const std::filesystem::path& path, int width, int height,
                                        int fps, const VideoSettings& settings = {});
  /// Encodes one frame; its size must equal the size given to open().
  std::expected<void, std::string> write(const Image& frame);
  /// Flushes the encoder, writes the MP4 trailer and closes the file. Safe to call twice.
  std::expected<void, std::string> close();
  /// True between a successful open() and close().
  bool isOpen() const;
  /// Frames written since open().
  long long framesWritten() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

/// Facts about the first video stream of a file, as libavformat reads them.
struct VideoInfo {
  std::string codec;     ///< codec short name, e.g. "h264"
  int width = 0;         ///< (unit: px)
  int height = 0;        ///< (unit: px)
  long long frames = 0;  ///< number of video frames (packets counted when the header has none)
  double duration = 0;   ///< stream duration (unit: s)
  double fps = 0;        ///< average frame rate (unit: 1/s)
};

/// Opens `path` with libavformat and describes its first video stream.
std::expected<VideoInfo, std::string> probeVideo(const std::filesystem::path& path);

/// Sets libav's global log level to errors only (x264 otherwise prints statistics on stderr).
/// Called by VideoWriter::open; exposed for programs that use libav elsewhere.
void quietLibav();

}  // namespace dem::media
