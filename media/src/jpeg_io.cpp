// JPEG via libavcodec's MJPEG decoder/encoder: FFmpeg is already a dependency, so no separate
// JPEG library is needed. Pixels go through sws_scale between RGBA and the codec's YUV format
// (full-range "yuvj" formats, as JPEG uses).
#include "media/jpeg_io.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libswscale/swscale.h>
}

#include <array>
#include <cstdio>
#include <fstream>

#include "media/png_io.hpp"
#include "media/video_writer.hpp"

namespace dem::media {

namespace {
std::string avErr(int e) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(e, buf, sizeof(buf));
  return buf;
}
}  // namespace

std::expected<Image, std::string> readJpeg(const std::filesystem::path& path) {
  quietLibav();
  const std::string p = path.string();
  auto fail = [&](const std::string& what) -> std::expected<Image, std::string> {
    return std::unexpected("readJpeg(" + p + "): " + what);
  };
  AVFormatContext* fmt = nullptr;
  int r = avformat_open_input(&fmt, p.c_str(), nullptr, nullptr);
  if (r < 0) return fail(avErr(r));
  AVCodecContext* dec = nullptr;
  AVPacket* pkt = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  struct Cleanup {
    AVFormatContext** f;
    AVCodecContext** d;
    AVPacket** p;
    AVFrame** fr;
    ~Cleanup() {
      av_frame_free(fr);
      av_packet_free(p);
      avcodec_free_context(d);
      avformat_close_input(f);
    }
  } cleanup{&fmt, &dec, &pkt, &frame};
  if (avformat_find_stream_info(fmt, nullptr) < 0) return fail("cannot read stream info");
  const int idx = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (idx < 0) return fail("no image stream");
  const AVCodecParameters* par = fmt->streams[idx]->codecpar;
  if (par->codec_id != AV_CODEC_ID_MJPEG) return fail(std::string("not a JPEG (codec ") + avcodec_get_name(par->codec_id) + ")");
  const AVCodec* codec = avcodec_find_decoder(par->codec_id);
  if (!codec) return fail("no MJPEG decoder");
  dec = avcodec_alloc_context3(codec);
  avcodec_parameters_to_context(dec, par);
  if ((r = avcodec_open2(dec, codec, nullptr)) < 0) return fail(avErr(r));
  bool got = false;
  while (!got && av_read_frame(fmt, pkt) >= 0) {
    if (pkt->stream_index == idx && avcodec_send_packet(dec, pkt) >= 0) {
      got = avcodec_receive_frame(dec, frame) >= 0;
    }
    av_packet_unref(pkt);
  }
  if (!got) {
    avcodec_send_packet(dec, nullptr);
    got = avcodec_receive_frame(dec, frame) >= 0;
  }
  if (!got) return fail("no decodable picture");
  Image img = Image::filled(frame->width, frame->height);
  SwsContext* sws = sws_getContext(frame->width, frame->height, static_cast<AVPixelFormat>(frame->format),
                                   frame->width, frame->height, AV_PIX_FMT_RGBA, SWS_BICUBIC, nullptr,
                                   nullptr, nullptr);
  if (!sws) return fail("sws_getContext");
  std::uint8_t* dst[1] = {img.rgba.data()};
  const int dstStride[1] = {4 * img.width};
  sws_scale(sws, frame->data, frame->linesize, 0, frame->height, dst, dstStride);
  sws_freeContext(sws);
  return img;
}

std::expected<void, std::string> writeJpeg(const std::filesystem::path& path, const Image& img,
                                           int quality) {
  quietLibav();
  const std::string p = path.string();
  auto fail = [&](const std::string& what) -> std::expected<void, std::string> {
    return std::unexpected("writeJpeg(" + p + "): " + what);
  };
  if (!img.valid()) return fail("invalid image");
  if (quality < 1 || quality > 100) return fail("quality " + std::to_string(quality) + " out of range 1..100");
  const AVCodec* codec = avcodec_find_encoder(AV_CODEC_ID_MJPEG);
  if (!codec) return fail("no MJPEG encoder");
  AVCodecContext* enc = avcodec_alloc_context3(codec);
  AVFrame* frame = av_frame_alloc();
  AVPacket* pkt = av_packet_alloc();
  struct Cleanup {
    AVCodecContext** e;
    AVFrame** f;
    AVPacket** p;
    ~Cleanup() {
      av_packet_free(p);
      av_frame_free(f);
      avcodec_free_context(e);
    }
  } cleanup{&enc, &frame, &pkt};
  enc->width = img.width;
  enc->height = img.height;
  enc->pix_fmt = AV_PIX_FMT_YUVJ444P;  // no chroma subsampling: sharper edges for measuring
  enc->time_base = AVRational{1, 1};
  enc->flags |= AV_CODEC_FLAG_QSCALE;
  // Map quality 1..100 onto MJPEG's qscale 31..1 (lower qscale = finer quantisation).
  const int q = 1 + (100 - quality) * 30 / 99;
  enc->global_quality = FF_QP2LAMBDA * q;
  enc->qmin = enc->qmax = q;
  int r = avcodec_open2(enc, codec, nullptr);
  if (r < 0) return fail(avErr(r));
  frame->format = enc->pix_fmt;
  frame->width = img.width;
  frame->height = img.height;
  frame->quality = enc->global_quality;
  if ((r = av_frame_get_buffer(frame, 0)) < 0) return fail(avErr(r));
  SwsContext* sws = sws_getContext(img.width, img.height, AV_PIX_FMT_RGBA, img.width, img.height,
                                   enc->pix_fmt, SWS_BICUBIC, nullptr, nullptr, nullptr);
  if (!sws) return fail("sws_getContext");
  const std::uint8_t* src[1] = {img.rgba.data()};
  const int srcStride[1] = {4 * img.width};
  sws_scale(sws, src, srcStride, 0, img.height, frame->data, frame->linesize);
  sws_freeContext(sws);
  frame->pts = 0;
  if ((r = avcodec_send_frame(enc, frame)) < 0) return fail(avErr(r));
  avcodec_send_frame(enc, nullptr);
  if ((r = avcodec_receive_packet(enc, pkt)) < 0) return fail(avErr(r));
  std::ofstream out(path, std::ios::binary);
  if (!out) return fail("cannot open for writing");
  out.write(reinterpret_cast<const char*>(pkt->data), pkt->size);
  if (!out) return fail("write failed");
  return {};
}

std::expected<Image, std::string> readImage(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected("readImage(" + path.string() + "): cannot open file");
  std::array<unsigned char, 8> magic{};
  in.read(reinterpret_cast<char*>(magic.data()), magic.size());
  if (in.gcount() >= 3 && magic[0] == 0xFF && magic[1] == 0xD8 && magic[2] == 0xFF) return readJpeg(path);
  if (in.gcount() >= 8 && magic[0] == 0x89 && magic[1] == 'P' && magic[2] == 'N' && magic[3] == 'G') return readPng(path);
  return std::unexpected("readImage(" + path.string() + "): neither PNG nor JPEG");
}

}  // namespace dem::media
