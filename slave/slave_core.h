// The slave as a state machine without I/O (DESIGN.md, invariant 3). The
// daemon's zmq_poll loop and the multi-node tests drive the same code: they
// hand it messages and the time, let it run rounds of its ray processes, and
// send what it puts in its outbox.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "brick_database.h"
#include "common/config/cluster_defaults.h"
#include "common/config/limits.h"
#include "common/render/frame_setup.h"
#include "proto/messages.h"
#include "proto/reject_log.h"
#include "ray_processes.h"

namespace vrc::slave {

struct SlaveOptions {
  std::string name = "slave";
  std::string endpoint;                         // where neighbours reach this slave
  std::uint32_t processes = kDefaultProcesses;  // Number_Of_Processes (the master's job setup may override)
  // Cost units a process runs per turn. A turn that ends early saves and
  // restores the ray's state; at 256 the slaves of a 2-slave 512x512 CT
  // orbit spent about a sixth more CPU than one process rendering the same
  // frames. A turn of 16384 units is still well under a millisecond, so
  // messages are still taken between rounds within the loop's 2 ms slice.
  std::uint32_t budget = 16384;
  double heartbeat_s = kDefaultHeartbeatMs / 1000.0;
  double request_timeout_s = 3.0;  // then ask the master, which always has the data
  // A request not served after this many forwards goes to the master, which
  // sends it on to a slave it believes holds the brick, or serves it. The
  // paper's chain runs to its end; with hundreds of slaves a request for a
  // brick nobody near holds crossed most of them, a poll slice's wait at each.
  // bench/scale, CT 2048x2048, 10 Gbit/s, 8 frames, the master sending
  // requests on: 64 slaves 0.41 s at 16, 0.37 s at 2, 0.38 s at 0; 256
  // slaves 0.42, 0.40, 0.41 s. (Before the master sent requests on, 512
  // slaves: 135,000 forwards a frame unbounded, 25,000 at 16.)
  std::uint32_t max_forwards = 2;
  std::uint64_t max_image_pixels = Limits{}.max_image_pixels;  // a job's frames hold a result per pixel
  // CURVE on: a neighbour's message must come with the key listed for the
  // slave its connection names ("slave NAME", the ZAP user id).
  bool authenticated = false;
  // The process's peak resident memory, for FrameStats: the daemon's
  // peak_rss_bytes(); none in a simulation, whose slaves share a process.
  std::function<std::uint64_t()> peak_memory;
};

// Which socket a message came in on: the connection to the master, or the
// inbox neighbours send to. Each carries its own kinds of message only.
enum class Link : std::uint8_t { Master, Neighbour };

// Who sent a message, as its connection says: on the inbox, the routing id
// its neighbour's socket gave (the neighbour's name) and, with CURVE, the
// name its key is listed under. A message's own sender field is checked
// against these, never believed.
struct Connection {
  std::string routing_id;
  std::string key;
};

struct Send {
  proto::SlaveId to;  // a slave id, or proto::kMaster
  proto::Message msg;
};

class SlaveCore {
 public:
  explicit SlaveCore(SlaveOptions opts);
  ~SlaveCore();

  // Says Hello to the master (again, after a reconnect).
  void start(double now);
  // Stopping: sends the pixels finished so far and Goodbye, so the master
  // drops this slave at once instead of after `liveness` heartbeats.
  void leave(double now);
  void handle(double now, proto::Message msg, Link link, const Connection& from = {});
  // Resumes every running process once; returns the cost units spent.
  std::uint64_t run_round(double now);
  bool runnable() const;
  // Heartbeats and request time-outs. Each timer fires when now >= the time
  // next_wakeup() reported, computed by the same expression, so a driver that
  // wakes exactly then always finds the timer due.
  void tick(double now);
  double next_wakeup() const;
  // Time spent in run_round(), on the wall clock and on the thread's CPU clock.
  void add_busy_time(double seconds, double cpu_seconds);
  std::vector<Send> take_outbox();

  // For the driver, tests and logs.
  bool registered() const { return id_.has_value(); }
  double now() const { return now_; }
  // Hellos said so far: one more each time the master fell silent.
  std::uint64_t hellos() const { return hellos_; }
  // Hellos in a row the master has not answered: from the second on, the
  // daemon says it on a new connection (the old one may lead nowhere).
  std::uint32_t unanswered_hellos() const { return unanswered_hellos_; }
  // Why the master keeps refusing this slave (its name is a live slave's):
  // set once it refused kMaxRefusedHellos Hellos in a row; the daemon exits.
  const std::string& refused() const { return refused_; }
  proto::SlaveId id() const { return id_.value_or(0); }
  const std::string& name() const { return opts_.name; }
  std::string peer_endpoint(proto::SlaveId id) const;
  const proto::SlaveFrameStats& stats() const { return stats_; }
  std::uint64_t rejected() const { return rejects_.total(); }
  std::uint64_t rejected(proto::Refusal why) const { return rejects_.count(why); }
  // The slaves of the current (or last) frame, whom messages may go to.
  bool knows_peer(proto::SlaveId id) const { return known_peer(id); }
  const Dataset* dataset(std::uint64_t hash);
  std::uint32_t pixels_remaining() const;
  bool in_frame() const { return frame_ != nullptr; }
  bool brick_movable(BrickId id) const { return db_.movable(id); }

 private:
  struct Job;
  struct Frame;
  void on(double now, const proto::Welcome& m);
  void on(double now, const proto::JobSetup& m);
  void on(double now, const proto::NewComputation& m);
  void on(double now, const proto::FrameEnd& m);
  void on(double now, const proto::JobEnded& m);
  void on(double now, const proto::VoxelRequest& m);
  void on(double now, const proto::HelpOffer& m);
  void on(double now, const proto::HelpReply& m);
  void on(double now, const proto::NotifyWork& m);
  void on(double, const proto::Heartbeat&) {}  // any message from the master is one: handle() took it
  void on(double now, const proto::ErrorMsg& m);
  template <class M>
  void on(double now, const M&) {
    reject(now, std::string(proto::message_name<M>()) + ": not a message slaves take", proto::Refusal::Unexpected);
  }
  void on_voxel_data(double now, const proto::VoxelData& m, Link link);
  void reject(double now, const std::string& what, proto::Refusal why);
  bool known_peer(proto::SlaveId id) const;
  // False (and refused) if the message did not come from where it says.
  bool admit(double now, const proto::Message& msg, Link link, const Connection& from);

  bool current(proto::JobId job, std::uint32_t frame) const;
  bool current(proto::JobId job, std::uint32_t frame, std::uint32_t issue) const;
  void send(proto::SlaveId to, proto::Message m);
  void request_brick(double now, BrickId brick, std::uint32_t pixel);
  void flush_results();
  void idle_actions();
  void notify_if_worth_it();
  std::optional<proto::SlaveId> neighbour(int side) const;  // side -1: up, +1: down
  std::vector<proto::SlaveId> victims() const;              // Frame::victims, made
  double master_deadline() const;
  // The slave's timers, one table: each entry is when a timer is due and, by
  // its kind, what firing it does. next_wakeup() is the earliest due; tick()
  // fires the due ones in the table's order, each checking again that it
  // still is (a silent master's Hello, first, drops the frame and its requests).
  enum class Timer : std::uint8_t { MasterSilent, Heartbeat, Request };
  struct Deadline {
    double due;
    Timer timer;
    BrickId brick = 0;  // Request's: a brick asked for and not yet come
  };
  template <class Visit>
  void for_each_deadline(Visit&& visit) const;
  void fire(double now, const Deadline& d);

  SlaveOptions opts_;
  std::optional<proto::SlaveId> id_;
  BrickDatabase db_;
  std::unique_ptr<Job> job_;
  std::unique_ptr<Frame> frame_;
  RayProcesses procs_;
  proto::SlaveFrameStats stats_;
  std::map<proto::SlaveId, proto::Peer> peers_;       // the slaves of the latest frame's order
  std::map<std::string, proto::SlaveId> peer_named_;  // the same by name: their connections' routing ids
  proto::RejectLog rejects_;
  std::vector<Send> outbox_;
  double last_to_master_ = -1e300;
  // The master's silence: past liveness heartbeats, say Hello again (it may
  // have restarted), backing off up to kMaxHelloBackoff between tries.
  double last_from_master_ = 0;
  double hello_backoff_ = 0;
  std::uint64_t hellos_ = 0;
  std::uint32_t unanswered_hellos_ = 0;
  std::uint32_t hellos_refused_ = 0;
  bool awaiting_welcome_ = false;
  std::string refused_;
  std::uint32_t liveness_ = 3;
  double now_ = 0;
};

}  // namespace vrc::slave
