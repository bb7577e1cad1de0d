#include "ray_processes.h"

#include <algorithm>

namespace vrc::slave {

std::size_t RayProcesses::running() const {
  return static_cast<std::size_t>(
      std::count_if(procs_.begin(), procs_.end(), [](const RayProcess& p) { return p.step != Step::Finished; }));
}

bool RayProcesses::runnable(const BrickSet& bricks) const {
  return std::any_of(procs_.begin(), procs_.end(), [&](const RayProcess& p) {
    return p.step == Step::Initialize || p.step == Step::Compute ||
           (p.step == Step::DataWait && bricks.find(p.waiting) != nullptr);
  });
}

}  // namespace vrc::slave
