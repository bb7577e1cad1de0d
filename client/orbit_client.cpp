#include "orbit_client.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "common/render/pixel_format.h"
#include "progress_line.h"

namespace vrc::cli {

OrbitClient::OrbitClient(proto::SubmitJob job, OrbitClientOptions opt) : spec_(std::move(job)), opt_(std::move(opt)) {}

void OrbitClient::start(double now) {
  outbox_.push_back(spec_);
  last_sent_ = last_heard_ = last_progress_ = now;
  events_.push_back(Status{fmt::format("submitted to {}: the master loads and checks {}", opt_.master, spec_.volume)});
}

void OrbitClient::fail(std::string why, bool report, bool master_ended) {
  finished_ = true;
  over_ = over_ || master_ended;
  events_.push_back(Failed{std::move(why), report});
}

bool OrbitClient::cancel() {
  if (!job_ || over_) return false;
  outbox_.push_back(proto::CancelJob{*job_});
  over_ = finished_ = true;
  return true;
}

void OrbitClient::handle(double now, proto::Message msg) {
  last_heard_ = now;
  if (finished_) return;
  if (const auto* m = std::get_if<proto::JobRejected>(&msg)) return fail(m->reason, false, true);
  if (const auto* m = std::get_if<proto::JobAccepted>(&msg)) return on(now, *m);
  if (const auto* m = std::get_if<proto::JobQueued>(&msg)) return on(now, *m);
  if (auto* m = std::get_if<proto::ComputationResult>(&msg)) return on(std::move(*m));
  if (auto* m = std::get_if<proto::FrameDelivery>(&msg)) return on(now, std::move(*m));
  if (const auto* m = std::get_if<proto::JobFailed>(&msg)) {
    if (job_ && m->job != *job_) return;
    return fail(fmt::format("job {} failed: {} (the master delivered {} of {} frames)", m->job, m->reason,
                            m->frames_delivered, total()),
                true, true);
  }
  if (const auto* m = std::get_if<proto::JobDone>(&msg)) {
    if (job_ && m->job != *job_) return;
    if (frames_handed_out() != total())
      return fail(fmt::format("the master ended job {} after {} of {} frames", m->job, frames_handed_out(), total()),
                  true, true);
    over_ = finished_ = true;
    events_.push_back(Done{});
  }
  // Anything else is not for a client: ignored.
}

void OrbitClient::on(double now, const proto::JobAccepted& m) {
  if (job_) return;
  job_ = m.job;
  last_progress_ = now;
  heartbeat_s_ = std::max<std::uint32_t>(1, m.heartbeat_ms) / 1000.0;
  liveness_ = std::max<std::uint32_t>(1, m.liveness);
  if (m.frames != total())
    return fail(
        fmt::format("the master accepted job {} with {} frames, not the {} submitted", m.job, m.frames, total()), false,
        false);
  events_.push_back(
      Status{fmt::format("job {} accepted by {}: {} of {}x{}, {}", m.job, opt_.master, plural(m.frames, "frame"),
                         spec_.width, spec_.height, plural(m.slaves, "slave"))});
}

void OrbitClient::on(double now, const proto::JobQueued& m) {
  if (!job_ || m.job != *job_) return;
  // Time in the queue is not the frames' time: the time-out counts from the start.
  last_progress_ = now;
  queued_ = !m.started;
  if (m.started)
    events_.push_back(Status{fmt::format("job {} started on {}; {} ({:.1f} MB) dealt to them for frame 1", m.job,
                                         plural(m.slaves, "slave"), plural(m.bricks_dealt, "brick"),
                                         static_cast<double>(m.bytes_dealt) / 1e6)});
  else if (m.ahead > 0)
    events_.push_back(Status{fmt::format("job {} queued: {} ahead of it", m.job, plural(m.ahead, "job"))});
  else if (m.missing_slaves > 0)
    events_.push_back(Status{fmt::format("job {} waits up to {:.0f} s for {} of the master's config to register", m.job,
                                         m.wait_s, plural(m.missing_slaves, "slave"))});
}

FramePixels* OrbitClient::pixels_of(proto::JobId job, std::uint32_t frame) {
  if (!job_ || job != *job_) {
    spdlog::warn("pixels of job {} that is not ours were dropped", job);
    return nullptr;
  }
  // A frame's pixels come while the one before waits for its statistics, never
  // later; what would be more is the master's error, and would grow without end.
  if (frame < next_frame_) return nullptr;  // a repeat
  if (frame > next_frame_ + 1) {
    fail(fmt::format("the master sent pixels of frame {} while frame {} was due", frame, next_frame_), false, false);
    return nullptr;
  }
  return &pixels_.try_emplace(frame, spec_.width, spec_.height, static_cast<PixelFormat>(spec_.pixel_format))
              .first->second;
}

void OrbitClient::on(proto::ComputationResult m) {
  const std::uint32_t frame = m.frame;
  FramePixels* f = pixels_of(m.job, frame);
  if (!f) return;
  if (const std::string bad = f->add(std::move(m)); !bad.empty())
    fail(fmt::format("frame {} from the master is malformed: {}", frame, bad), false, false);
}

void OrbitClient::on(double now, proto::FrameDelivery m) {
  if (!job_ || m.job != *job_) {
    spdlog::warn("a frame of job {} that is not ours was dropped", m.job);
    return;
  }
  if (m.frame < next_frame_) return;  // a repeat
  if (m.frame != next_frame_)
    return fail(fmt::format("the master sent frame {} where frame {} was due", m.frame, next_frame_), false, false);
  FramePixels* f = pixels_of(m.job, m.frame);
  if (!f) return;
  Frame done;
  if (const std::string bad = f->finish(std::move(m), done.frame); !bad.empty())
    return fail(fmt::format("frame {} from the master is malformed: {}", next_frame_, bad), false, false);
  pixels_.erase(next_frame_);
  ++next_frame_;
  last_progress_ = now;
  events_.push_back(std::move(done));
}

void OrbitClient::tick(double now) {
  if (finished_) return;
  if (heartbeat_s_ > 0 && now >= last_heard_ + heartbeat_s_ * liveness_)
    return fail(fmt::format("the master at {} stopped answering: nothing heard for {:.1f} s while frame {} of {} was "
                            "due (it heartbeats every {:.0f} ms)",
                            opt_.master, now - last_heard_, next_frame_, total(), heartbeat_s_ * 1000),
                true, true);
  if (!queued_ && now >= last_progress_ + opt_.timeout_s) {
    if (!job_)
      return fail(fmt::format("no answer from the master at {} within {:g} s: is it running and reachable{}?",
                              opt_.master, opt_.timeout_s,
                              opt_.keyed ? ", and is --master-key its public key (a master with another key "
                                           "cannot read this client's handshake and stays silent)"
                                         : ""),
                  false, false);
    return fail(fmt::format("the master at {} delivered no frame for {:g} s while frame {} of {} was due (raise "
                            "--timeout for slow frames)",
                            opt_.master, opt_.timeout_s, next_frame_, total()),
                true, false);
  }
  if (heartbeat_s_ > 0 && now >= last_sent_ + heartbeat_s_) {
    outbox_.push_back(proto::Heartbeat{});
    last_sent_ = now;
  }
}

double OrbitClient::next_wakeup() const {
  if (finished_) return std::numeric_limits<double>::infinity();
  double t = queued_ ? std::numeric_limits<double>::infinity() : last_progress_ + opt_.timeout_s;
  if (heartbeat_s_ > 0) t = std::min({t, last_sent_ + heartbeat_s_, last_heard_ + heartbeat_s_ * liveness_});
  return t;
}

}  // namespace vrc::cli
