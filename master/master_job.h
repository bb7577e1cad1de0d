// The master's record of the running job and of a finished frame waiting
// for its statistics: MasterCore's own, shared by the files that implement
// it (master_core.cpp, master_admission.cpp, master_progress.cpp).
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/render/camera.h"
#include "common/render/render_settings.h"
#include "common/render/transfer_function.h"
#include "frame_assembly.h"
#include "job_summary.h"
#include "master_core.h"

namespace vrc::master {

using proto::JobId;
using proto::SlaveId;

// A frame whose pixels are all in, waiting for its slaves' FrameStats before
// it goes to the client. The next frame needs only its weights, so it runs
// meanwhile: the slaves do not idle for a round trip at every frame's end.
struct MasterCore::Finished {
  std::uint32_t frame = 0;
  Camera camera;
  double wall_s = 0;
  double deadline = 0;  // then it goes without the statistics still missing
  std::vector<SlaveId> slaves;
  std::unordered_map<SlaveId, std::size_t> position;  // in slaves
  std::set<SlaveId> lost, stalled;
  std::vector<proto::PixelRange> ranges;
  std::unique_ptr<FrameAssembly> assembly;
  std::uint32_t issue = 0, reissued = 0;
  std::uint64_t stale_pixels = 0, earlier_frames_pixels = 0;
  std::uint64_t result_bytes = 0;
  std::uint64_t messages_received = 0, messages_sent = 0;
  std::map<SlaveId, std::uint64_t> refused_pixels;
  std::map<SlaveId, proto::SlaveFrameStats> stats;

  bool takes_stats_of(SlaveId id) const { return position.count(id) && !lost.count(id); }
  bool reported_all() const {
    // Asked at every report: the counts rule out most calls before the walk over the slaves.
    if (stats.size() + lost.size() < slaves.size()) return false;
    return std::all_of(slaves.begin(), slaves.end(), [&](SlaveId id) { return lost.count(id) || stats.count(id); });
  }
};

struct MasterCore::Job {
  JobId id = 0;
  std::string client;
  double submitted_at = 0;
  double client_seen = 0;  // any message from the client counts as its heartbeat
  proto::SubmitJob spec;
  std::shared_ptr<const BrickedVolume> volume;
  proto::VolumeMetaMsg volume_msg;  // its metadata as each JobSetup carries it, made once
  TransferFunction tf;
  RenderSettings settings;
  // Slaves that have this job's JobSetup, each with the epoch of the order
  // its last FrameStats said it holds (0: none yet).
  std::map<SlaveId, std::uint32_t> set_up;
  std::vector<proto::Peer> order;  // the last order sent, of epoch order_epoch
  std::uint32_t order_epoch = 0;
  std::size_t slaves_capped_at = 0;  // the frame's slaves last capped to this many (logged when it changes)
  std::vector<SlaveId> slaves;       // this frame's slaves in neighbour order (owners and stats use these positions)
  std::unordered_map<SlaveId, std::size_t> position;  // ... and each one's position there
  std::set<SlaveId> lost;                             // ... of which lost during the frame (or dropped from the job)
  std::set<SlaveId> stalled;                          // ... whose pixels went to the others as a backup
  std::set<SlaveId> dropped;                          // out of this job: refused data, repeated stalls, an error
  // A slave's record in this job, for the progress deadline.
  struct Standing {
    double last_progress = 0;  // its last pixel taken, or its last assignment
    double pixels_per_s = 0;   // its pace in the last frame it had pixels
    std::uint32_t stalls = 0, refusals = 0, restarts = 0;
  };
  std::map<SlaveId, Standing> standing;
  std::map<SlaveId, double> share;                  // Split::SlaveTime: its share of the last frame's pixels
  std::map<SlaveId, std::uint64_t> refused_pixels;  // this frame: pixels sent that were not its
  std::string last_loss;                    // why the last slave lost or dropped in this job went, for the client
  std::uint32_t issue = 0;                  // NewComputation::issue: the frame's re-issues so far
  std::uint32_t reissued = 0;               // pixels handed out again this frame
  std::uint64_t stale_pixels = 0;           // late pixels of this frame, dropped
  std::uint64_t earlier_frames_pixels = 0;  // late pixels of frames long over, dropped while this one ran
  std::uint64_t result_bytes = 0;  // colours and weights of this frame's results, as they came (deflated or not)
  // Every message the master handled and sent while the frame ran (from its
  // first NewComputation to its last pixel), whoever it was for.
  std::uint64_t messages_received = 0, messages_sent = 0;
  // The master's refusals by reason when the frame before was delivered (or
  // the job started): a frame's statistics say what it refused since.
  proto::RefusalCounts refused_before{};
  std::uint32_t frame = 0;      // 1-based; 0 before the first
  std::uint32_t delivered = 0;  // frames 1..delivered went to the client
  Camera camera;
  std::vector<proto::PixelRange> ranges;
  std::unique_ptr<FrameAssembly> assembly;
  std::unique_ptr<FrameAssembly> spare;  // a delivered frame's (same size), for the next to restart()
  double frame_started = 0;
  std::uint32_t bricks_dealt = 0;
  std::uint64_t bytes_dealt = 0;
  // Frame 1's deal, a slave's in the order of frame 1's positions: the
  // bricks in the order its rays are likely to need them, how many are sent,
  // and their voxel bytes sent and confirmed (DealReceived). Keyed by slave,
  // not position: a deal held back by its window outlives frame 1, whose
  // order the next frames need not keep. The master sends a slice each
  // turn of its loop (Timer::Deal) so that it heartbeats and answers
  // meanwhile, and keeps at most MasterOptions::deal_window_bytes
  // unconfirmed a slave, so that neither end queues a dataset of gigabytes.
  struct Deal {
    proto::SlaveId slave = 0;
    std::vector<BrickId> bricks;
    std::size_t next = 0;
    std::uint64_t sent = 0, confirmed = 0;
  };
  std::vector<Deal> deals;
  Deal* deal_of(proto::SlaveId id) {
    for (Deal& d : deals)
      if (d.slave == id) return &d;
    return nullptr;
  }
  std::uint32_t transparent_bricks = 0;  // under the job's transfer function, whatever the camera
  bool ending = false;                   // the last frame's pixels are in: no frame runs
  // The JobQueued its client last had, so that it hears only of changes.
  std::uint32_t told_ahead = ~0u, told_missing = ~0u;
  std::unique_ptr<Finished> finished;
  JobSummary summary;  // of the frames delivered, for the log line at its end
};

}  // namespace vrc::master
