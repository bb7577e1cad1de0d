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

void RayProcesses::fill(ProcessHost& host) {
  for (auto& p : procs_) {
    if (p.step != Step::Finished) continue;
    std::uint32_t pixel;
    if (!host.next_pixel(pixel)) return;
    p.ray.pixel = pixel;
    p.step = Step::Initialize;
  }
}

std::uint64_t RayProcesses::resume_all(const FrameSetup& frame, BrickDatabase& db, const BrickSet& bricks,
                                       std::uint32_t budget, ProcessHost& host) {
  std::uint64_t spent = 0;
  for (auto& p : procs_) {
    switch (p.step) {
      case Step::Finished:
        continue;
      case Step::Initialize:
        begin_ray(p.ray, frame, p.ray.pixel);
        spent += p.ray.cost;
        p.step = Step::Compute;
        if (!p.ray.done) continue;  // the next turn computes; a miss is finished already
        break;
      case Step::DataWait:
        if (!bricks.find(p.waiting)) {
          // Not here and not asked for: it came and went again (a copy dropped,
          // a re-issue); ask once more rather than wait forever.
          if (!db.requested(p.waiting)) host.need_brick(p.waiting, p.ray.pixel);
          continue;
        }
        p.waiting = kNoBrick;
        p.step = Step::Compute;
        [[fallthrough]];
      case Step::Compute: {
        const std::uint32_t before = p.ray.cost;
        BrickId need = kNoBrick;
        const RayStatus st = advance_ray(p.ray, frame, bricks, budget, &need, &db.used());
        spent += p.ray.cost - before;
        if (st == RayStatus::OutOfBudget) continue;
        if (st == RayStatus::NeedBrick) {
          p.waiting = need;
          p.step = Step::DataWait;
          if (!db.requested(need)) host.need_brick(need, p.ray.pixel);
          continue;
        }
        break;
      }
    }
    // The pixel is done: report it and start the next one, if any.
    host.finished(p.ray);
    p.step = Step::Finished;
    std::uint32_t pixel;
    if (host.next_pixel(pixel)) {
      p.ray.pixel = pixel;
      p.step = Step::Initialize;
    }
  }
  return spent;
}

}  // namespace vrc::slave
