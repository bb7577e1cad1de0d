// The paper's resumable ray "processes" (Appendix B): a fixed array of them,
// resumed round-robin. A process that waits for a brick costs nothing, so
// message latency overlaps with the other processes' computation.
#pragma once

#include <concepts>
#include <cstdint>
#include <vector>

#include "brick_database.h"
#include "common/render/ray_caster.h"

namespace vrc::slave {

enum class Step : std::uint8_t {
  Finished,    // no pixel assigned
  Initialize,  // camera ray and ray-box test still to do
  Compute,     // DATA_REQUEST and COMPUTE: advance_ray finds or asks for each brick as it goes
  DataWait,    // waiting for `waiting` to arrive
};

struct RayProcess {
  Step step = Step::Finished;
  RayState ray;
  BrickId waiting = kNoBrick;
};

// What a process needs from its slave while it runs. A template parameter
// rather than std::functions: they run once a pixel, so they are inlined.
template <class H>
concept ProcessHost = requires(H& h, std::uint32_t& pixel, const RayState& ray, BrickId brick) {
  { h.next_pixel(pixel) } -> std::same_as<bool>;  // false: Pixels_Remaining is 0
  h.need_brick(brick, pixel);                     // not held and not REQUESTED
  h.finished(ray);                                // colour and weight are known
};

class RayProcesses {
 public:
  void resize(std::size_t n) { procs_.assign(n, RayProcess{}); }
  std::size_t size() const { return procs_.size(); }
  std::size_t running() const;
  // Some process can make progress without a message arriving.
  bool runnable(const BrickSet& bricks) const;
  // Gives every Finished process a pixel while there are any.
  void fill(ProcessHost auto& host);
  // Resumes each process once (Appendix A's inner loop); returns cost units spent.
  std::uint64_t resume_all(const FrameSetup& frame, BrickDatabase& db, const BrickSet& bricks, std::uint32_t budget,
                           ProcessHost auto& host);
  void clear() { procs_.clear(); }

 private:
  std::vector<RayProcess> procs_;
};

void RayProcesses::fill(ProcessHost auto& host) {
  for (auto& p : procs_) {
    if (p.step != Step::Finished) continue;
    std::uint32_t pixel;
    if (!host.next_pixel(pixel)) return;
    p.ray.pixel = pixel;
    p.step = Step::Initialize;
  }
}

std::uint64_t RayProcesses::resume_all(const FrameSetup& frame, BrickDatabase& db, const BrickSet& bricks,
                                       std::uint32_t budget, ProcessHost auto& host) {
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
