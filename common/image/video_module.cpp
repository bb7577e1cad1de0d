// vrc's video module (libvrc_video.so): MP4 (H.264), WebM (VP9) and GIF
// through FFmpeg's libavformat, libavcodec and libswscale, the one file that
// includes them. video_write.cpp opens it on first use (module_loader.h), so
// that vrc starts without FFmpeg's libraries and runs where they are not
// installed. A C interface: an error is a text the handle keeps (or, for
// open, a thread's), null when there is none.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <cstdint>
#include <memory>
#include <string>

namespace {

struct Video {
  AVFormatContext* fmt = nullptr;
  AVCodecContext* enc = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  std::int64_t next_pts = 0;
  int width = 0;
  std::string error;

  ~Video() {
    sws_freeContext(sws);
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&enc);
    if (fmt && !(fmt->oformat->flags & AVFMT_NOFILE)) avio_closep(&fmt->pb);
    avformat_free_context(fmt);
  }
};

std::string av_text(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

thread_local std::string open_error;

// Sends `frame` (null: the end) and writes every packet the encoder has ready.
bool encode(Video& v, AVFrame* frame) {
  int r = avcodec_send_frame(v.enc, frame);
  if (r < 0) return v.error = "encoding: " + av_text(r), false;
  for (;;) {
    r = avcodec_receive_packet(v.enc, v.packet);
    if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return true;
    if (r < 0) return v.error = "encoding: " + av_text(r), false;
    // A frame lasts one tick: without a duration the MP4's edit list ends
    // at the last frame's start, and players drop that frame.
    if (v.packet->duration == 0) v.packet->duration = 1;
    av_packet_rescale_ts(v.packet, v.enc->time_base, v.stream->time_base);
    v.packet->stream_index = v.stream->index;
    r = av_interleaved_write_frame(v.fmt, v.packet);
    if (r < 0) return v.error = "writing: " + av_text(r), false;
  }
}

struct Codec {
  AVCodecID id;
  AVPixelFormat pix;
};

Codec codec_for(const std::string& path) {
  if (path.ends_with(".mp4")) return {AV_CODEC_ID_H264, AV_PIX_FMT_YUV420P};
  if (path.ends_with(".webm")) return {AV_CODEC_ID_VP9, AV_PIX_FMT_YUV420P};
  if (path.ends_with(".gif")) return {AV_CODEC_ID_GIF, AV_PIX_FMT_RGB8};  // 3-3-2 bits of colour, dithered
  return {AV_CODEC_ID_NONE, AV_PIX_FMT_NONE};
}

Video* open_video(const char* path, int width, int height, int fps) {
  av_log_set_level(AV_LOG_ERROR);  // the encoders' statistics are not vrc's output
  auto v = std::make_unique<Video>();
  v->width = width;
  const Codec c = codec_for(path);
  if (c.id == AV_CODEC_ID_NONE) return open_error = "a video is .mp4, .webm or .gif", nullptr;
  int r = avformat_alloc_output_context2(&v->fmt, nullptr, nullptr, path);
  if (r < 0 || !v->fmt) return open_error = "no container for this name: " + av_text(r), nullptr;
  const AVCodec* codec = avcodec_find_encoder(c.id);
  if (!codec) return open_error = std::string("this FFmpeg has no ") + avcodec_get_name(c.id) + " encoder", nullptr;
  v->enc = avcodec_alloc_context3(codec);
  v->enc->width = width;
  v->enc->height = height;
  v->enc->time_base = AVRational{1, fps};
  v->enc->framerate = AVRational{fps, 1};
  v->enc->pix_fmt = c.pix;
  if (c.id == AV_CODEC_ID_H264) {
    av_opt_set(v->enc->priv_data, "crf", "18", 0);  // close to the frames
    av_opt_set(v->enc->priv_data, "preset", "medium", 0);
  } else if (c.id == AV_CODEC_ID_VP9) {
    v->enc->bit_rate = 0;  // constant quality
    av_opt_set(v->enc->priv_data, "crf", "24", 0);
    av_opt_set(v->enc->priv_data, "deadline", "good", 0);
    av_opt_set(v->enc->priv_data, "cpu-used", "4", 0);
  }
  if (v->fmt->oformat->flags & AVFMT_GLOBALHEADER) v->enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if ((r = avcodec_open2(v->enc, codec, nullptr)) < 0) return open_error = "the encoder: " + av_text(r), nullptr;
  v->stream = avformat_new_stream(v->fmt, nullptr);
  if (!v->stream) return open_error = "no stream", nullptr;
  v->stream->time_base = v->enc->time_base;
  avcodec_parameters_from_context(v->stream->codecpar, v->enc);
  if (!(v->fmt->oformat->flags & AVFMT_NOFILE) && (r = avio_open(&v->fmt->pb, path, AVIO_FLAG_WRITE)) < 0)
    return open_error = "cannot create it: " + av_text(r), nullptr;
  if ((r = avformat_write_header(v->fmt, nullptr)) < 0) return open_error = "its header: " + av_text(r), nullptr;
  v->frame = av_frame_alloc();
  v->packet = av_packet_alloc();
  v->frame->format = c.pix;
  v->frame->width = width;
  v->frame->height = height;
  if ((r = av_frame_get_buffer(v->frame, 0)) < 0) return open_error = "a frame: " + av_text(r), nullptr;
  v->sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, c.pix, SWS_BICUBIC | SWS_ACCURATE_RND,
                          nullptr, nullptr, nullptr);
  if (!v->sws) return open_error = "no conversion from RGB to the encoder's pixels", nullptr;
  return v.release();
}

}  // namespace

extern "C" {

// A video of `fps` frames a second at `path`, or null (vrc_video_open_error() says why).
__attribute__((visibility("default"))) void* vrc_video_open(const char* path, int width, int height, int fps) {
  open_error.clear();
  return open_video(path, width, height, fps);
}
__attribute__((visibility("default"))) const char* vrc_video_open_error() { return open_error.c_str(); }

// The next frame: 8-bit RGB, 3 bytes a pixel, the top row first.
__attribute__((visibility("default"))) const char* vrc_video_add(void* handle, const unsigned char* rgb) {
  Video& v = *static_cast<Video*>(handle);
  if (!v.error.empty()) return v.error.c_str();
  if (int r = av_frame_make_writable(v.frame); r < 0) return (v.error = "a frame: " + av_text(r)).c_str();
  const std::uint8_t* src[1] = {rgb};
  const int stride[1] = {3 * v.width};
  sws_scale(v.sws, src, stride, 0, v.frame->height, v.frame->data, v.frame->linesize);
  v.frame->pts = v.next_pts++;
  return encode(v, v.frame) ? nullptr : v.error.c_str();
}

// Finishes the file and frees the handle; the error, if any, stays readable
// until the next call on this thread.
__attribute__((visibility("default"))) const char* vrc_video_close(void* handle) {
  Video* v = static_cast<Video*>(handle);
  if (v->error.empty() && encode(*v, nullptr)) {
    if (int r = av_write_trailer(v->fmt); r < 0) v->error = "its end: " + av_text(r);
  }
  open_error = v->error;
  delete v;
  return open_error.empty() ? nullptr : open_error.c_str();
}
}
