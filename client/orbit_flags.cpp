#include "orbit_flags.h"

#include <cmath>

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
  for (double a : list(default_azimuth))
    if (!std::isfinite(a)) throw CLI::ValidationError("--azimuths", "azimuths must be finite");
}

std::vector<double> OrbitFlags::list(double default_azimuth) const {
  if (!azimuths.empty()) return azimuths;
  const double start = start_opt_->count() > 0 ? start_azimuth : default_azimuth;
  std::vector<double> a;
  for (int i = 0; i < frames; ++i) a.push_back(start + i * step_deg);
  return a;
}

}  // namespace vrc::cli
