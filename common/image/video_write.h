// Videos of frames: MP4 (H.264), WebM (VP9) or GIF by the name's suffix,
// through vrc's FFmpeg module (video_module.cpp), opened on first use as the
// EXR module is. The frames go in as the 8-bit RGB of their PNGs, so the
// video shows the frames on disk, compressed: H.264 and VP9 keep colour at
// half resolution (4:2:0) and need an even width and height; GIF has 256
// colours (3-3-2 bits, dithered).
#pragma once

#include <string>

namespace vrc {

// Empty if vrc writes a video of this name and size, else why not.
std::string video_refusal(const std::string& path, int width, int height);
// Throws std::runtime_error naming where it looked unless the module loads.
void require_video_module();

class VideoWriter {
 public:
  // Throws std::runtime_error (the module, the name, FFmpeg's refusal).
  VideoWriter(const std::string& path, int width, int height, int fps);
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  ~VideoWriter();  // closes the file if close() did not: what is in it plays
  // The next frame: width x height pixels of 8-bit RGB, the top row first.
  void add(const unsigned char* rgb);
  // Finishes the file; throws std::runtime_error.
  void close();

 private:
  std::string path_;
  void* handle_ = nullptr;
};

}  // namespace vrc
