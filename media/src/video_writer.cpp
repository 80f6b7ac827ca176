// H.264/MP4 writer. The libav calls follow docs/toolchain.md: libx264 through libavcodec,
// AV_CODEC_FLAG_GLOBAL_HEADER when the MP4 muxer asks for it, send_frame/receive_packet with
// av_packet_rescale_ts from the codec to the stream time base, and a null frame to flush.
#include "media/video_writer.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cstring>

namespace dem::media {

namespace {
std::string avError(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(err, buf, sizeof(buf));
  return buf;
}
}  // namespace

void quietLibav() { av_log_set_level(AV_LOG_ERROR); }

struct VideoWriter::Impl {
  std::string path;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* codec = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  int width = 0, height = 0;          // input frame size
  int encWidth = 0, encHeight = 0;    // even encoded size
  std::vector<std::uint8_t> padded;   // staging for odd sizes
  long long frameIndex = 0;
  bool headerWritten = false;

  ~Impl() { release(); }

  void release() {
    if (sws) sws_freeContext(sws);
    sws = nullptr;
    if (frame) av_frame_free(&frame);
    if (packet) av_packet_free(&packet);
    if (codec) avcodec_free_context(&codec);
    if (fmt) {
      if (!(fmt->oformat->flags & AVFMT_NOFILE) && fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
      fmt = nullptr;
    }
    stream = nullptr;
  }

  std::expected<void, std::string> fail(const std::string& what, int err) {
    std::string msg = "VideoWriter(" + path + "): " + what;
    if (err < 0) msg += ": " + avError(err);
    return std::unexpected(msg);
  }

  // Drains every packet the encoder has ready into the muxer.
  std::expected<void, std::string> drain() {
    for (;;) {
      int r = avcodec_receive_packet(codec, packet);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return {};
      if (r < 0) return fail("avcodec_receive_packet", r);
      av_packet_rescale_ts(packet, codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      r = av_interleaved_write_frame(fmt, packet);  // takes ownership of the packet's data
      if (r < 0) return fail("av_interleaved_write_frame", r);
    }
  }
};

VideoWriter::VideoWriter() = default;
VideoWriter::~VideoWriter() {
  if (isOpen()) (void)close();
}
VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;
VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    if (isOpen()) (void)close();
    mImpl = std::move(other.mImpl);
  }
  return *this;
}

bool VideoWriter::isOpen() const { return mImpl && mImpl->headerWritten; }
long long VideoWriter::framesWritten() const { return mImpl ? mImpl->frameIndex : 0; }

std::expected<void, std::string> VideoWriter::open(const std::filesystem::path& path, int width,
                                                   int height, int fps,
                                                   const VideoSettings& settings) {
  if (isOpen()) (void)close();
  const std::string p = path.string();
  if (width < 2 || height < 2 || width > 16384 || height > 16384) {
    return std::unexpected("VideoWriter::open(" + p + "): size " + std::to_string(width) + "x" +
                           std::to_string(height) + " out of range 2..16384 px");
  }
  if (fps < 1 || fps > 1000) {
    return std::unexpected("VideoWriter::open(" + p + "): fps " + std::to_string(fps) +
                           " out of range 1..1000");
  }
  if (settings.crf < 0 || settings.crf > 51) {
    return std::unexpected("VideoWriter::open(" + p + "): crf " + std::to_string(settings.crf) +
                           " out of range 0..51");
  }
  quietLibav();
  mImpl = std::make_unique<Impl>();
  Impl& s = *mImpl;
  s.path = p;
  s.width = width;
  s.height = height;
  s.encWidth = width + (width & 1);
  s.encHeight = height + (height & 1);

  int r = avformat_alloc_output_context2(&s.fmt, nullptr, "mp4", p.c_str());
  if (r < 0 || !s.fmt) return s.fail("avformat_alloc_output_context2", r);
  const AVCodec* enc = avcodec_find_encoder_by_name("libx264");
  if (!enc) return s.fail("libx264 encoder not available in this libavcodec", 0);
  s.stream = avformat_new_stream(s.fmt, nullptr);
  if (!s.stream) return s.fail("avformat_new_stream", 0);
  s.codec = avcodec_alloc_context3(enc);
  if (!s.codec) return s.fail("avcodec_alloc_context3", 0);
  s.codec->width = s.encWidth;
  s.codec->height = s.encHeight;
  s.codec->time_base = AVRational{1, fps};
  s.codec->framerate = AVRational{fps, 1};
  s.codec->pix_fmt = AV_PIX_FMT_YUV420P;
  s.codec->gop_size = std::max(1, 2 * fps);
  s.codec->thread_count = settings.threads;
  av_opt_set(s.codec->priv_data, "preset", settings.preset.c_str(), 0);
  av_opt_set(s.codec->priv_data, "crf", std::to_string(settings.crf).c_str(), 0);
  if (s.fmt->oformat->flags & AVFMT_GLOBALHEADER) s.codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  r = avcodec_open2(s.codec, enc, nullptr);
  if (r < 0) return s.fail("avcodec_open2(libx264)", r);
  r = avcodec_parameters_from_context(s.stream->codecpar, s.codec);
  if (r < 0) return s.fail("avcodec_parameters_from_context", r);
  s.stream->time_base = s.codec->time_base;
  s.stream->avg_frame_rate = s.codec->framerate;
  if (!(s.fmt->oformat->flags & AVFMT_NOFILE)) {
    r = avio_open(&s.fmt->pb, p.c_str(), AVIO_FLAG_WRITE);
    if (r < 0) return s.fail("cannot open file for writing", r);
  }
  r = avformat_write_header(s.fmt, nullptr);
  if (r < 0) return s.fail("avformat_write_header", r);
  s.headerWritten = true;

  s.sws = sws_getContext(s.encWidth, s.encHeight, AV_PIX_FMT_RGBA, s.encWidth, s.encHeight,
                         AV_PIX_FMT_YUV420P, SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!s.sws) return s.fail("sws_getContext", 0);
  s.frame = av_frame_alloc();
  s.packet = av_packet_alloc();
  if (!s.frame || !s.packet) return s.fail("out of memory", 0);
  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = s.encWidth;
  s.frame->height = s.encHeight;
  r = av_frame_get_buffer(s.frame, 0);
  if (r < 0) return s.fail("av_frame_get_buffer", r);
  if (s.encWidth != width || s.encHeight != height) {
    s.padded.resize(4 * static_cast<std::size_t>(s.encWidth) * static_cast<std::size_t>(s.encHeight));
  }
  return {};
}

std::expected<void, std::string> VideoWriter::write(const Image& img) {
  if (!isOpen()) return std::unexpected(std::string("VideoWriter::write: no open file"));
  Impl& s = *mImpl;
  if (img.width != s.width || img.height != s.height || !img.valid()) {
    return std::unexpected("VideoWriter::write(" + s.path + "): frame is " +
                           std::to_string(img.width) + "x" + std::to_string(img.height) +
                           ", the file was opened for " + std::to_string(s.width) + "x" +
                           std::to_string(s.height));
  }
  const std::uint8_t* src = img.rgba.data();
  int srcStride = 4 * s.width;
  if (!s.padded.empty()) {
    // Repeat the last column/row so the even-sized picture has no black seam.
    const std::size_t inRow = 4 * static_cast<std::size_t>(s.width);
    const std::size_t outRow = 4 * static_cast<std::size_t>(s.encWidth);
    for (int y = 0; y < s.encHeight; ++y) {
      const int sy = std::min(y, s.height - 1);
      std::uint8_t* dst = s.padded.data() + static_cast<std::size_t>(y) * outRow;
      std::memcpy(dst, img.rgba.data() + static_cast<std::size_t>(sy) * inRow, inRow);
      if (s.encWidth > s.width) std::memcpy(dst + inRow, dst + inRow - 4, 4);
    }
    src = s.padded.data();
    srcStride = 4 * s.encWidth;
  }
  int r = av_frame_make_writable(s.frame);
  if (r < 0) return s.fail("av_frame_make_writable", r);
  const std::uint8_t* srcPlanes[1] = {src};
  const int srcStrides[1] = {srcStride};
  sws_scale(s.sws, srcPlanes, srcStrides, 0, s.encHeight, s.frame->data, s.frame->linesize);
  s.frame->pts = s.frameIndex++;
  r = avcodec_send_frame(s.codec, s.frame);
  if (r < 0) return s.fail("avcodec_send_frame", r);
  return s.drain();
}

std::expected<void, std::string> VideoWriter::close() {
  if (!isOpen()) {
    mImpl.reset();
    return {};
  }
  Impl& s = *mImpl;
  std::expected<void, std::string> result;
  int r = avcodec_send_frame(s.codec, nullptr);
  if (r < 0) {
    result = s.fail("flush", r);
  } else {
    result = s.drain();
  }
  r = av_write_trailer(s.fmt);
  if (r < 0 && result) result = s.fail("av_write_trailer", r);
  s.headerWritten = false;
  mImpl.reset();
  return result;
}

std::expected<VideoInfo, std::string> probeVideo(const std::filesystem::path& path) {
  quietLibav();
  const std::string p = path.string();
  AVFormatContext* fmt = nullptr;
  int r = avformat_open_input(&fmt, p.c_str(), nullptr, nullptr);
  if (r < 0) return std::unexpected("probeVideo(" + p + "): " + avError(r));
  struct Closer {
    AVFormatContext** f;
    ~Closer() { avformat_close_input(f); }
  } closer{&fmt};
  r = avformat_find_stream_info(fmt, nullptr);
  if (r < 0) return std::unexpected("probeVideo(" + p + "): " + avError(r));
  const int idx = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (idx < 0) return std::unexpected("probeVideo(" + p + "): no video stream");
  const AVStream* st = fmt->streams[idx];
  VideoInfo info;
  info.codec = avcodec_get_name(st->codecpar->codec_id);
  info.width = st->codecpar->width;
  info.height = st->codecpar->height;
  info.frames = st->nb_frames;
  if (st->avg_frame_rate.den != 0) info.fps = av_q2d(st->avg_frame_rate);
  if (st->duration != AV_NOPTS_VALUE) {
    info.duration = static_cast<double>(st->duration) * av_q2d(st->time_base);
  } else if (fmt->duration != AV_NOPTS_VALUE) {
    info.duration = static_cast<double>(fmt->duration) / AV_TIME_BASE;
  }
  if (info.frames <= 0) {
    AVPacket* pkt = av_packet_alloc();
    long long n = 0;
    while (av_read_frame(fmt, pkt) >= 0) {
      if (pkt->stream_index == idx) ++n;
      av_packet_unref(pkt);
    }
    av_packet_free(&pkt);
    info.frames = n;
  }
  return info;
}

}  // namespace dem::media
