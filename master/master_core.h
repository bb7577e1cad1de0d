// The master as a state machine without I/O (DESIGN.md, invariant 3):
// registration and liveness of slaves and clients, the job queue, the
// weighted partition of each frame, the initial brick distribution, assembly,
// delivery, re-issue after a loss or a stall, and status reports. Peers are
// named by their ZeroMQ routing ids and, with CURVE, by the name their key is
// listed under (the ZAP user id); the driver moves the bytes. What a message
// says of its own sender is checked against those, never believed.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/config/cluster_defaults.h"
#include "common/config/limits.h"
#include "common/volume/bricks.h"
#include "master/brick_holdings.h"
#include "proto/messages.h"
#include "proto/reject_log.h"

namespace vrc::proto {
struct Peer;
}

namespace vrc::master {

enum class Split : std::uint8_t {
  Cost,   // by the previous frame's per-pixel cost (the paper's view coherence)
  Equal,  // evenly, every frame
  // Equalizer's load balancer: each slave's share of the pixels moves half-way
  // from its last one towards its speed's share (pixels a second last frame).
  SlaveTime,
};

struct MasterOptions {
  std::uint32_t heartbeat_ms = kDefaultHeartbeatMs;
  std::uint32_t liveness = kDefaultLiveness;  // heartbeats missed before a slave counts as lost
  std::uint32_t processes = kDefaultProcesses;
  std::uint32_t minimum_cooperate_limit = kDefaultMinimumCooperateLimit;
  std::vector<std::string> slave_order;  // names from the config, up to down
  double frame_stats_timeout_s = 2.0;
  double wait_for_slaves_s = 5.0;  // a job waits this long for every configured slave
  Limits limits;
  // CURVE on: every message comes with its key's listed name, which decides
  // the sender's role ("slave NAME" may say Hello as NAME, "client ..." may submit).
  bool authenticated = false;
  // A frame whose missing pixels all belong to slaves that have made no
  // progress for this long (or for four times what their own pace says the
  // pixels should take, if longer) gives those pixels to the others as a backup.
  double stall_floor_s = 6.0;
  std::uint32_t max_stalls = 2;                     // in one job: then the slave is dropped from it
  std::uint32_t max_refusals = 3;                   // results with pixels not its own, in one job: dropped
  std::uint32_t max_restarts = 3;                   // Hellos mid-frame (each re-issues the frame), in one job: dropped
  PixelPacking pack_pixels = kDefaultPixelPacking;  // how slaves pack their results, which reach the client so
  // A brick request that reaches the master goes on to a slave believed to
  // hold the brick; false: the master serves it (bench/scale compares both).
  bool redirect_requests = true;
  // How frames after the first are split, and whom a slave that runs dry
  // offers help. The paper's are the defaults; bench/scale alone sets the
  // others, to compare the schedulers on the same rays.
  Split split = Split::Cost;
  bool help_any_slave = false;  // JobSetup::help_any_slave
  // The process's peak resident memory, for each frame's statistics
  // (master_peak_rss_bytes): the daemon's peak_rss_bytes(); none in a simulation.
  std::function<std::uint64_t()> peak_memory;
  // The most of frame 1's deal a slave has on its way, unconfirmed
  // (DealReceived): 32 MiB, which loopback and a LAN keep full between its
  // confirmations (every eighth of it, JobSetup::deal_confirm_bytes), where
  // sending a dataset of gigabytes at once queued hundreds of megabytes at
  // both ends.
  std::uint64_t deal_window_bytes = std::uint64_t{32} << 20;
};

// A dataset as a job names it: the path the client gave, the DICOM series
// in it (empty: the only one, or not DICOM), and the brick size.
struct DatasetRequest {
  std::string path;
  std::string series;
  int brick_size = 0;
};
// Loads (and bricks) a dataset; throws with a message for the client.
using VolumeLoader = std::function<std::shared_ptr<const BrickedVolume>(const DatasetRequest&)>;

// A dataset the core needs loaded: the driver loads it off its loop and
// hands it back with MasterCore::loaded().
struct LoadRequest {
  std::uint64_t token = 0;
  DatasetRequest dataset;
};

struct Out {
  std::string peer;
  proto::Message msg;
};

class MasterCore {
 public:
  // With a loader, datasets load within handle() (the tests' way); without
  // one (nullptr), handle() asks for them through take_loads().
  MasterCore(MasterOptions opts, VolumeLoader loader);
  ~MasterCore();

  // `key`: the ZAP user id of the connection ("slave s1", "client alice"), empty without CURVE.
  void handle(double now, const std::string& peer, proto::Message msg, const std::string& key = {});
  void tick(double now);
  double next_wakeup() const;
  std::vector<Out> take_outbox();
  std::vector<LoadRequest> take_loads() { return std::exchange(loads_, {}); }
  // The load of take_loads()'s `token` is done: the volume, or nullptr and why not.
  void loaded(double now, std::uint64_t token, std::shared_ptr<const BrickedVolume> volume, const std::string& error);

  // What a slave did in the last frame it was part of, for `vrc status`.
  struct LastFrame {
    proto::JobId job = 0;
    std::uint32_t frame = 0;  // 0: none yet
    bool lost = false;
    std::uint32_t assigned = 0, computed = 0;
    std::optional<proto::SlaveFrameStats> stats;  // its own report, if it came
  };
  struct SlaveInfo {
    proto::SlaveId id = 0;
    std::string name, peer, endpoint;
    std::uint32_t processes = 0;
    double last_seen = 0;
    bool alive = false;
    LastFrame last_frame;
    // Its own lines a peer can repeat at will (a Hello or goodbye loop): a few a second.
    proto::RateLimit lines{1.0, 3};
  };
  // Alive slaves in neighbour order.
  std::vector<const SlaveInfo*> order() const;
  bool busy() const { return job_ != nullptr; }
  std::uint64_t rejected() const { return rejects_.total(); }
  std::uint64_t rejected(proto::Refusal why) const { return rejects_.count(why); }

 private:
  struct Job;
  struct Finished;
  void on(double now, const std::string& peer, const proto::Hello& m);
  void on(double now, const std::string& peer, const proto::SubmitJob& m);
  // Moves what it takes of `m` on to the client.
  void on(double now, const std::string& peer, proto::ComputationResult& m);
  void on(double now, const std::string& peer, const proto::FrameStats& m);
  void on(double now, const std::string& peer, const proto::VoxelRequest& m);
  // A live slave of the frame, other than the request's origin and last hop,
  // believed to hold its brick.
  std::optional<proto::SlaveId> holder_for(const proto::VoxelRequest& m) const;
  void on(double now, const std::string& peer, const proto::ErrorMsg& m);
  void on(double now, const std::string& peer, const proto::HelpReply& m);
  void on(double, const std::string&, const proto::Heartbeat&) {}  // any message is one: handle() took it
  void on(double now, const std::string& peer, const proto::Goodbye& m);
  void on(double now, const std::string& peer, const proto::CancelJob& m);
  void on(double now, const std::string& peer, const proto::StatusRequest& m);
  void on(double now, const std::string& peer, const proto::DealReceived& m);
  template <class M>
  void on(double now, const std::string&, const M&) {
    rejects_.reject(now, std::string(proto::message_name<M>()) + ": not a message the master takes",
                    proto::Refusal::Unexpected);
  }

  // Who may send what, and whether the body's own sender is its connection's.
  bool admit(double now, const std::string& peer, const proto::Message& msg, const std::string& key);
  SlaveInfo* slave_by_peer(const std::string& peer);
  SlaveInfo* slave_by_id(proto::SlaveId id);
  int position_in_job(proto::SlaveId id) const;
  void send(const std::string& peer, proto::Message m);
  void start_next_job(double now);
  void announce_queue(double now);
  void start_frame(double now);
  void end_frame(double now);
  // Sends the finished frame; ends the job if it was the last.
  void deliver_frame(double now);
  void send_finished(Job& j);
  void fail_job(const std::string& reason);
  void lose_slave(double now, SlaveInfo& s, const std::string& why, bool orderly);
  // Out of the running job (it stays registered for the next): its pixels go to the others.
  void drop_from_job(double now, SlaveInfo& s, const std::string& why, bool then_reissue = true);
  void check_progress(double now);
  // When check_progress() acts if no pixel comes meanwhile (infinity: not while things stand).
  double progress_due() const;
  double stall_deadline(proto::SlaveId id) const;
  std::vector<proto::SlaveId> holding_pixels() const;  // slaves of the frame with pixels outstanding
  void deal(const std::vector<std::vector<BrickId>>& dealt);
  // The deal's pace (Job::Deal): a turn of the loop sends about 4 MiB, some
  // milliseconds (and MasterOptions::deal_window_bytes a slave at most).
  static constexpr std::uint64_t kDealBytesPerTurn = std::uint64_t{4} << 20;
  bool may_deal(std::size_t deal) const;  // Job::deals[deal]: its slave may take another brick now
  bool dealing() const;
  void deal_some(double now);
  void set_up_slaves();
  // Gives `peers`, the order the next NewComputations carry, its epoch: a new
  // one when it differs from the last.
  // The frame's ranges, one per slave of the frame, by opts_.split.
  std::vector<proto::PixelRange> split_pixels();
  void number_order(const std::vector<proto::Peer>& peers);
  // Sends `m` under the current order's epoch, with the order itself unless
  // the slave said it holds it.
  void send_work(proto::SlaveId to, proto::NewComputation m);
  void reissue(double now);
  void drop_stale(double now, const proto::ComputationResult& m, const SlaveInfo& s, const char* why);
  void note_client(double now, const std::string& peer);
  void drop_silent_clients(double now);
  void tell_slaves_job_ended(const Job& j);
  double client_timeout() const;

  // The master's timers, one table: each entry is when a timer is due and,
  // by its kind, what firing it does. next_wakeup() is the earliest due;
  // tick() fires the due ones in the table's order, each checking again that
  // it still is (one fired before it may have changed the state).
  enum class Timer : std::uint8_t { Heartbeat, SlaveSilent, ClientSilent, StatsLate, Progress, QueueWait, Deal };
  struct Deadline {
    double due;
    Timer timer;
    proto::SlaveId slave = 0;  // SlaveSilent's
  };
  template <class Visit>
  void for_each_deadline(Visit&& visit) const;
  void fire(double now, const Deadline& d);
  std::vector<proto::Peer> active_peers() const;
  std::uint32_t bricks_on_no_slave() const;

  MasterOptions opts_;
  VolumeLoader loader_;
  std::map<proto::SlaveId, SlaveInfo> slaves_;
  // Lookups that every message, or every frame, makes: a slave by its
  // connection, a name's place in the config's order.
  std::unordered_map<std::string, proto::SlaveId> slave_of_peer_;
  std::unordered_map<std::string, std::size_t> config_rank_;
  proto::SlaveId next_id_ = 1;
  std::deque<std::unique_ptr<Job>> queue_;
  std::map<std::uint64_t, std::unique_ptr<Job>> loading_;  // submitted, their dataset being loaded
  std::vector<LoadRequest> loads_;
  std::uint64_t next_load_ = 1;
  std::unique_ptr<Job> job_;
  proto::JobId next_job_ = 1;
  BrickHoldings holdings_;
  // A packed result, unpacked to be checked and read: one buffer for all, so
  // that unpacking a frame's results (21 MB at 2048 x 2048) does not fault
  // in fresh pages for each.
  proto::ComputationResult unpacked_;
  std::vector<Out> outbox_;
  proto::RejectLog rejects_{"master"};
  // Lines a peer can cause at will, one a second each.
  proto::RateLimit stale_log_, accepted_log_{1.0, 5};
  double last_heartbeat_ = -1e300;
};

}  // namespace vrc::master
