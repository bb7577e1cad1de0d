#include "common/image/video_write.h"

#include <fmt/format.h>

#include <mutex>
#include <stdexcept>
#include <utility>

#include "common/system/module_loader.h"

namespace vrc {

namespace {

constexpr ModuleSpec kVideoModule{"libvrc_video.so", "VRC_VIDEO_MODULE", "Video output", "FFmpeg",
                                  "libavcodec59 libavformat59 libswscale6"};

struct VideoApi {
  void* (*open)(const char*, int, int, int) = nullptr;
  const char* (*open_error)() = nullptr;
  const char* (*add)(void*, const unsigned char*) = nullptr;
  const char* (*close)(void*) = nullptr;
};

const VideoApi& api() {
  static std::once_flag once;
  static VideoApi a;
  static std::string load_error;
  std::call_once(once, [] {
    try {
      a.open = reinterpret_cast<decltype(a.open)>(module_symbol(kVideoModule, "vrc_video_open"));
      a.open_error = reinterpret_cast<decltype(a.open_error)>(module_symbol(kVideoModule, "vrc_video_open_error"));
      a.add = reinterpret_cast<decltype(a.add)>(module_symbol(kVideoModule, "vrc_video_add"));
      a.close = reinterpret_cast<decltype(a.close)>(module_symbol(kVideoModule, "vrc_video_close"));
    } catch (const std::exception& e) {
      load_error = e.what();
      a = {};
    }
  });
  if (!a.open) throw std::runtime_error(load_error);
  return a;
}

}  // namespace

std::string video_refusal(const std::string& path, int width, int height) {
  const bool gif = path.ends_with(".gif");
  if (!gif && !path.ends_with(".mp4") && !path.ends_with(".webm"))
    return fmt::format("{}: a video is .mp4 (H.264), .webm (VP9) or .gif", path);
  if (!gif && (width % 2 || height % 2))
    return fmt::format("{}: H.264 and VP9 need an even width and height, not {}x{} (or write a .gif)", path, width,
                       height);
  return {};
}

void require_video_module() { api(); }

VideoWriter::VideoWriter(const std::string& path, int width, int height, int fps) : path_(path) {
  if (const std::string why = video_refusal(path, width, height); !why.empty()) throw std::runtime_error(why);
  const VideoApi& a = api();
  handle_ = a.open(path.c_str(), width, height, fps);
  if (!handle_) throw std::runtime_error(path + ": " + a.open_error());
}

VideoWriter::~VideoWriter() {
  if (handle_) api().close(handle_);
}

void VideoWriter::add(const unsigned char* rgb) {
  if (const char* err = api().add(handle_, rgb)) throw std::runtime_error(path_ + ": " + err);
}

void VideoWriter::close() {
  void* h = std::exchange(handle_, nullptr);
  if (!h) return;
  if (const char* err = api().close(h)) throw std::runtime_error(path_ + ": " + err);
}

}  // namespace vrc
