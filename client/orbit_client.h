// The client's side of an orbit job, without I/O, as the master's and the
// slave's cores are: it takes the master's messages and the time, and says
// what to send the master and what happened (a line of progress, a frame to
// write, the end). `vrc orbit` drives it from its socket and the clock and
// writes the frames it hands out; the simulated cluster (tests/support/
// cluster_sim.h) drives the same core on its virtual clock.
//
// It submits the job at start(); heartbeats the master once the job is
// accepted (at the interval JobAccepted gives) and counts it gone after
// `liveness` intervals without a word; fails the job when no progress (an
// acceptance, a queue report, a frame) came for `timeout_s` unless the job
// is queued; and hands out each frame once, in order, put together from the
// results the master relays (frame_pixels.h), inflated and checked against
// the job's size.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "frame_pixels.h"
#include "proto/messages.h"

namespace vrc::cli {

struct OrbitClientOptions {
  std::string master = "the master";  // its endpoint, for the messages
  double timeout_s = std::numeric_limits<double>::infinity();
  bool keyed = false;  // CURVE with --master-key: a silent master may hold another key
};

class OrbitClient {
 public:
  struct Status {  // a phase of the job, for the progress display
    std::string text;
  };
  struct Frame {  // the next frame, whole, of the job's size
    DeliveredFrame frame;
  };
  struct Done {};
  struct Failed {
    std::string why;
    // True once the job was accepted and the failure is the job's (the
    // master's report, silence, a time-out): the caller then says which
    // frames it wrote and writes the job's statistics.
    bool report = false;
  };
  using Event = std::variant<Status, Frame, Done, Failed>;

  OrbitClient(proto::SubmitJob job, OrbitClientOptions opt);

  void start(double now);
  void handle(double now, proto::Message m);
  void tick(double now);
  double next_wakeup() const;
  // Leaving mid-job (an error, Ctrl-C): asks the master to cancel it. False
  // if there is nothing to cancel (no job yet, or it is over).
  bool cancel();

  std::vector<proto::Message> take_outbox() { return std::exchange(outbox_, {}); }
  std::vector<Event> take_events() { return std::exchange(events_, {}); }

  std::optional<proto::JobId> job() const { return job_; }
  bool finished() const { return finished_; }
  std::uint32_t total() const { return static_cast<std::uint32_t>(spec_.azimuths_deg.size()); }
  std::uint32_t frames_handed_out() const { return next_frame_ - 1; }

 private:
  // `master_ended`: the master ended the job, or is gone (nothing to cancel).
  void fail(std::string why, bool report, bool master_ended);
  void on(double now, const proto::JobAccepted& m);
  void on(double now, const proto::JobQueued& m);
  void on(double now, proto::FrameDelivery m);
  void on(proto::ComputationResult m);
  // The pixels of `frame` so far; null (having failed the job if the master
  // is at fault) if they cannot be this job's.
  FramePixels* pixels_of(proto::JobId job, std::uint32_t frame);

  proto::SubmitJob spec_;
  OrbitClientOptions opt_;
  std::vector<proto::Message> outbox_;
  std::vector<Event> events_;
  std::optional<proto::JobId> job_;
  bool over_ = false;      // ended at the master (done, failed, cancelled) or the master gone: nothing to cancel
  bool finished_ = false;  // done or failed here: no more events
  bool queued_ = false;    // accepted, behind other jobs or waiting for slaves: the heartbeats guard it
  std::uint32_t next_frame_ = 1;
  std::map<std::uint32_t, FramePixels> pixels_;  // by frame: the one due and the next
  double heartbeat_s_ = 0;                       // 0 until accepted
  std::uint32_t liveness_ = 0;
  double last_heard_ = 0, last_sent_ = 0, last_progress_ = 0;
};

}  // namespace vrc::cli
