// The orbit's frames, as `vrc render` and `vrc orbit` both take them: one
// vocabulary for the two (--frames with --step-deg and --start-azimuth, or
// --azimuths), so that a command line moves from one to the other unchanged.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace vrc::cli {

struct OrbitFlags {
  int frames = 0;
  double step_deg = 5.0;
  double start_azimuth = 0.0;
  std::vector<double> azimuths;
  std::string video;  // --video: the frames encoded as well, .mp4, .webm or .gif
  int fps = 24;

  // Adds the four options. With `required`, an orbit must be given (vrc
  // orbit); without, it is optional and the stepping flags need one (vrc
  // render, which otherwise renders one frame and would ignore them).
  // `frames_names` is CLI11's name list for --frames (render keeps its older
  // --orbit-frames as a second name).
  void add_to(CLI::App& app, bool required, const std::string& frames_names = "--frames");
  // Throws CLI::ValidationError for an empty list, a missing orbit (when
  // required) or azimuths that are not finite.
  void check(double default_azimuth) const;
  // Throws CLI::ValidationError for a video vrc cannot write at this size,
  // or of frames whose PNGs are not RGB (`rgb8` false: a transparent
  // background), or when the video module does not load.
  void check_video(int width, int height, bool rgb8) const;
  bool given() const { return frames_opt_->count() > 0 || azimuths_opt_->count() > 0; }
  // Frame i at start + i * step (not a running sum, so frame i's camera can
  // be rendered again by itself), or the list; start is --start-azimuth, or
  // `default_azimuth` (the scene's --azimuth) without it.
  std::vector<double> list(double default_azimuth) const;

 private:
  bool required_ = false;
  CLI::Option *frames_opt_ = nullptr, *step_opt_ = nullptr, *start_opt_ = nullptr, *azimuths_opt_ = nullptr,
              *video_opt_ = nullptr;
};

}  // namespace vrc::cli
