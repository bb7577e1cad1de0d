// Progress, not only liveness (DESIGN.md, invariant 5): re-issues, slaves
// dropped from a job, and the deadline after which a slave's pixels go to
// the others as a backup.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>

#include "master_job.h"
#include "partition.h"
#include "proto/convert.h"

namespace vrc::master {

using namespace vrc::proto;

void MasterCore::reissue(double now) {
  Job& j = *job_;
  const std::vector<Peer> peers = active_peers();
  number_order(peers);
  if (peers.empty()) {
    fail_job("every slave of the job was lost; the last: " + j.last_loss);
    start_next_job(now);
    return;
  }
  // Whatever is still missing is handed out again, split among the slaves
  // left, under a new issue number: what the slaves agreed among themselves
  // under the old one no longer counts. Pixels that the others still send
  // from before are taken from whoever was responsible for them, as a backup
  // (a pixel is the same wherever it was computed; a stalled slave may yet
  // deliver); a lost or dropped slave's are not (see drop_stale).
  for (std::size_t i = 0; i < j.slaves.size(); ++i)
    if (j.lost.count(j.slaves[i])) j.assembly->distrust(static_cast<std::uint32_t>(i));
  set_up_slaves();
  const PixelRange span = j.assembly->missing_span();
  const auto parts = equal_ranges(span.count, peers.size());
  j.reissued += span.count;
  j.issue += 1;
  spdlog::warn("master: job {} frame {}: re-issuing pixels {}..{} to {} slaves (issue {})", j.id, j.frame, span.first,
               span.first + span.count, peers.size(), j.issue);
  // No bricks are dealt with a re-issue: the deal went with frame 1's first issue.
  for (std::size_t i = 0; i < peers.size(); ++i) {
    const PixelRange part{span.first + parts[i].first, parts[i].count};
    j.assembly->assign(part, static_cast<std::uint32_t>(position_in_job(peers[i].id)));
    j.standing[peers[i].id].last_progress = now;
    send_work(peers[i].id, NewComputation{j.id, j.frame, to_msg(j.camera), part, {}, 0, j.issue, {}});
  }
}

void MasterCore::drop_from_job(double now, SlaveInfo& s, const std::string& why, bool then_reissue) {
  Job& j = *job_;
  if (!j.dropped.insert(s.id).second) return;
  j.last_loss = fmt::format("slave {} was dropped from the job: {}", s.name, why);
  spdlog::warn("master: job {} frame {}: slave {} ({}) dropped from the job: {}", j.id, j.frame, s.name, s.id, why);
  j.set_up.erase(s.id);
  if (j.ending || position_in_job(s.id) < 0 || j.lost.count(s.id)) return;
  j.lost.insert(s.id);
  send(s.peer, FrameEnd{j.id, j.frame});  // it stops computing what nobody will take from it
  if (then_reissue) reissue(now);
}

double MasterCore::stall_deadline(SlaveId id) const {
  const Job::Standing& st = job_->standing.at(id);
  const std::uint32_t left = job_->assembly->outstanding(static_cast<std::uint32_t>(position_in_job(id)));
  const double expected = st.pixels_per_s > 0 ? left / st.pixels_per_s : 0;
  return st.last_progress + std::max(opts_.stall_floor_s, 4 * expected);
}

std::vector<SlaveId> MasterCore::holding_pixels() const {
  std::vector<SlaveId> out;
  const Job& j = *job_;
  for (std::size_t i = 0; i < j.slaves.size(); ++i)
    if (!j.lost.count(j.slaves[i]) && j.assembly->outstanding(static_cast<std::uint32_t>(i)) > 0)
      out.push_back(j.slaves[i]);
  return out;
}

double MasterCore::progress_due() const {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  if (!job_ || job_->ending || !job_->assembly) return kNever;
  const std::vector<SlaveId> holding = holding_pixels();
  if (holding.empty()) return kNever;
  double due = -kNever;
  for (SlaveId id : holding) {
    if (job_->stalled.count(id)) return kNever;  // its backup is under way
    due = std::max(due, stall_deadline(id));
  }
  return due;
}

// Progress, not just liveness: a slave that heartbeats but computes nothing
// (or was handed pixels it never heard of) would hold its frame forever.
// Once every pixel still missing is a stalled slave's, they go to the others;
// with no other slave left, to the same ones again under a new issue (which
// makes them ask afresh for the bricks they wait for).
void MasterCore::check_progress(double now) {
  if (now < progress_due()) return;
  Job& j = *job_;
  const std::vector<SlaveId> holding = holding_pixels();
  const bool others = active_peers().size() > holding.size();
  for (SlaveId id : holding) {
    SlaveInfo& s = slaves_.at(id);
    auto& st = j.standing[id];
    const double silent = now - st.last_progress;
    if (++st.stalls >= opts_.max_stalls) {
      drop_from_job(now, s, fmt::format("no progress for {:.1f} s, {} times in this job", silent, st.stalls), false);
      continue;
    }
    spdlog::warn("master: job {} frame {}: slave {} ({}) made no progress for {:.1f} s; its {} pixels go to {}", j.id,
                 j.frame, s.name, s.id, silent, j.assembly->outstanding(position_in_job(id)),
                 others ? "the others" : "it again");
    if (others) j.stalled.insert(id);
  }
  reissue(now);
}

}  // namespace vrc::master
