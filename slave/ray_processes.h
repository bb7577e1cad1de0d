// The paper's resumable ray "processes" (Appendix B): a fixed array of them,
// resumed round-robin. A process that waits for a brick costs nothing, so
// message latency overlaps with the other processes' computation.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "brick_database.h"
#include "common/ray_caster.h"

namespace vrc::slave {

enum class Step : std::uint8_t {
  Finished,     // no pixel assigned
  Initialize,   // camera ray and ray-box test still to do
  Compute,      // DATA_REQUEST and COMPUTE: advance_ray finds or asks for each brick as it goes
  DataWait,     // waiting for `waiting` to arrive
};

struct RayProcess {
  Step step = Step::Finished;
  RayState ray;
  BrickId waiting = kNoBrick;
};

// What a process needs from its slave while it runs.
struct ProcessHost {
  std::function<bool(std::uint32_t& pixel)> next_pixel;       // false: Pixels_Remaining is 0
  std::function<void(BrickId brick, std::uint32_t pixel)> need_brick;  // not held and not REQUESTED
  std::function<void(const RayState& ray)> finished;           // colour and weight are known
};

class RayProcesses {
 public:
  void resize(std::size_t n) { procs_.assign(n, RayProcess{}); }
  std::size_t size() const { return procs_.size(); }
  std::size_t running() const;
  // Some process can make progress without a message arriving.
  bool runnable(const BrickSet& bricks) const;
  // Gives every Finished process a pixel while there are any.
  void fill(ProcessHost& host);
  // Resumes each process once (Appendix A's inner loop); returns cost units spent.
  std::uint64_t resume_all(const FrameSetup& frame, BrickDatabase& db, const BrickSet& bricks, std::uint32_t budget,
                           ProcessHost& host);
  void clear() { procs_.clear(); }

 private:
  std::vector<RayProcess> procs_;
};

}  // namespace vrc::slave
