#include "master_core.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "brick_dealer.h"
#include "common/config/endpoint.h"
#include "common/render/auto_transfer_function.h"
#include "common/render/camera.h"
#include "common/render/frame_setup.h"
#include "common/render/visible_box.h"
#include "frame_assembly.h"
#include "job_checks.h"
#include "master_job.h"
#include "partition.h"
#include "proto/convert.h"
#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"

namespace vrc::master {

using namespace vrc::proto;

MasterCore::MasterCore(MasterOptions opts, VolumeLoader loader) : opts_(std::move(opts)), loader_(std::move(loader)) {
  for (std::size_t i = 0; i < opts_.slave_order.size(); ++i) config_rank_.emplace(opts_.slave_order[i], i);
}
MasterCore::~MasterCore() = default;

std::vector<Out> MasterCore::take_outbox() { return std::exchange(outbox_, {}); }
void MasterCore::send(const std::string& peer, Message m) {
  if (job_) ++job_->messages_sent;
  outbox_.push_back({peer, std::move(m)});
}

MasterCore::SlaveInfo* MasterCore::slave_by_peer(const std::string& peer) {
  const auto it = slave_of_peer_.find(peer);
  return it == slave_of_peer_.end() ? nullptr : slave_by_id(it->second);
}

MasterCore::SlaveInfo* MasterCore::slave_by_id(SlaveId id) {
  auto it = slaves_.find(id);
  return it == slaves_.end() ? nullptr : &it->second;
}

std::vector<const MasterCore::SlaveInfo*> MasterCore::order() const {
  std::vector<const SlaveInfo*> out;
  for (const auto& [id, s] : slaves_)
    if (s.alive) out.push_back(&s);
  auto rank = [&](const SlaveInfo* s) {
    const auto it = config_rank_.find(s->name);
    return std::pair{it == config_rank_.end() ? opts_.slave_order.size() : it->second,
                     s->id};  // configured first, then by arrival
  };
  std::sort(out.begin(), out.end(), [&](auto a, auto b) { return rank(a) < rank(b); });
  return out;
}

int MasterCore::position_in_job(SlaveId id) const {
  if (!job_) return -1;
  const auto it = job_->position.find(id);
  return it == job_->position.end() ? -1 : static_cast<int>(it->second);
}

void MasterCore::handle(double now, const std::string& peer, Message msg, const std::string& key) {
  if (!admit(now, peer, msg, key)) return;
  if (job_) ++job_->messages_received;
  note_client(now, peer);
  if (SlaveInfo* s = slave_by_peer(peer)) {
    s->last_seen = now;  // any message counts as a heartbeat
    if (!s->alive) {
      s->alive = true;  // back (say, after SIGSTOP): it rejoins the order from the next frame
      if (std::uint64_t held = 0; s->lines.allow(now, held))
        spdlog::info("master: slave {} ({}) is back ({} such lines held back)", s->name, s->id, held);
    }
  }
  std::visit([&](auto& m) { on(now, peer, m); }, msg);
}

void MasterCore::on(double now, const std::string& peer, const Hello& m) {
  // Names go into logs and the statistics' JSON; every slave connects to the endpoint.
  if (!valid_slave_name(m.name) || !valid_endpoint(m.endpoint) || m.processes < 1 || m.processes > 100000) {
    rejects_.reject(now,
                    fmt::format("Hello from a peer: a name of letters, digits, '-', '_' and '.' (up to 64), a "
                                "tcp:// or ipc:// endpoint and 1..100000 processes are needed"),
                    Refusal::Invalid);
    return;
  }
  SlaveInfo* s = nullptr;
  for (auto& [id, info] : slaves_)
    if (info.name == m.name) s = &info;
  // A connection is one slave: a slave's Hello binds its name to the
  // connection's routing id, and no one takes over another's name while it
  // lives (a restarted slave, on a connection of its own, gets in once its
  // predecessor is lost).
  if (const SlaveInfo* other = slave_by_peer(peer); other && other != s) {
    rejects_.reject(now, fmt::format("Hello as '{}' from the connection of slave {}", m.name, other->name),
                    Refusal::NameInUse);
    return;
  }
  if (s && s->alive && s->peer != peer) {
    rejects_.reject(now, fmt::format("Hello as live slave '{}' from another connection", m.name), Refusal::NameInUse);
    // Told, so that a second slave started under a taken name (compose
    // --scale with one --name) stops instead of retrying for ever.
    send(peer, ErrorMsg{fmt::format("the name '{}' is taken by a live slave reached at {}: give this one another "
                                    "--name",
                                    m.name, s->endpoint)});
    return;
  }
  if (!s && slaves_.size() >= kMaxFrameSlaves) {
    rejects_.reject(now, fmt::format("Hello from new slave '{}': {} slaves are known already", m.name, kMaxFrameSlaves),
                    Refusal::TooMany);
    return;
  }
  if (!s) {
    const SlaveId id = next_id_++;
    s = &slaves_[id];
    s->id = id;
    s->name = m.name;
  }
  // A Hello comes from a process that holds no work: a new one, a restarted
  // one, or one that gave up on a silent master and dropped its job. Either
  // way it has no job set up, and a restarted one no bricks.
  const bool had_work = job_ && position_in_job(s->id) >= 0 && !job_->lost.count(s->id);
  if (job_) job_->set_up.erase(s->id);
  holdings_.forget(s->id);
  // Nor the deal: what was on its way went with the old connection, and a
  // window it can no longer confirm would hold the rest back. Its rays ask
  // for the bricks they reach.
  if (Job::Deal* d = job_ ? job_->deal_of(s->id) : nullptr) *d = {s->id};
  // The old connection's entry is this slave's unless another slave has said Hello on it since.
  if (const auto old = slave_of_peer_.find(s->peer); old != slave_of_peer_.end() && old->second == s->id)
    slave_of_peer_.erase(old);
  s->peer = peer;
  slave_of_peer_[peer] = s->id;
  s->endpoint = m.endpoint;
  s->processes = m.processes;
  s->last_seen = now;
  s->alive = true;
  if (std::uint64_t held = 0; s->lines.allow(now, held))
    spdlog::info("master: slave {} ({}) joined, endpoint {}{}", s->name, s->id, m.endpoint,
                 held ? fmt::format(" ({} such lines held back)", held) : "");
  send(peer, Welcome{s->id, opts_.heartbeat_ms, opts_.liveness});
  if (had_work && !job_->ending) {
    // Its pixels of this frame are gone: hand the missing ones out again, to
    // it as well. A slave that keeps starting afresh would have the frame
    // re-issued at every Hello: past a few, it is out of the job.
    if (++job_->standing[s->id].restarts > opts_.max_restarts) {
      drop_from_job(now, *s, fmt::format("it started afresh {} times in this job", job_->standing[s->id].restarts));
    } else {
      spdlog::warn("master: job {} frame {}: slave {} ({}) started afresh; its work in this frame is gone", job_->id,
                   job_->frame, s->name, s->id);
      reissue(now);
    }
  }
  if (!job_) start_next_job(now);
}

void MasterCore::on(double now, const std::string& peer, const SubmitJob& m) {
  auto job = std::make_unique<Job>();
  try {
    const auto& lim = opts_.limits;
    const auto theirs = static_cast<std::size_t>(
        std::count_if(queue_.begin(), queue_.end(), [&](const auto& j) { return j->client == peer; }) +
        std::count_if(loading_.begin(), loading_.end(), [&](const auto& l) { return l.second->client == peer; }) +
        (job_ && job_->client == peer));
    if (theirs >= lim.max_jobs_per_client)
      throw ProtocolError(fmt::format("this client has {} jobs queued or running, the master's limit", theirs));
    check_submission(m, lim, std::max(order().size(), opts_.slave_order.size()));
    // None: picked for the volume once it is loaded.
    if (!m.tf_json.empty()) job->tf = parse_transfer_function(nlohmann::json::parse(m.tf_json), "transfer function");
    job->settings = from_msg(m.settings);
  } catch (const std::exception& e) {
    rejects_.reject(now, std::string("a job from a client: ") + e.what(), Refusal::BadJob);
    send(peer, JobRejected{e.what()});
    return;
  }
  job->client = peer;
  job->client_seen = now;
  job->spec = m;
  // The load may take seconds: the driver runs it off the loop, which goes
  // on heartbeating (a load longer than heartbeat x liveness would otherwise
  // make every slave drop its job), and hands the volume back.
  const std::uint64_t token = next_load_++;
  loading_.emplace(token, std::move(job));
  DatasetRequest dataset{m.volume, m.series, m.brick_size};
  if (loader_) {
    std::shared_ptr<const BrickedVolume> volume;
    std::string error;
    try {
      volume = loader_(dataset);
    } catch (const std::exception& e) {
      error = e.what();
    }
    loaded(now, token, std::move(volume), error);
  } else {
    loads_.push_back({token, std::move(dataset)});
  }
}

void MasterCore::loaded(double now, std::uint64_t token, std::shared_ptr<const BrickedVolume> volume,
                        const std::string& error) {
  const auto it = loading_.find(token);
  if (it == loading_.end()) return;
  std::unique_ptr<Job> job = std::move(it->second);
  loading_.erase(it);
  const SubmitJob& m = job->spec;
  const std::string& peer = job->client;
  try {
    if (!volume) throw ProtocolError(error);
    if (job->spec.tf_json.empty()) {
      AutoTransferFunction a = auto_transfer_function(volume->intensity);
      spdlog::info("master: a job for '{}' asked for no transfer function: {}", job->spec.volume, a.why);
      job->spec.tf_json = to_json(a.tf).dump();  // what the slaves are set up with
      job->tf = std::move(a.tf);
    }
    check_step(job->settings, volume->meta);  // before any frame: FrameSetup would throw in start_frame
    job->volume_msg = check_dataset(m, *volume, opts_.limits);
    job->volume = std::move(volume);
  } catch (const std::exception& e) {
    rejects_.reject(now, std::string("a job from a client: ") + e.what(), Refusal::BadJob);
    send(peer, JobRejected{e.what()});
    return;
  }
  job->id = next_job_++;
  job->submitted_at = now;
  job->client_seen = now;  // a client heartbeats from JobAccepted on: the load's time is not its silence
  if (std::uint64_t held = 0; accepted_log_.allow(now, held))
    spdlog::info("master: job {} accepted: {} frames of {}x{} of {}{}", job->id, m.azimuths_deg.size(), m.width,
                 m.height, printable(m.volume), held ? fmt::format(" ({} such lines held back)", held) : "");
  send(peer, JobAccepted{job->id, static_cast<std::uint32_t>(m.azimuths_deg.size()),
                         static_cast<std::uint32_t>(std::max(order().size(), opts_.slave_order.size())),
                         opts_.heartbeat_ms, opts_.liveness});
  queue_.push_back(std::move(job));
  if (!job_) start_next_job(now);
  announce_queue(now);
}

void MasterCore::start_next_job(double now) {
  if (job_ || queue_.empty()) return;
  // Wait a while for every configured slave, then go with those present.
  const auto present = order();
  const bool all = std::all_of(opts_.slave_order.begin(), opts_.slave_order.end(), [&](const std::string& n) {
    return std::any_of(present.begin(), present.end(), [&](const SlaveInfo* s) { return s->name == n; });
  });
  const bool waited = now >= queue_.front()->submitted_at + opts_.wait_for_slaves_s;
  if (present.empty() || (!all && !waited)) {
    if (present.empty() && waited) {
      auto& j = *queue_.front();
      spdlog::error("master: job {} failed: no slave registered within {:.0f} s", j.id, opts_.wait_for_slaves_s);
      send(j.client, JobFailed{j.id,
                               "no slave registered with the master within " +
                                   std::to_string(static_cast<int>(opts_.wait_for_slaves_s)) + " s",
                               0});
      queue_.pop_front();
    }
    announce_queue(now);
    return;
  }
  job_ = std::move(queue_.front());
  queue_.pop_front();
  job_->refused_before = rejects_.counts();
  announce_queue(now);
  const JobId id = job_->id;
  const std::string client = job_->client;
  start_frame(now);
  // After the first frame's start (which may fail the job): its slaves and what it dealt them.
  if (job_ && job_->id == id)
    send(client, JobQueued{id, 0, 0, 0, true, static_cast<std::uint32_t>(job_->slaves.size()), job_->bricks_dealt,
                           job_->bytes_dealt});
}

// Each queued client hears where its job stands whenever that changes: how
// many jobs are ahead, or, first in line, which configured slaves it waits for.
void MasterCore::announce_queue(double now) {
  std::uint32_t ahead = job_ ? 1 : 0;
  for (auto& j : queue_) {
    JobQueued q{j->id, ahead++, 0, 0, false};
    std::vector<std::string> missing;
    if (q.ahead == 0) {
      const auto present = order();
      for (const std::string& n : opts_.slave_order)
        if (std::none_of(present.begin(), present.end(), [&](const SlaveInfo* s) { return s->name == n; }))
          missing.push_back(n);
      q.missing_slaves = static_cast<std::uint32_t>(missing.size());
      q.wait_s = std::max(0.0, j->submitted_at + opts_.wait_for_slaves_s - now);
    }
    if (q.ahead == j->told_ahead && q.missing_slaves == j->told_missing) continue;
    if (q.missing_slaves > 0 && j->told_missing == ~0u)
      spdlog::info("master: job {} waits up to {:.1f} s for configured slaves not registered: {}", j->id, q.wait_s,
                   fmt::join(missing, ", "));
    j->told_ahead = q.ahead;
    j->told_missing = q.missing_slaves;
    send(j->client, q);
  }
}

void MasterCore::start_frame(double now) {
  Job& j = *job_;
  // The order is taken afresh each frame: slaves that joined come in, lost ones drop out.
  j.slaves.clear();
  j.lost.clear();
  j.stalled.clear();
  j.refused_pixels.clear();
  j.issue = 0;
  j.reissued = 0;
  j.stale_pixels = 0;
  j.earlier_frames_pixels = 0;
  j.result_bytes = 0;
  j.messages_received = j.messages_sent = 0;
  for (const SlaveInfo* s : order())
    if (!j.dropped.count(s->id)) j.slaves.push_back(s->id);
  // Each slave adds its statistics to the frame's delivery, which must fit one message.
  std::size_t fit = j.slaves.size();
  while (fit > 1 && delivery_bytes(j.spec, fit) > opts_.limits.max_message_bytes) --fit;
  if (fit < j.slaves.size()) {
    if (std::exchange(j.slaves_capped_at, fit) != fit)
      spdlog::warn(
          "master: job {}: {} of {} slaves take part: a frame's delivery with more would pass "
          "limits.max_message_bytes ({})",
          j.id, fit, j.slaves.size(), opts_.limits.max_message_bytes);
    j.slaves.resize(fit);
  }
  j.position.clear();
  for (std::size_t i = 0; i < j.slaves.size(); ++i) j.position.emplace(j.slaves[i], i);
  if (j.slaves.empty()) {
    fail_job("no slave is alive");
    start_next_job(now);
    return;
  }
  set_up_slaves();
  j.frame += 1;
  const SubmitJob& s = j.spec;
  const Projection projection = s.orthographic ? Projection::Orthographic : Projection::Perspective;
  if (s.explicit_camera) {
    j.camera = turned(
        explicit_camera(j.volume->meta, from_msg(s.eye), from_msg(s.center), from_msg(s.up), s.fov_deg, projection),
        s.azimuths_deg[j.frame - 1]);
  } else {
    OrbitSpec orbit;
    orbit.up_axis = from_msg(s.up_axis);
    orbit.azimuth_deg = s.azimuths_deg[j.frame - 1];
    orbit.elevation_deg = s.elevation_deg;
    orbit.distance = s.distance;
    orbit.fov_deg = s.fov_deg;
    orbit.projection = projection;
    if (s.fit_visible) orbit.fit = visible_box(j.volume->meta, j.tf, j.settings);
    j.camera = orbit_camera(j.volume->meta, orbit, static_cast<double>(s.width) / s.height);
  }
  j.ranges = split_pixels();
  if (j.spare) {
    j.assembly = std::move(j.spare);
    j.assembly->restart();
  } else {
    j.assembly = std::make_unique<FrameAssembly>(s.width, s.height, static_cast<PixelFormat>(s.pixel_format));
  }
  for (std::size_t i = 0; i < j.slaves.size(); ++i) {
    j.assembly->assign(j.ranges[i], static_cast<std::uint32_t>(i));
    j.standing[j.slaves[i]].last_progress = now;
  }
  j.frame_started = now;
  // Before frame 1 the bricks no slave holds yet are dealt out as slabs
  // matched to the bands. The master renders nothing: this frame's setup is
  // the only one it needs.
  std::vector<std::vector<BrickId>> dealt(j.slaves.size());
  if (j.frame == 1) {
    const FrameSetup setup(j.volume->meta, j.tf, j.settings, j.camera, static_cast<int>(s.width),
                           static_cast<int>(s.height));
    j.transparent_bricks = setup.transparent_bricks();
    dealt = deal_bricks(setup, j.ranges);
    for (auto& bricks : dealt)
      std::erase_if(bricks, [&](BrickId b) {
        const auto& holders = holdings_.holders(j.volume->meta.content_hash, b);
        return std::any_of(holders.begin(), holders.end(), [&](SlaveId id) { return position_in_job(id) >= 0; });
      });
  }
  // The frame's work goes first, the bricks after it: a slave computes while
  // its bricks are on their way, and waits only for those its rays reach
  // before they arrive.
  const std::vector<Peer> peers = active_peers();
  number_order(peers);
  for (std::size_t i = 0; i < j.slaves.size(); ++i)
    send_work(j.slaves[i], NewComputation{j.id, j.frame, to_msg(j.camera), j.ranges[i], {}, 0, 0, dealt[i]});
  if (j.frame == 1) deal(dealt);
}

std::vector<PixelRange> MasterCore::split_pixels() {
  Job& j = *job_;
  const std::uint32_t pixels = j.spec.width * j.spec.height;
  const std::size_t n = j.slaves.size();
  // View coherence: frame 1 splits evenly, later frames by the previous frame's cost.
  const std::vector<std::uint32_t>* prev = j.finished ? &j.finished->assembly->weights() : nullptr;
  if (j.frame == 1 || opts_.split == Split::Equal) return equal_ranges(pixels, n);
  if (opts_.split == Split::Cost)
    return prev && prev->size() == pixels ? weighted_ranges(*prev, n) : equal_ranges(pixels, n);
  // Split::SlaveTime. A slave new to the job (no share or no pace yet) counts as an average one.
  std::vector<double> last(n), speed(n);
  double last_sum = 0, speed_sum = 0, known = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto it = j.share.find(j.slaves[i]);
    last[i] = it != j.share.end() ? it->second : 1.0 / static_cast<double>(n);
    last_sum += last[i];
    speed[i] = j.standing[j.slaves[i]].pixels_per_s;
    if (speed[i] > 0) {
      speed_sum += speed[i];
      known += 1;
    }
  }
  for (double& v : speed)
    if (!(v > 0)) v = known > 0 ? speed_sum / known : 1.0;
  speed_sum = 0;
  for (double v : speed) speed_sum += v;
  std::vector<double> share(n);
  for (std::size_t i = 0; i < n; ++i) {
    share[i] = 0.5 * last[i] / last_sum + 0.5 * speed[i] / speed_sum;
    j.share[j.slaves[i]] = share[i];
  }
  return proportional_ranges(pixels, share);
}

void MasterCore::number_order(const std::vector<Peer>& peers) {
  Job& j = *job_;
  if (j.order_epoch != 0 && peers == j.order) return;
  j.order = peers;
  j.order_epoch += 1;
}

void MasterCore::send_work(SlaveId to, NewComputation m) {
  Job& j = *job_;
  m.order_epoch = j.order_epoch;
  if (j.set_up.at(to) != j.order_epoch) m.order = j.order;
  send(slave_by_id(to)->peer, std::move(m));
}

// Records the deal: the bricks each slave is dealt, as held by it from now
// on; deal_some() sends them.
void MasterCore::deal(const std::vector<std::vector<BrickId>>& dealt) {
  Job& j = *job_;
  const VolumeMeta& meta = j.volume->meta;
  j.bricks_dealt = 0;
  j.bytes_dealt = 0;
  j.deals.assign(dealt.size(), {});
  for (std::size_t i = 0; i < dealt.size(); ++i) {
    j.deals[i].slave = j.slaves[i];
    j.deals[i].bricks = dealt[i];
    for (const BrickId b : dealt[i]) {
      j.bytes_dealt += meta.brick_bytes(b);
      j.bricks_dealt++;
      holdings_.add(meta.content_hash, j.slaves[i], b);
    }
  }
  spdlog::info("master: job {}: dealing {} bricks ({} bytes) to {} slaves", j.id, j.bricks_dealt, j.bytes_dealt,
               j.slaves.size());
}

bool MasterCore::may_deal(std::size_t deal) const {
  const Job& j = *job_;
  const Job::Deal& d = j.deals[deal];
  const auto s = slaves_.find(d.slave);
  return d.next < d.bricks.size() && d.sent - d.confirmed < opts_.deal_window_bytes && s != slaves_.end() &&
         s->second.alive && position_in_job(d.slave) >= 0 && !j.lost.count(d.slave) && !j.dropped.count(d.slave);
}

bool MasterCore::dealing() const {
  if (!job_) return false;
  for (std::size_t i = 0; i < job_->deals.size(); ++i)
    if (may_deal(i)) return true;
  return false;
}

// In turns, a brick to each slave that may take one, so every slave's first
// ones leave first, until about kDealBytesPerTurn are out.
void MasterCore::deal_some(double now) {
  Job& j = *job_;
  const std::uint64_t hash = j.volume->meta.content_hash;
  std::uint64_t bytes = 0;
  for (bool any = true; any && bytes < kDealBytesPerTurn;) {
    any = false;
    for (std::size_t i = 0; i < j.deals.size(); ++i) {
      if (!may_deal(i)) continue;
      Job::Deal& deal = j.deals[i];
      VoxelData d = to_voxel_data(*j.volume->brick(deal.bricks[deal.next++]), hash);
      d.job = j.id;
      d.frame = 0;  // the deal, before frame 1
      d.sender = kMaster;
      deal.sent += d.data.size();
      bytes += d.data.size();
      any = true;
      send(slave_by_id(deal.slave)->peer, std::move(d));
    }
  }
  // Each call sends a brick at least, so only one sends the last.
  if (std::all_of(j.deals.begin(), j.deals.end(), [](const Job::Deal& d) { return d.next == d.bricks.size(); }))
    spdlog::info("master: job {}: the deal is sent, {:.2f} s after frame 1 started", j.id, now - j.frame_started);
}

void MasterCore::on(double now, const std::string& peer, const DealReceived& m) {
  const SlaveInfo* s = slave_by_peer(peer);
  if (!job_ || m.job != job_->id) return;  // of a job over since: nothing left to pace
  Job::Deal* d = job_->deal_of(s->id);
  if (!d || m.bytes < d->confirmed || m.bytes > d->sent) {
    rejects_.reject(now,
                    fmt::format("DealReceived from slave {} for {} bytes of job {}'s deal, of which it was sent {}",
                                s->name, m.bytes, m.job, d ? d->sent : 0),
                    Refusal::Invalid);
    return;
  }
  d->confirmed = m.bytes;
}

void MasterCore::set_up_slaves() {
  Job& j = *job_;
  for (const Peer& p : active_peers()) {
    if (!j.set_up.emplace(p.id, 0).second) continue;
    send(slave_by_id(p.id)->peer,
         JobSetup{j.id, j.volume_msg, j.spec.tf_json, j.spec.settings, j.spec.width, j.spec.height, opts_.processes,
                  opts_.minimum_cooperate_limit, j.spec.pixel_format, static_cast<std::uint8_t>(opts_.pack_pixels),
                  opts_.help_any_slave, std::max<std::uint64_t>(1, opts_.deal_window_bytes / 8)});
  }
}

std::vector<Peer> MasterCore::active_peers() const {
  std::vector<Peer> peers;
  for (SlaveId id : job_->slaves)
    if (!job_->lost.count(id) && !job_->stalled.count(id)) {
      const SlaveInfo& s = slaves_.at(id);
      peers.push_back({id, s.endpoint, s.name});
    }
  return peers;
}

// Bricks no slave holds, as the slaves last reported: never dealt, fetched or moved to one.
std::uint32_t MasterCore::bricks_on_no_slave() const {
  return job_->volume->meta.grid.brick_count() - holdings_.bricks_held(job_->volume->meta.content_hash);
}

void MasterCore::lose_slave(double now, SlaveInfo& s, const std::string& why, bool orderly) {
  s.alive = false;
  // A slave that says goodbye while no frame of ours needs it (a cluster
  // stopping, a workstation leaving between jobs) is no cause for alarm.
  const bool needed = job_ && !job_->ending && position_in_job(s.id) >= 0;
  // A peer that says Hello and goodbye in a loop would write a line a message.
  if (std::uint64_t held = 0; !(orderly && !needed) || s.lines.allow(now, held))
    spdlog::log(orderly && !needed ? spdlog::level::info : spdlog::level::warn, "master: slave {} ({}) lost: {}{}",
                s.name, s.id, why, held ? fmt::format(" ({} such lines held back)", held) : "");
  if (!job_) return;
  job_->set_up.erase(s.id);
  job_->last_loss = fmt::format("slave {} was lost: {}", s.name, why);
  if (Finished* f = job_->finished.get(); f && f->takes_stats_of(s.id)) {
    f->lost.insert(s.id);
    if (f->reported_all()) deliver_frame(now);
    if (!job_) return;
  }
  if (job_->ending || position_in_job(s.id) < 0 || job_->lost.count(s.id)) return;
  job_->lost.insert(s.id);
  reissue(now);
}

void MasterCore::on(double now, const std::string& peer, ComputationResult& m) {
  SlaveInfo* s = slave_by_peer(peer);  // admit() made sure of it
  const int pos = position_in_job(s->id);
  if (!job_ || m.job != job_->id || m.frame != job_->frame || job_->ending)
    return drop_stale(now, m, *s, "that frame is over");
  Job& j = *job_;
  if (pos < 0 || j.lost.count(s->id))
    return drop_stale(now, m, *s, "the slave was lost in that frame and its pixels were handed out again");
  if (m.issue > j.issue) {
    rejects_.reject(now,
                    fmt::format("job {} frame {}: a result from slave {} of issue {}, which is not out yet", m.job,
                                m.frame, s->name, m.issue),
                    Refusal::NotIssued);
    return;
  }
  j.result_bytes += m.colors.size() + m.weights.size();
  const std::uint64_t pixels = pixel_count(m.ranges);
  // Packed colours and weights unpack to exactly what the ranges hold, or
  // the result is refused: the client, which unpacks them again, gets only
  // what the master could read.
  if (m.packing != kPlain) {
    // A result that claimed more pixels than a slave sends in one (a lying
    // one's, up to the image) left the buffer that large: it goes now.
    if (unpacked_.colors.capacity() > std::size_t{kMaxResultPixels} * bytes_per_pixel(PixelFormat::RgbaF32) ||
        unpacked_.weights.capacity() > std::size_t{kMaxResultPixels} * proto::kWideWeightBytes)
      unpacked_ = {};
    const std::string err = unpack_result(m, unpacked_, std::uint64_t{j.spec.width} * j.spec.height,
                                          bytes_per_pixel(static_cast<PixelFormat>(j.spec.pixel_format)));
    if (!err.empty()) {
      rejects_.reject(now, fmt::format("job {} frame {}: a result from slave {}: {}", m.job, m.frame, s->name, err),
                      Refusal::BadPixels);
      return;
    }
  }
  const ComputationResult& readable = m.packing != kPlain ? unpacked_ : m;
  const FrameAssembly::Taken t = j.assembly->add(readable, static_cast<std::uint32_t>(pos));
  if (!t.error.empty()) {
    rejects_.reject(now, fmt::format("job {} frame {}: a result from slave {}: {}", m.job, m.frame, s->name, t.error),
                    Refusal::BadPixels);
    return;
  }
  const std::uint32_t issue = m.issue;  // m itself may move on to the client
  if (t.taken > 0) {
    j.standing[s->id].last_progress = now;
    // The client assembles the frame: a result taken whole goes on as the
    // slave sent it (packed or not); one taken in part, cut to what was.
    if (t.taken == pixels) send(j.client, std::move(m));
    else send(j.client, j.assembly->only_taken(readable, t));
  }
  // Pixels of the current issue that were not its own: a slave that works
  // as told never sends one (a hand-over reaches the master before the
  // helper hears of it). Under an earlier issue they are late, not lies.
  if (t.not_responsible > 0 && issue == j.issue) {
    j.refused_pixels[s->id] += t.not_responsible;
    rejects_.reject(now,
                    fmt::format("job {} frame {}: {} pixels from slave {} that are not its to compute", j.id, j.frame,
                                t.not_responsible, s->name),
                    Refusal::NotResponsible);
    if (++j.standing[s->id].refusals >= opts_.max_refusals) {
      drop_from_job(now, *s, fmt::format("{} results with pixels not its own", j.standing[s->id].refusals));
      if (!job_) return;
    }
  } else if (t.not_responsible > 0) {
    j.stale_pixels += t.not_responsible;
  }
  if (job_->assembly->complete()) end_frame(now);
}

void MasterCore::drop_stale(double now, const ComputationResult& m, const SlaveInfo& s, const char* why) {
  const std::uint64_t pixels = pixel_count(m.ranges);
  // Counted in the statistics of the frame they belong to, while it is the
  // running or the finished one; older frames' apart, where they arrive.
  if (job_ && m.job == job_->id) {
    Finished* f = job_->finished.get();
    if (f && m.frame == f->frame) f->stale_pixels += pixels;
    else if (m.frame == job_->frame) job_->stale_pixels += pixels;
    else job_->earlier_frames_pixels += pixels;
  }
  if (std::uint64_t held = 0; stale_log_.allow(now, held))
    spdlog::info(
        "master: {} late pixels of job {} frame {} from slave {} dropped as stale: {} ({} such lines held back)",
        pixels, m.job, m.frame, s.name, why, held);
}

void MasterCore::on(double now, const std::string& peer, const HelpReply& m) {
  // An acceptance: the giver hands pixels to its helper through us, so that
  // we take them from the helper (and from the helper only) from now on.
  SlaveInfo* giver = slave_by_peer(peer);
  if (!job_ || m.job != job_->id || m.frame != job_->frame || job_->ending || m.issue != job_->issue) return;
  Job& j = *job_;
  const int from = position_in_job(giver->id), to = position_in_job(m.to);
  const auto refuse = [&](Refusal why, const char* what) {
    rejects_.reject(now,
                    fmt::format("job {} frame {}: slave {} hands pixels {}+{} to slave {}: {}", m.job, m.frame,
                                giver->name, m.pixels.first, m.pixels.count, m.to, what),
                    why);
  };
  if (!m.accept || m.pixels.count == 0) return refuse(Refusal::Invalid, "a refusal or no pixels");
  if (from < 0 || j.lost.count(giver->id) || j.stalled.count(giver->id))
    return refuse(Refusal::NotResponsible, "the giver has no pixels of this issue");
  // This issue's order, as the slaves have it, leaves out the lost and the stalled.
  const auto active = [&](SlaveId id) { return !j.lost.count(id) && !j.stalled.count(id); };
  bool adjacent = to >= 0;
  for (int p = std::min(from, to) + 1; adjacent && p < std::max(from, to); ++p)
    adjacent = !active(j.slaves[static_cast<std::size_t>(p)]);
  if (to < 0 || to == from || !active(m.to) || (!opts_.help_any_slave && !adjacent))
    return refuse(Refusal::UnknownPeer, opts_.help_any_slave ? "the helper is not in this issue"
                                                             : "the helper is not the giver's neighbour in this issue");
  if (!j.assembly->hand_over(m.pixels, static_cast<std::uint32_t>(from), static_cast<std::uint32_t>(to)))
    return refuse(Refusal::NotResponsible, "not all of them are the giver's");
  j.standing[m.to].last_progress = now;
  send(slave_by_id(m.to)->peer, m);
}

void MasterCore::end_frame(double now) {
  Job& j = *job_;
  if (j.finished) send_finished(j);  // its statistics are late; frames go out in order
  for (std::size_t i = 0; i < j.slaves.size(); ++i) {
    const SlaveId id = j.slaves[i];
    if (j.lost.count(id)) continue;
    send(slave_by_id(id)->peer, FrameEnd{j.id, j.frame});  // the stalled too: they report
    // Its pace, for the next frame's progress deadline.
    Job::Standing& st = j.standing[id];
    const std::uint32_t taken = j.assembly->computed_by(static_cast<std::uint32_t>(i));
    if (taken > 0) st.pixels_per_s = taken / std::max(1e-3, st.last_progress - j.frame_started);
  }
  auto f = std::make_unique<Finished>();
  f->frame = j.frame;
  f->camera = j.camera;
  f->wall_s = now - j.frame_started;
  f->deadline = now + opts_.frame_stats_timeout_s;
  f->slaves = j.slaves;
  f->position = j.position;
  f->lost = j.lost;
  f->stalled = j.stalled;
  f->refused_pixels = j.refused_pixels;
  f->ranges = j.ranges;
  f->assembly = std::move(j.assembly);
  f->issue = j.issue;
  f->reissued = j.reissued;
  f->stale_pixels = j.stale_pixels;
  f->earlier_frames_pixels = j.earlier_frames_pixels;
  f->result_bytes = j.result_bytes;
  f->messages_received = j.messages_received;
  f->messages_sent = j.messages_sent;
  j.finished = std::move(f);
  if (j.frame < j.spec.azimuths_deg.size()) start_frame(now);
  else j.ending = true;
}

void MasterCore::on(double now, const std::string& peer, const FrameStats& m) {
  SlaveInfo* s = slave_by_peer(peer);
  Finished* f = job_ ? job_->finished.get() : nullptr;
  if (!f || !s || m.job != job_->id || m.frame != f->frame || !f->takes_stats_of(s->id)) return;
  // They go into the statistics' JSON, where only finite numbers can go.
  const auto bad = [](double seconds) { return !std::isfinite(seconds) || seconds < 0; };
  if (bad(m.stats.busy_s) || bad(m.stats.idle_s) || bad(m.stats.busy_cpu_s)) {
    rejects_.reject(now,
                    fmt::format("job {} frame {}: statistics from slave {} with busy {} s, idle {} s, busy CPU {} s",
                                m.job, m.frame, s->name, m.stats.busy_s, m.stats.idle_s, m.stats.busy_cpu_s),
                    Refusal::Invalid);
    return;
  }
  f->stats[s->id] = m.stats;
  if (const auto it = job_->set_up.find(s->id); it != job_->set_up.end()) it->second = m.order_epoch;
  std::vector<BrickId> held;
  for (auto b : m.bricks_held)
    if (b < job_->volume->meta.grid.brick_count()) held.push_back(b);
  holdings_.replace(job_->volume->meta.content_hash, s->id, held);
  if (f->reported_all()) deliver_frame(now);
}

void MasterCore::deliver_frame(double now) {
  send_finished(*job_);
  if (!job_->ending) return;
  spdlog::info("master: job {} done: {}", job_->id, job_->summary.line());
  send(job_->client, JobDone{job_->id, job_->delivered});
  tell_slaves_job_ended(*job_);
  job_.reset();
  start_next_job(now);
}

void MasterCore::send_finished(Job& j) {
  const Finished& f = *j.finished;
  FrameAssembly& a = *f.assembly;
  nlohmann::json stats{{"frame", f.frame},
                       {"azimuth_deg", j.spec.azimuths_deg[f.frame - 1]},
                       {"camera", vrc::to_json(f.camera)},
                       {"wall_s", f.wall_s},
                       {"bricks_dealt", f.frame == 1 ? j.bricks_dealt : 0},
                       {"bytes_dealt", f.frame == 1 ? j.bytes_dealt : 0},
                       {"volume_bytes", j.volume->meta.voxel_bytes()},
                       {"bricks", j.volume->meta.grid.brick_count()},
                       {"bricks_transparent", j.transparent_bricks},
                       {"volume_values", {j.volume->intensity.min, j.volume->intensity.max}},
                       {"bricks_on_no_slave", bricks_on_no_slave()},
                       {"pixels_reissued", f.reissued},
                       {"reissues", f.issue},
                       {"stale_pixels_dropped", f.stale_pixels},
                       {"earlier_frames_pixels_dropped", f.earlier_frames_pixels},
                       {"result_bytes", f.result_bytes},
                       {"master_messages_received", f.messages_received},
                       {"master_messages_sent", f.messages_sent},
                       {"master_rejected", refusals_since(j.refused_before, rejects_.counts())},
                       {"master_peak_rss_bytes", opts_.peak_memory ? opts_.peak_memory() : 0}};
  j.refused_before = rejects_.counts();
  // Its pixels went to the client as they were taken; its slaves' statistics go as they came.
  FrameDelivery d{j.id, f.frame, j.spec.width, j.spec.height, j.spec.pixel_format, a.owner_runs(), stats.dump(), {}};
  d.slaves.reserve(f.slaves.size());
  for (std::size_t i = 0; i < f.slaves.size(); ++i) {
    SlaveInfo* s = slave_by_id(f.slaves[i]);
    const auto reported = f.stats.find(s->id);
    s->last_frame = {
        j.id,        f.frame, f.lost.count(s->id) > 0, f.ranges[i].count, a.computed_by(static_cast<std::uint32_t>(i)),
        std::nullopt};
    if (reported != f.stats.end()) s->last_frame.stats = reported->second;
    const auto refused = f.refused_pixels.find(s->id);
    d.slaves.push_back({s->id, s->name, s->last_frame.assigned, f.ranges[i].first, s->last_frame.computed,
                        s->last_frame.lost, f.stalled.count(s->id) > 0, j.dropped.count(s->id) > 0,
                        refused != f.refused_pixels.end() ? refused->second : 0, reported != f.stats.end(),
                        reported != f.stats.end() ? reported->second : SlaveFrameStats{}});
  }
  j.summary.add_frame(f.frame, f.wall_s, f.stats, f.result_bytes);
  spdlog::info("master: job {} frame {}/{} delivered ({:.3f} s)", j.id, f.frame, j.spec.azimuths_deg.size(), f.wall_s);
  send(j.client, std::move(d));
  j.delivered = f.frame;
  j.spare = std::move(j.finished->assembly);
  j.finished.reset();
}

void MasterCore::on(double now, const std::string& peer, const VoxelRequest& m) {
  // The end of the chain: the master always has the data.
  SlaveInfo* origin = slave_by_id(m.origin);
  if (!job_ || m.dataset != job_->volume->meta.content_hash || m.brick >= job_->volume->meta.grid.brick_count()) {
    rejects_.reject(now,
                    fmt::format("VoxelRequest for job {} frame {} brick {} of dataset {:016x} for slave {}", m.job,
                                m.frame, m.brick, m.dataset, m.origin),
                    Refusal::BadBrick);
    return;
  }
  // Bricks go only to a slave of the job that is still in it: not to one lost, or never there.
  if (!origin || !origin->alive || position_in_job(origin->id) < 0 || job_->dropped.count(origin->id)) {
    rejects_.reject(now,
                    fmt::format("VoxelRequest for brick {} for slave {}, which is not in the job", m.brick, m.origin),
                    Refusal::UnknownPeer);
    return;
  }
  if (m.redirected) {
    // Sent back by the slave we believed held it: it does not (moved away since).
    holdings_.remove(m.dataset, slave_by_peer(peer)->id, m.brick);
  } else if (const std::optional<SlaveId> holder = holder_for(m); holder && opts_.redirect_requests) {
    // One hop to a slave that holds it, instead of the master's link and CPU
    // for the brick's bytes, or a chain that goes on slave by slave, each
    // taking it at its next poll (bench/scale: "Brick requests").
    VoxelRequest on = m;
    on.redirected = true;
    on.from = kMaster;
    send(slave_by_id(*holder)->peer, std::move(on));
    return;
  }
  VoxelData d = to_voxel_data(*job_->volume->brick(m.brick), m.dataset);
  d.job = m.job;
  d.frame = m.frame;
  d.sender = kMaster;
  holdings_.add(m.dataset, origin->id, m.brick);
  send(origin->peer, std::move(d));
}

std::optional<SlaveId> MasterCore::holder_for(const VoxelRequest& m) const {
  if (m.job != job_->id) return std::nullopt;
  const Job& j = *job_;
  const int at = position_in_job(m.origin);
  std::optional<SlaveId> best;
  int best_distance = 0;
  // The one nearest the origin in the frame's order, which the chain would have reached first.
  for (SlaveId id : holdings_.holders(m.dataset, m.brick)) {
    const int pos = position_in_job(id);
    if (id == m.origin || id == m.from || pos < 0 || j.lost.count(id) || j.stalled.count(id) || j.dropped.count(id))
      continue;
    if (const auto s = slaves_.find(id); s == slaves_.end() || !s->second.alive) continue;
    const int distance = std::abs(pos - at);
    if (!best || distance < best_distance) best = id, best_distance = distance;
  }
  return best;
}

void MasterCore::on(double now, const std::string& peer, const ErrorMsg& m) {
  SlaveInfo* s = slave_by_peer(peer);
  if (!job_ || position_in_job(s->id) < 0 || job_->dropped.count(s->id)) {
    rejects_.reject(now, fmt::format("an error report from slave {} outside a job of its", s->name),
                    Refusal::UnknownJob);
    return;
  }
  // One slave's trouble (a setup it cannot hold, a bug, a lie) is no reason
  // to fail everyone's job: the others take its pixels.
  drop_from_job(now, *s, "it reports: " + printable(m.text));
  if (!job_) start_next_job(now);
}

// Every slave the job set up and did not lose: each logs the job's summary line.
void MasterCore::tell_slaves_job_ended(const Job& j) {
  for (const auto& [id, epoch] : j.set_up)
    if (const SlaveInfo* s = slave_by_id(id); s && s->alive && !j.lost.count(id)) send(s->peer, JobEnded{j.id});
}

void MasterCore::fail_job(const std::string& reason) {
  if (!job_) return;
  Job& j = *job_;
  if (j.finished) send_finished(j);  // its pixels are all in: the client gets it
  spdlog::error("master: job {} failed after {} of {} frames: {}{}", j.id, j.delivered, j.spec.azimuths_deg.size(),
                reason, j.delivered ? "; until then: " + j.summary.line() : "");
  send(j.client, JobFailed{j.id, reason, j.delivered});
  // Free the slaves still at work on the frame: FrameEnd makes them forget it.
  if (j.frame > 0 && !j.ending)
    for (SlaveId id : j.slaves)
      if (!j.lost.count(id)) send(slave_by_id(id)->peer, FrameEnd{j.id, j.frame});
  tell_slaves_job_ended(j);
  job_.reset();
}

void MasterCore::on(double now, const std::string& peer, const Goodbye&) {
  if (SlaveInfo* s = slave_by_peer(peer); s && s->alive) lose_slave(now, *s, "it said goodbye", true);
}

void MasterCore::on(double now, const std::string& peer, const CancelJob& m) {
  if (job_ && job_->id == m.job && job_->client == peer) {
    fail_job("its client cancelled it");
    start_next_job(now);
    return;
  }
  const auto it =
      std::find_if(queue_.begin(), queue_.end(), [&](const auto& j) { return j->id == m.job && j->client == peer; });
  if (it == queue_.end()) return;
  if (std::uint64_t held = 0; accepted_log_.allow(now, held))
    spdlog::warn("master: queued job {} cancelled by its client{}", m.job,
                 held ? fmt::format(" ({} such lines held back)", held) : "");
  send(peer, JobFailed{m.job, "its client cancelled it", 0});
  queue_.erase(it);
}

void MasterCore::on(double now, const std::string& peer, const StatusRequest&) {
  StatusReport r;
  r.heartbeat_ms = opts_.heartbeat_ms;
  r.liveness = opts_.liveness;
  r.rejected = refusals_since({}, rejects_.counts());
  if (job_) {
    r.job = job_->id;
    r.frame = job_->frame;
    r.frames = static_cast<std::uint32_t>(job_->spec.azimuths_deg.size());
  }
  r.jobs_queued = static_cast<std::uint32_t>(queue_.size());
  std::vector<const SlaveInfo*> listed = order();
  for (const auto& [id, s] : slaves_)
    if (!s.alive) listed.push_back(&s);
  for (const SlaveInfo* s : listed) {
    SlaveStatus st;
    st.id = s->id;
    st.name = s->name;
    st.endpoint = s->endpoint;
    st.alive = s->alive;
    st.silent_s = now - s->last_seen;
    st.bricks_held = holdings_.held_by(s->id);
    const LastFrame& lf = s->last_frame;
    st.last_job = lf.job;
    st.last_frame = lf.frame;
    st.lost_in_last_frame = lf.lost;
    st.assigned = lf.assigned;
    st.computed = lf.computed;
    st.stats_reported = lf.stats.has_value();
    if (lf.stats) st.last = *lf.stats;
    r.slaves.push_back(std::move(st));
  }
  send(peer, std::move(r));
}

void MasterCore::note_client(double now, const std::string& peer) {
  if (job_ && job_->client == peer) job_->client_seen = now;
  for (auto& j : queue_)
    if (j->client == peer) j->client_seen = now;
}

double MasterCore::client_timeout() const { return opts_.heartbeat_ms / 1000.0 * opts_.liveness; }

// A client that stopped heartbeating has gone (killed, or its host lost):
// its job is cancelled so the cluster does not render for nobody.
void MasterCore::drop_silent_clients(double now) {
  const auto silent = [&](const Job& j) { return now >= j.client_seen + client_timeout(); };
  if (job_ && silent(*job_)) {
    fail_job(fmt::format("its client was silent for {:.1f} s", now - job_->client_seen));
    start_next_job(now);
  }
  for (auto it = queue_.begin(); it != queue_.end();) {
    if (!silent(**it)) {
      ++it;
      continue;
    }
    spdlog::warn("master: queued job {} dropped: its client was silent for {:.1f} s", (*it)->id,
                 now - (*it)->client_seen);
    it = queue_.erase(it);
  }
}

template <class Visit>
void MasterCore::for_each_deadline(Visit&& visit) const {
  const double hb = opts_.heartbeat_ms / 1000.0;
  visit(Deadline{last_heartbeat_ + hb, Timer::Heartbeat});
  for (const auto& [id, s] : slaves_)
    if (s.alive) visit(Deadline{s.last_seen + hb * opts_.liveness, Timer::SlaveSilent, id});
  double client_seen = job_ ? job_->client_seen : std::numeric_limits<double>::infinity();
  for (const auto& j : queue_) client_seen = std::min(client_seen, j->client_seen);
  visit(Deadline{client_seen + client_timeout(), Timer::ClientSilent});
  if (job_ && job_->finished) visit(Deadline{job_->finished->deadline, Timer::StatsLate});
  if (dealing()) visit(Deadline{job_->frame_started, Timer::Deal});  // due while a slave may take more
  visit(Deadline{progress_due(), Timer::Progress});
  if (!job_ && !queue_.empty())
    visit(Deadline{queue_.front()->submitted_at + opts_.wait_for_slaves_s, Timer::QueueWait});
}

void MasterCore::fire(double now, const Deadline& d) {
  switch (d.timer) {
    case Timer::Deal:
      if (dealing()) deal_some(now);
      break;
    case Timer::Heartbeat:
      last_heartbeat_ = now;
      for (auto& [id, s] : slaves_)
        if (s.alive) send(s.peer, Heartbeat{});
      if (job_) send(job_->client, Heartbeat{});
      for (const auto& j : queue_) send(j->client, Heartbeat{});
      break;
    case Timer::SlaveSilent:
      if (SlaveInfo* s = slave_by_id(d.slave); s && s->alive && now >= d.due)
        lose_slave(now, *s, fmt::format("nothing heard for {:.1f} s", now - s->last_seen), false);
      break;
    case Timer::ClientSilent:
      drop_silent_clients(now);
      break;
    case Timer::StatsLate:
      if (job_ && job_->finished && now >= job_->finished->deadline) deliver_frame(now);  // deliver without them
      break;
    case Timer::Progress:
      check_progress(now);
      break;
    case Timer::QueueWait:  // start_next_job() starts the job with the slaves there are, or fails it
      break;
  }
}

void MasterCore::tick(double now) {
  std::vector<Deadline> due;
  for_each_deadline([&](const Deadline& d) {
    if (now >= d.due) due.push_back(d);
  });
  for (const Deadline& d : due) fire(now, d);
  if (!job_) start_next_job(now);
  announce_queue(now);  // cancelled or silent clients' jobs left the queue
}

double MasterCore::next_wakeup() const {
  double t = std::numeric_limits<double>::infinity();
  for_each_deadline([&](const Deadline& d) { t = std::min(t, d.due); });
  return t;
}

}  // namespace vrc::master
