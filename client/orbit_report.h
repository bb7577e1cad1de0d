// What `vrc orbit` tells about a job: stats.json (every frame's statistics as
// the master sent them) and the paper's Table 1 (pixels assigned by the master
// and computed by each slave, per frame, with the frame time of Figure 1).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proto/messages.h"

namespace vrc::cli {

struct OrbitReport {
  std::uint64_t job = 0;
  std::string master, volume;
  int width = 0, height = 0;
  std::vector<nlohmann::json> frames;  // each FrameDelivery's stats_json, parsed, in frame order
  double total_s = 0;                  // submit to the last message, as the client saw it
  std::string error;                   // set when the job did not finish
  nlohmann::json settings;             // what was submitted (settings_of()), for the page

  nlohmann::json to_json() const;
  // The report a stats.json holds (what to_json() wrote; missing fields stay empty).
  static OrbitReport from_json(const nlohmann::json& j);
  // Writes to_json() to `path`; throws std::runtime_error.
  void write(const std::string& path) const;
  // The table as text, one row per frame; a line per slave would not fit 35 frames.
  std::string table() const;
};

// The job's settings as submitted: size, frames, camera, sampling, shading,
// blend and transfer function (its name, or "auto": the master picks).
nlohmann::json settings_of(const proto::SubmitJob& job);

// "none", "1", "1-3", "1-3, 5"
std::string frame_list(const std::vector<int>& frames);

}  // namespace vrc::cli
