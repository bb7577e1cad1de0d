#include "tests/support/video_read.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

#include <cmath>
#include <limits>
#include <stdexcept>

namespace vrc::test {

namespace {
// What decoding holds, freed however it ends.
struct Decoder {
  AVFormatContext* fmt = nullptr;
  AVCodecContext* dec = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = av_frame_alloc();
  AVPacket* packet = av_packet_alloc();
  ~Decoder() {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&dec);
    avformat_close_input(&fmt);
  }
};
}  // namespace

DecodedVideo read_video(const std::string& path) {
  Decoder d;
  if (avformat_open_input(&d.fmt, path.c_str(), nullptr, nullptr) < 0) throw std::runtime_error(path + ": cannot open");
  if (avformat_find_stream_info(d.fmt, nullptr) < 0) throw std::runtime_error(path + ": no stream info");
  const int s = av_find_best_stream(d.fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (s < 0) throw std::runtime_error(path + ": no video stream");
  const AVCodecParameters* par = d.fmt->streams[s]->codecpar;
  const AVCodec* codec = avcodec_find_decoder(par->codec_id);
  if (!codec) throw std::runtime_error(path + ": no decoder");
  d.dec = avcodec_alloc_context3(codec);
  avcodec_parameters_to_context(d.dec, par);
  if (avcodec_open2(d.dec, codec, nullptr) < 0) throw std::runtime_error(path + ": the decoder does not open");
  DecodedVideo out;
  out.width = par->width;
  out.height = par->height;
  out.codec = avcodec_get_name(par->codec_id);
  const auto take = [&] {
    while (avcodec_receive_frame(d.dec, d.frame) == 0) {
      const AVFrame& f = *d.frame;
      d.sws = sws_getCachedContext(d.sws, f.width, f.height, static_cast<AVPixelFormat>(f.format), f.width, f.height,
                                   AV_PIX_FMT_RGB24, SWS_BICUBIC | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
      std::vector<std::uint8_t> rgb(std::size_t{3} * f.width * f.height);
      std::uint8_t* dst[1] = {rgb.data()};
      const int stride[1] = {3 * f.width};
      sws_scale(d.sws, f.data, f.linesize, 0, f.height, dst, stride);
      out.frames.push_back(std::move(rgb));
    }
  };
  while (av_read_frame(d.fmt, d.packet) >= 0) {
    if (d.packet->stream_index == s) {
      // A decoder with frames to hand out takes no packet until they are taken.
      if (avcodec_send_packet(d.dec, d.packet) == AVERROR(EAGAIN)) {
        take();
        avcodec_send_packet(d.dec, d.packet);
      }
      take();
    }
    av_packet_unref(d.packet);
  }
  avcodec_send_packet(d.dec, nullptr);
  take();
  return out;
}

double psnr(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size() || a.empty()) throw std::invalid_argument("psnr: images of different sizes");
  double se = 0;
  for (std::size_t i = 0; i < a.size(); ++i) se += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  if (se == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / (se / static_cast<double>(a.size())));
}

}  // namespace vrc::test
