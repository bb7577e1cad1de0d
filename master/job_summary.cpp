#include "job_summary.h"

#include <fmt/format.h>

#include <algorithm>

namespace vrc::master {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}
std::string bytes_text(std::uint64_t bytes) {
  const double b = static_cast<double>(bytes);
  return b < 1e6 ? fmt::format("{:.0f} kB", b / 1e3) : fmt::format("{:.1f} MB", b / 1e6);
}
}  // namespace

void JobSummary::add_frame(std::uint32_t frame, double wall_s,
                           const std::map<proto::SlaveId, proto::SlaveFrameStats>& stats, std::uint64_t result_bytes) {
  ++frames_;
  wall_s_ += wall_s;
  if (frame == 1) first_wall_s_ = wall_s;
  else later_walls_.push_back(wall_s);
  result_bytes_ += result_bytes;
  double busiest = 0, busy = 0;
  for (const auto& [id, s] : stats) {
    busiest = std::max(busiest, s.busy_s);
    busy += s.busy_s;
    master_bytes_ += s.bytes_from_master;
    slave_bytes_ += s.bytes_received - std::min(s.bytes_received, s.bytes_from_master);
  }
  if (frame > 1 && busy > 0) imbalances_.push_back(busiest / (busy / static_cast<double>(stats.size())));
}

double JobSummary::median_imbalance() const { return median(imbalances_); }

std::string JobSummary::line() const {
  std::string s = fmt::format("{} frame{} in {:.2f} s", frames_, frames_ == 1 ? "" : "s", wall_s_);
  if (!later_walls_.empty())
    s += fmt::format(" (frame 1 {:.3f} s, later ones {:.3f} s median)", first_wall_s_, median(later_walls_));
  if (!imbalances_.empty())
    s += fmt::format(", load imbalance {:.2f} (median of frames 2..; worst {:.2f})", median_imbalance(),
                     *std::max_element(imbalances_.begin(), imbalances_.end()));
  s += fmt::format(", bricks {} between slaves and {} from the master, results {}", bytes_text(slave_bytes_),
                   bytes_text(master_bytes_), bytes_text(result_bytes_));
  return s;
}

}  // namespace vrc::master
