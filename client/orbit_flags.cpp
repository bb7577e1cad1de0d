#include "orbit_flags.h"

#include <cmath>

#include "common/image/video_write.h"

namespace vrc::cli {

void OrbitFlags::add_to(CLI::App& app, bool required, const std::string& frames_names) {
  required_ = required;
  frames_opt_ =
      app.add_option(frames_names, frames, "Number of frames, --step-deg apart")->check(CLI::Range(1, 100000));
  step_opt_ = app.add_option("--step-deg", step_deg, "Azimuth step per frame in degrees")->capture_default_str();
  start_opt_ = app.add_option("--start-azimuth", start_azimuth, "Azimuth of frame 1 (default: --azimuth)");
  azimuths_opt_ = app.add_option("--azimuths", azimuths, "Explicit azimuths in degrees, one per frame, e.g. 0,5,5")
                      ->delimiter(',')
                      ->excludes(frames_opt_)
                      ->excludes(start_opt_)
                      ->excludes(step_opt_);
  video_opt_ = app.add_option("--video", video,
                              "Also encode the frames, as their PNGs show them, into a video: .mp4 (H.264), .webm "
                              "(VP9) or .gif (256 colours)");
  app.add_option("--fps", fps, "The video's frames per second")
      ->capture_default_str()
      ->check(CLI::Range(1, 120))
      ->needs(video_opt_);
  if (!required) {
    // Without an orbit the command renders one frame: these would be silently ignored.
    step_opt_->needs(frames_opt_);
    start_opt_->needs(frames_opt_);
  }
}

void OrbitFlags::check(double default_azimuth) const {
  if (required_ && !given())
    throw CLI::ValidationError(frames_opt_->get_name(), "give --frames N (with --step-deg) or --azimuths A,B,...");
  if (azimuths_opt_->count() > 0 && azimuths.empty()) throw CLI::ValidationError("--azimuths", "the list is empty");
  if (!video.empty() && !given())
    throw CLI::ValidationError("--video", "a video needs an orbit: --frames N (with --step-deg) or --azimuths");
  for (double a : list(default_azimuth))
    if (!std::isfinite(a)) throw CLI::ValidationError("--azimuths", "azimuths must be finite");
}

void OrbitFlags::check_video(int width, int height, bool rgb8) const {
  if (video.empty()) return;
  if (!rgb8) throw CLI::ValidationError("--video", "a video has no alpha: not with a transparent background");
  if (const std::string why = video_refusal(video, width, height); !why.empty())
    throw CLI::ValidationError("--video", why);
  try {
    require_video_module();  // before the work, not after it
  } catch (const std::exception& e) {
    throw CLI::ValidationError("--video", e.what());
  }
}

std::vector<double> OrbitFlags::list(double default_azimuth) const {
  if (!azimuths.empty()) return azimuths;
  const double start = start_opt_->count() > 0 ? start_azimuth : default_azimuth;
  std::vector<double> a;
  for (int i = 0; i < frames; ++i) a.push_back(start + i * step_deg);
  return a;
}

}  // namespace vrc::cli
