#include "slave_core.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "common/config/endpoint.h"
#include "common/render/pixel_format.h"
#include "pixel_results.h"
#include "proto/convert.h"
#include "proto/pixel_packing.h"

namespace vrc::slave {

using namespace vrc::proto;

struct SlaveCore::Job {
  JobId id = 0;
  Dataset* dataset = nullptr;
  TransferFunction tf;
  RenderSettings settings;
  std::uint32_t width = 0, height = 0, processes = 40, limit = 10;
  PixelFormat pixel_format = PixelFormat::Rgb8;  // of the colours sent to the master
  std::uint8_t packing = kPlain;                 // JobSetup::result_packing
  bool help_any = false;                         // JobSetup::help_any_slave
  std::shared_ptr<const FrameSetup> setup;       // the last frame's, for the next to start from
  // The last order the master sent in full, and its epoch: a NewComputation
  // of the same epoch comes without it (NewComputation::order_epoch).
  std::shared_ptr<const std::vector<Peer>> order;
  std::uint32_t order_epoch = 0;
  // Bricks the master dealt us that have not arrived, and since when they
  // are on their way: a ray that needs one waits instead of asking for it.
  std::map<BrickId, double> dealt;
  // The dealt bricks' voxel bytes taken in, and as of the last DealReceived.
  std::uint64_t deal_bytes = 0, deal_confirmed = 0;
  std::uint64_t deal_confirm_bytes = 1;  // JobSetup's
  // The job so far, frame by frame: its summary line when JobEnded comes.
  struct Tally {
    std::uint32_t frames = 0;
    double first_started = -1;
    std::uint64_t computed = 0, cost = 0, pixels_given = 0, pixels_received = 0, bytes_received = 0;
    std::uint64_t bricks_from_master = 0;
    double busy_s = 0, idle_s = 0;
  } tally;
};

struct SlaveCore::Frame {
  explicit Frame(PixelFormat format) : results(format) {}
  std::uint32_t number = 0;
  std::uint32_t issue = 0;  // NewComputation::issue: cooperation happens only within one
  std::shared_ptr<const FrameSetup> setup;
  std::shared_ptr<const std::vector<Peer>> order;  // the job's, as of this frame
  std::size_t pos = 0;
  PixelRange assigned;
  // Pixels_Remaining: [next, end), either our own or handed over by `giver`.
  std::uint32_t next = 0, end = 0;
  struct HelpRange {
    PixelRange pixels;
    SlaveId giver;
  };
  std::vector<HelpRange> help;  // pixels taken on as help, and whose they were
  PixelResults results;         // finished, until sent
  double started = 0;
  // The neighbour our offer went to. An offer is never given up on: an
  // accepting reply carries pixels its sender no longer computes. If the
  // neighbour dies, the master re-issues the frame and that resets this.
  std::optional<SlaveId> offered_to;
  // Whom a dry slave offers help, in turn: its neighbours, up first, or with
  // JobSetup::help_any_slave every other slave of the frame in an order drawn
  // from its id and the frame (made when it first runs dry). `next_victim`:
  // where the next search for one starts (help_any only).
  std::vector<SlaveId> victims;
  std::size_t next_victim = 0;
  std::set<SlaveId> refused_by;  // they refused our offer (until they notify)
  std::set<SlaveId> refused_to;  // we refused theirs, so owe them NOTIFY_WORK

  std::uint32_t remaining() const { return end - next; }
};

namespace {
constexpr double kMaxHelloBackoff = 30.0;
// Refused Hellos in a row before the slave gives up (at the back-off, some 7 s and more).
constexpr std::uint32_t kMaxRefusedHellos = 4;
// A batch of results: as many as one message may hold.
constexpr std::size_t kResultBatch = kMaxResultPixels;

// What each link carries: neighbours send only these (and bricks), the master
// anything but these. Bricks come from both: the master deals them and ends
// request chains; neighbours answer requests. A help reply that accepts
// comes through the master, which hands the pixels over; a refusal straight
// from the neighbour. A request the master sends on to a holder comes on its
// link.
bool between_slaves(const Message& m) {
  if (const auto* r = std::get_if<HelpReply>(&m)) return !r->accept;
  if (const auto* r = std::get_if<VoxelRequest>(&m)) return !r->redirected;
  return std::holds_alternative<HelpOffer>(m) || std::holds_alternative<NotifyWork>(m);
}
bool expected_on(Link link, const Message& m) {
  return std::holds_alternative<VoxelData>(m) || between_slaves(m) == (link == Link::Neighbour);
}
// The sender a neighbour's message names in its body.
std::optional<SlaveId> claimed_sender(const Message& msg) {
  if (const auto* m = std::get_if<VoxelRequest>(&msg)) return m->from;
  if (const auto* m = std::get_if<VoxelData>(&msg)) return m->sender;
  if (const auto* m = std::get_if<HelpOffer>(&msg)) return m->from;
  if (const auto* m = std::get_if<HelpReply>(&msg)) return m->from;
  if (const auto* m = std::get_if<NotifyWork>(&msg)) return m->from;
  return std::nullopt;
}
}  // namespace

SlaveCore::SlaveCore(SlaveOptions opts) : opts_(std::move(opts)), rejects_("slave " + opts_.name) {}
SlaveCore::~SlaveCore() = default;

void SlaveCore::start(double now) {
  now_ = now;
  last_from_master_ = now;
  awaiting_welcome_ = true;
  ++hellos_;
  ++unanswered_hellos_;
  send(kMaster, Hello{opts_.name, opts_.endpoint, opts_.processes});
}

void SlaveCore::on(double now, const ErrorMsg& m) {
  // Only a Hello is refused: the master's answer to it. A restarted slave
  // may be refused while the master still counts its predecessor alive,
  // until liveness runs out; a name that another live slave holds is
  // refused for good.
  if (!awaiting_welcome_) {
    reject(now, "an error report from the master that answers no Hello", Refusal::Unexpected);
    return;
  }
  spdlog::error("slave {}: the master refused it: {}", opts_.name, printable(m.text));
  if (++hellos_refused_ >= kMaxRefusedHellos) refused_ = printable(m.text);
}

std::vector<Send> SlaveCore::take_outbox() { return std::exchange(outbox_, {}); }

void SlaveCore::send(SlaveId to, Message m) {
  if (to == kMaster) last_to_master_ = now_;
  if (frame_) ++stats_.messages_sent;
  outbox_.push_back({to, std::move(m)});
}

std::string SlaveCore::peer_endpoint(SlaveId id) const {
  const auto it = peers_.find(id);
  return it == peers_.end() ? std::string() : it->second.endpoint;
}

bool SlaveCore::known_peer(SlaveId id) const { return peers_.count(id) != 0; }

void SlaveCore::reject(double now, const std::string& what, Refusal why) { rejects_.reject(now, what, why); }

bool SlaveCore::admit(double now, const Message& msg, Link link, const Connection& from) {
  if (!expected_on(link, msg)) {
    reject(now, fmt::format("{} on the {} link", message_name(msg), link == Link::Master ? "master" : "neighbour"),
           Refusal::WrongLink);
    return false;
  }
  const std::optional<SlaveId> claimed = claimed_sender(msg);
  if (link == Link::Master) {
    // The master relays acceptances; bricks from it are its own.
    if (claimed && std::holds_alternative<VoxelData>(msg) && *claimed != kMaster) {
      reject(now, fmt::format("a brick from the master claiming to be from slave {}", *claimed), Refusal::ForgedSender);
      return false;
    }
    return true;
  }
  const auto named = peer_named_.find(from.routing_id);
  const auto it = named == peer_named_.end() ? peers_.end() : peers_.find(named->second);
  if (it == peers_.end()) {
    reject(
        now,
        fmt::format("{} from a connection ('{}') that is no slave of this frame", message_name(msg), from.routing_id),
        Refusal::UnknownSender);
    return false;
  }
  if (opts_.authenticated && from.key != "slave " + it->second.name) {
    reject(
        now,
        fmt::format("{} on slave {}'s connection from the key of '{}'", message_name(msg), it->second.name, from.key),
        Refusal::WrongRole);
    return false;
  }
  if (claimed && *claimed != it->first) {
    reject(now,
           fmt::format("{} claiming to be from slave {}, on the connection of slave {} ({})", message_name(msg),
                       *claimed, it->second.name, it->first),
           Refusal::ForgedSender);
    return false;
  }
  return true;
}

const Dataset* SlaveCore::dataset(std::uint64_t hash) { return db_.find(hash); }

std::uint32_t SlaveCore::pixels_remaining() const { return frame_ ? frame_->remaining() : 0; }

bool SlaveCore::current(JobId job, std::uint32_t frame) const {
  return job_ && frame_ && job_->id == job && frame_->number == frame;
}

bool SlaveCore::current(JobId job, std::uint32_t frame, std::uint32_t issue) const {
  return current(job, frame) && frame_->issue == issue;
}

std::optional<SlaveId> SlaveCore::neighbour(int side) const {
  if (!frame_) return std::nullopt;
  const auto p = static_cast<std::ptrdiff_t>(frame_->pos) + side;
  if (p < 0 || p >= static_cast<std::ptrdiff_t>(frame_->order->size())) return std::nullopt;
  return (*frame_->order)[static_cast<std::size_t>(p)].id;
}

void SlaveCore::handle(double now, Message msg, Link link, const Connection& from) {
  now_ = now;
  if (!admit(now, msg, link, from)) return;
  if (frame_) ++stats_.messages_received;
  if (link == Link::Master) {
    last_from_master_ = now;
    hello_backoff_ = 0;
    unanswered_hellos_ = 0;
  }
  if (const auto* d = std::get_if<VoxelData>(&msg)) on_voxel_data(now, *d, link);
  else std::visit([&](const auto& m) { on(now, m); }, msg);
  if (frame_) idle_actions();
}

void SlaveCore::on(double now, const Welcome& m) {
  // The same ranges as the master's config.
  if (m.heartbeat_ms < 1 || m.heartbeat_ms > 600000 || m.liveness < 1 || m.liveness > 1000 || m.id == kMaster) {
    reject(now, fmt::format("Welcome with heartbeat {} ms, liveness {}, id {}", m.heartbeat_ms, m.liveness, m.id),
           Refusal::Invalid);
    return;
  }
  id_ = m.id;
  hellos_refused_ = 0;
  awaiting_welcome_ = false;
  opts_.heartbeat_s = m.heartbeat_ms / 1000.0;
  liveness_ = m.liveness;
  spdlog::info("slave {}: registered with the master as slave {}", opts_.name, m.id);
}

void SlaveCore::on(double now, const JobSetup& m) {
  auto job = std::make_unique<Job>();
  try {
    job->tf = parse_transfer_function(nlohmann::json::parse(m.tf_json), "job transfer function");
    job->settings = from_msg(m.settings);
    if (m.width < 1 || m.height < 1 || std::uint64_t{m.width} * m.height > opts_.max_image_pixels)
      throw ProtocolError(fmt::format("image size {}x{} is outside this slave's limit of {} pixels", m.width, m.height,
                                      opts_.max_image_pixels));
    if (m.processes < 1 || m.processes > 100000) throw ProtocolError("processes out of range");
    if (!valid_pixel_format(m.pixel_format)) throw ProtocolError("unknown pixel format");
    if (!valid_packing(m.result_packing)) throw ProtocolError("unknown packing of results");
    job->dataset = &db_.open(from_msg(m.volume));
  } catch (const std::exception& e) {
    reject(now, fmt::format("the setup of job {}: {}", m.job, e.what()), Refusal::BadJob);
    send(kMaster, ErrorMsg{"job " + std::to_string(m.job) + ": " + e.what()});
    return;
  }
  job->id = m.job;
  job->width = m.width;
  job->height = m.height;
  job->processes = m.processes;
  job->limit = m.minimum_cooperate_limit;
  job->pixel_format = static_cast<PixelFormat>(m.pixel_format);
  job->packing = m.result_packing;
  job->help_any = m.help_any_slave;
  job->deal_confirm_bytes = std::max<std::uint64_t>(1, m.deal_confirm_bytes);
  // Finished pixels are never thrown away unsent: the master tells whether
  // they are still of use (after a loss they are stale).
  if (frame_) flush_results();
  job_ = std::move(job);
  frame_.reset();
  spdlog::info("slave {}: job {}: {} bricks of this dataset held", opts_.name, m.job, job_->dataset->bricks.held());
}

void SlaveCore::on(double now, const NewComputation& m) {
  if (!job_ || job_->id != m.job) {
    reject(now, fmt::format("frame {} of unknown job {}", m.frame, m.job), Refusal::UnknownJob);
    return;
  }
  if (frame_ && m.frame < frame_->number) {
    reject(now, fmt::format("job {} frame {}: older than frame {}", m.job, m.frame, frame_->number),
           Refusal::StaleFrame);
    return;
  }
  auto f = std::make_unique<Frame>(job_->pixel_format);
  const bool new_order = !m.order.empty();
  try {
    const auto pixels = std::uint64_t{job_->width} * job_->height;
    if (std::uint64_t{m.assigned.first} + m.assigned.count > pixels)
      throw ProtocolError("assigned range outside the image");
    const std::uint32_t bricks = job_->dataset->meta.grid.brick_count();
    if (m.dealt.size() > bricks ||
        std::any_of(m.dealt.begin(), m.dealt.end(), [&](std::uint32_t b) { return b >= bricks; }))
      throw ProtocolError("the bricks dealt are not bricks of the dataset");
    if (new_order) {
      if (m.order.size() > kMaxFrameSlaves) throw ProtocolError("the frame's order has more slaves than a frame may");
      std::set<SlaveId> ids;
      std::set<std::string> names;
      for (const Peer& p : m.order)
        if (p.id == kMaster || !ids.insert(p.id).second || !names.insert(p.name).second || p.name.empty() ||
            !valid_endpoint(p.endpoint))
          throw ProtocolError("the frame's order names a slave twice, or a bad id, name or endpoint");
      f->order = std::make_shared<const std::vector<Peer>>(m.order);
    } else if (job_->order && job_->order_epoch == m.order_epoch) {
      f->order = job_->order;
    } else {
      throw ProtocolError(fmt::format("the frame's order (epoch {}) was never sent", m.order_epoch));
    }
    const auto me = std::find_if(f->order->begin(), f->order->end(), [&](const Peer& p) { return p.id == id(); });
    if (me == f->order->end()) throw ProtocolError("this slave is not in the frame's order");
    f->pos = static_cast<std::size_t>(me - f->order->begin());
    const Camera camera = from_msg(m.camera);
    // Only the rows of our own pixels get the footprint's tables: a slave's set-up is its share's.
    const RowSpan rows = m.assigned.count == 0
                             ? RowSpan{0, 0}
                             : RowSpan{static_cast<int>(m.assigned.first / job_->width),
                                       static_cast<int>((m.assigned.first + m.assigned.count - 1) / job_->width) + 1};
    f->setup = job_->setup ? std::make_shared<const FrameSetup>(*job_->setup, camera, rows)
                           : std::make_shared<const FrameSetup>(job_->dataset->meta, job_->tf, job_->settings, camera,
                                                                static_cast<int>(job_->width),
                                                                static_cast<int>(job_->height), nullptr, rows);
    job_->setup = f->setup;
  } catch (const std::exception& e) {
    reject(now, fmt::format("job {} frame {}: {}", m.job, m.frame, e.what()), Refusal::BadJob);
    send(kMaster, ErrorMsg{"job " + std::to_string(m.job) + " frame " + std::to_string(m.frame) + ": " + e.what()});
    return;
  }
  // The same frame again means the master re-issued work (a slave was lost):
  // keep the frame's Movable marks and statistics, start over. The
  // neighbours are new too: bricks asked of the old ones are asked again
  // along the new chain rather than awaited from a slave that may be gone.
  // Either way, what is done goes to the master first.
  const bool again = current(m.job, m.frame);
  if (frame_) flush_results();
  if (again) db_.forget_requests();
  f->number = m.frame;
  f->issue = m.issue;
  if (new_order) {
    job_->order = f->order;
    job_->order_epoch = m.order_epoch;
    peers_.clear();
    peer_named_.clear();
    for (const Peer& p : *f->order) {
      peers_[p.id] = p;
      peer_named_[p.name] = p.id;
    }
  }
  f->assigned = m.assigned;
  f->next = m.assigned.first;
  f->end = m.assigned.first + m.assigned.count;
  f->started = again ? frame_->started : now;
  frame_ = std::move(f);
  frame_->results.open(m.assigned);
  if (!again) {
    db_.start_frame(*job_->dataset);
    stats_ = {};
  }
  stats_.assigned += m.assigned.count;
  procs_.resize(job_->processes);
  for (std::uint32_t b : m.dealt)
    if (!job_->dataset->bricks.find(b)) job_->dealt.emplace(b, now);
  spdlog::debug("slave {}: job {} frame {}: pixels {}..{}, {} dealt bricks on their way", opts_.name, m.job, m.frame,
                m.assigned.first, m.assigned.first + m.assigned.count, job_->dealt.size());
}

void SlaveCore::on(double now, const FrameEnd& m) {
  if (!current(m.job, m.frame)) return;
  flush_results();
  stats_.idle_s = std::max(0.0, (now - frame_->started) - stats_.busy_s);
  const BrickSet& bricks = job_->dataset->bricks;
  stats_.bricks_held = bricks.held();
  stats_.held_bytes = bricks.held_bytes();
  stats_.peak_rss_bytes = opts_.peak_memory ? opts_.peak_memory() : 0;
  stats_.bricks_read = static_cast<std::uint32_t>(std::count(db_.used().begin(), db_.used().end(), 1));
  Job::Tally& t = job_->tally;
  ++t.frames;
  if (t.first_started < 0) t.first_started = frame_->started;
  t.computed += stats_.computed;
  t.cost += stats_.cost;
  t.pixels_given += stats_.pixels_given;
  t.pixels_received += stats_.pixels_received;
  t.bytes_received += stats_.bytes_received;
  t.bricks_from_master += stats_.bricks_from_master;
  t.busy_s += stats_.busy_s;
  t.idle_s += stats_.idle_s;
  FrameStats out{m.job, m.frame, id(), stats_, {}, job_->order_epoch};
  for (BrickId b = 0; b < bricks.capacity(); ++b)
    if (bricks.find(b)) out.bricks_held.push_back(b);
  send(kMaster, std::move(out));
  frame_.reset();
  procs_.clear();
}

void SlaveCore::on(double now, const JobEnded& m) {
  if (!job_ || job_->id != m.job) {
    reject(now, fmt::format("the end of job {}, which is not ours", m.job), Refusal::UnknownJob);
    return;
  }
  const Job::Tally& t = job_->tally;
  const std::string memory =
      opts_.peak_memory ? fmt::format(", peak memory {:.0f} MB", static_cast<double>(opts_.peak_memory()) / 1e6) : "";
  spdlog::info(
      "slave {}: job {} ended: {} frames in {:.2f} s, {} pixels computed ({} cost units), busy {:.2f} s, idle {:.2f} "
      "s, {} pixels given and {} received, {:.1f} MB received ({} bricks from the master), {} bricks held ({:.0f} "
      "MB){}",
      opts_.name, m.job, t.frames, t.first_started < 0 ? 0.0 : now - t.first_started, t.computed, t.cost, t.busy_s,
      t.idle_s, t.pixels_given, t.pixels_received, static_cast<double>(t.bytes_received) / 1e6, t.bricks_from_master,
      job_->dataset->bricks.held(), static_cast<double>(job_->dataset->bricks.held_bytes()) / 1e6, memory);
  job_->tally = {};  // told once; the job's bricks stay for the next job on the dataset
}

void SlaveCore::on(double now, const VoxelRequest& m) {
  Dataset* ds = db_.find(m.dataset);
  if (m.mode > static_cast<std::uint8_t>(RequestMode::Copy) || (ds && m.brick >= ds->bricks.capacity())) {
    reject(now, fmt::format("VoxelRequest for job {} frame {} brick {} in mode {}", m.job, m.frame, m.brick, m.mode),
           Refusal::BadBrick);
    return;
  }
  // Bricks go only to the slaves of the frame: a request for any other (one
  // lost, or none at all) would queue bricks to nobody.
  if (!known_peer(m.origin)) {
    reject(now,
           fmt::format("VoxelRequest for job {} frame {} brick {} for slave {}, which is not in the frame", m.job,
                       m.frame, m.brick, m.origin),
           Refusal::UnknownPeer);
    return;
  }
  std::shared_ptr<const Brick> b = ds ? ds->bricks.get(m.brick) : nullptr;
  if (b) {
    // MOVE hands the brick over only if no ray of ours read it this frame.
    const bool move =
        m.mode == static_cast<std::uint8_t>(RequestMode::Move) && current(m.job, m.frame) && db_.movable(m.brick);
    VoxelData d = to_voxel_data(*b, m.dataset);
    d.job = m.job;
    d.frame = m.frame;
    d.moved = move;
    d.sender = id();
    if (move) {
      ds->bricks.erase(m.brick);
      stats_.bricks_moved_out++;
    } else {
      stats_.bricks_copied_out++;
    }
    stats_.voxel_requests_served++;
    send(m.origin, std::move(d));
    return;
  }
  // Not here: pass it on away from where it came, or to the master at the
  // end of the chain, once it has gone far enough, or when the master sent
  // it here believing we hold it (it then serves the brick itself).
  stats_.voxel_requests_forwarded++;
  std::optional<SlaveId> onward;
  if (m.from == neighbour(-1)) onward = neighbour(+1);
  else if (m.from == neighbour(+1)) onward = neighbour(-1);
  VoxelRequest fwd = m;
  fwd.from = id();
  fwd.forwards = static_cast<std::uint16_t>(std::min<std::uint32_t>(m.forwards + 1u, 0xffff));
  if (fwd.forwards >= opts_.max_forwards || m.redirected) onward.reset();
  send(onward.value_or(kMaster), std::move(fwd));
}

void SlaveCore::on_voxel_data(double now, const VoxelData& m, Link link) {
  Dataset* ds = db_.find(m.dataset);
  const bool ours = ds && job_ && ds == job_->dataset;
  // Neighbours send bricks only in answer to our requests; anything else is not theirs to give.
  if (!ds || (link == Link::Neighbour && !(ours && db_.requested(m.brick)))) {
    reject(now, fmt::format("brick {} of dataset {:016x} from {} that nobody asked for", m.brick, m.dataset, m.sender),
           Refusal::Unsolicited);
    return;
  }
  try {
    ds->bricks.put(from_voxel_data(m, ds->meta));
  } catch (const ProtocolError& e) {
    reject(now, fmt::format("brick {} from {}: {}", m.brick, m.sender, e.what()), Refusal::BadBrick);
    return;
  }
  const bool last_dealt = ours && job_->dealt.erase(m.brick) && job_->dealt.empty();
  if (last_dealt) spdlog::debug("slave {}: job {}: the last dealt brick is in", opts_.name, job_->id);
  // The deal is in the master's figures (bricks_dealt, bytes_dealt), not in
  // the frame's; the master sends more of it as we confirm what came.
  const bool dealt = m.sender == kMaster && m.frame == 0;
  if (dealt && ours && link == Link::Master) {
    job_->deal_bytes += m.data.size();
    if (job_->deal_bytes - job_->deal_confirmed >= job_->deal_confirm_bytes || last_dealt) {
      job_->deal_confirmed = job_->deal_bytes;
      send(kMaster, DealReceived{job_->id, id(), job_->deal_bytes});
    }
  }
  if (!dealt) {
    stats_.bytes_received += m.data.size();
    if (m.sender == kMaster) {
      stats_.bricks_from_master++;
      stats_.bytes_from_master += m.data.size();
    }
  }
  if (!ours) return;
  // A brick we asked for (or wait for from the deal) is one our rays are waiting to read: not Movable.
  if (frame_ && db_.requested(m.brick)) db_.used()[m.brick] = 1;
  db_.clear_requested(m.brick);
}

void SlaveCore::on(double, const HelpOffer& m) {
  int side = 0;
  if (m.from == neighbour(-1)) side = -1;
  else if (m.from == neighbour(+1)) side = +1;
  const bool may_help = side != 0 || (job_ && job_->help_any && m.from != id() && known_peer(m.from));
  // An offer made under another assignment of the frame is refused: pixels
  // may change hands only between slaves that agree on who holds what.
  if (!current(m.job, m.frame, m.issue) || !may_help) {
    send(m.from, HelpReply{m.job, m.frame, id(), false, {}, m.issue, m.from});
    return;
  }
  Frame& f = *frame_;
  const std::uint32_t remaining = f.remaining();
  if (remaining < std::max<std::uint32_t>(job_->limit, 2)) {
    f.refused_to.insert(m.from);
    send(m.from, HelpReply{m.job, m.frame, id(), false, {}, m.issue, m.from});
    return;
  }
  // Half of Pixels_Remaining, the half nearest the helper (the far end for one not a neighbour).
  const std::uint32_t half = remaining / 2;
  PixelRange given;
  if (side < 0) {
    given = {f.next, half};
    f.next += half;
  } else {
    given = {f.end - half, half};
    f.end -= half;
  }
  f.results.give_away(given);
  stats_.pixels_given += half;
  send(kMaster, HelpReply{m.job, m.frame, id(), true, given, m.issue, m.from});
}

void SlaveCore::on(double now, const HelpReply& m) {
  // Only the answer to the offer we are waiting for counts: one to an offer
  // of an earlier assignment (from before a re-issue) is stale.
  if (!current(m.job, m.frame, m.issue) || frame_->offered_to != m.from || (m.accept && m.to != id())) return;
  Frame& f = *frame_;
  f.offered_to.reset();
  if (!m.accept) {
    f.refused_by.insert(m.from);
    stats_.help_offers_refused++;
    return;
  }
  const auto pixels = std::uint64_t{job_->width} * job_->height;
  if (m.pixels.count == 0 || std::uint64_t{m.pixels.first} + m.pixels.count > pixels || f.remaining() != 0) {
    reject(now,
           fmt::format("job {} frame {}: help reply from {} with pixels {}+{}", m.job, m.frame, m.from, m.pixels.first,
                       m.pixels.count),
           Refusal::BadPixels);
    return;
  }
  stats_.help_offers_accepted++;
  stats_.pixels_received += m.pixels.count;
  f.next = m.pixels.first;
  f.end = m.pixels.first + m.pixels.count;
  f.help.push_back({m.pixels, m.from});
  f.results.open(m.pixels);
  notify_if_worth_it();
}

void SlaveCore::on(double, const NotifyWork& m) {
  if (current(m.job, m.frame, m.issue)) frame_->refused_by.erase(m.from);
}

void SlaveCore::notify_if_worth_it() {
  Frame& f = *frame_;
  if (f.remaining() <= job_->limit) return;
  for (SlaveId to : f.refused_to) {
    send(to, NotifyWork{job_->id, f.number, id(), f.issue});
    stats_.notify_work_sent++;
  }
  f.refused_to.clear();
}

void SlaveCore::request_brick(double now, BrickId brick, std::uint32_t pixel) {
  // Dealt to us and on its way: wait for it (REQUESTED since it was dealt),
  // and if it does not come within the request time-out, tick() asks the
  // master, as for any request.
  if (const auto it = job_->dealt.find(brick); it != job_->dealt.end()) {
    db_.mark_requested(brick, it->second);
    stats_.dealt_bricks_awaited++;
    return;
  }
  Frame& f = *frame_;
  // Own pixels ask the most promising neighbour in MOVE mode: the up one for
  // the upper half of the range, else the down one. Pixels taken on as help
  // ask their giver, in COPY mode.
  RequestMode mode = RequestMode::Move;
  std::optional<SlaveId> to;
  const auto help = std::find_if(f.help.begin(), f.help.end(), [&](const Frame::HelpRange& h) {
    return pixel >= h.pixels.first && pixel < h.pixels.first + h.pixels.count;
  });
  if (help != f.help.end()) {
    mode = RequestMode::Copy;
    to = help->giver;
  } else {
    const bool upper = pixel < f.assigned.first + f.assigned.count / 2;
    to = upper ? neighbour(-1) : neighbour(+1);
    if (!to) to = upper ? neighbour(+1) : neighbour(-1);
  }
  db_.mark_requested(brick, now);
  stats_.voxel_requests_sent++;
  send(to.value_or(kMaster), VoxelRequest{job_->id, f.number, job_->dataset->meta.content_hash, brick,
                                          static_cast<std::uint8_t>(mode), id(), id()});
}

std::uint64_t SlaveCore::run_round(double now) {
  now_ = now;
  if (!frame_) return 0;
  Frame& f = *frame_;
  struct Host {
    SlaveCore& core;
    Frame& f;
    double now;
    PixelColor left_out;              // the colour of a pixel the footprint leaves out
    std::uint64_t left_out_cost = 0;  // their cost units this round
    // A pixel the footprint leaves out is a ray done at INITIALIZE (begin_ray):
    // it is finished here, without taking a process.
    bool next_pixel(std::uint32_t& pixel) {
      for (; f.next < f.end; ++f.next) {
        if (f.setup->may_see(f.next)) {
          pixel = f.next++;
          return true;
        }
        f.results.put(f.next, left_out, kRayBoxCost);
        core.stats_.computed++;
        core.stats_.cost += kRayBoxCost;
        left_out_cost += kRayBoxCost;
      }
      return false;
    }
    void need_brick(BrickId brick, std::uint32_t pixel) { core.request_brick(now, brick, pixel); }
    void finished(const RayState& ray) {
      f.results.put(ray.pixel, finish_ray(ray, *f.setup), ray.cost);
      SlaveFrameStats& st = core.stats_;
      st.computed++;
      st.cost += ray.cost;
      st.samples += ray.samples;
      st.samples_skipped += ray.samples_skipped;
      st.samples_terminated += ray.samples_terminated;
      st.blocks_skipped += ray.blocks_skipped;
    }
  } host{*this, f, now, finish_ray(RayState{}, *f.setup)};
  procs_.fill(host);
  const std::uint64_t spent =
      procs_.resume_all(*f.setup, db_, job_->dataset->bricks, opts_.budget, host) + host.left_out_cost;
  // Results go in batches while the frame runs: the master assembles them
  // meanwhile, and the last batch, which ends the frame, is small.
  if (f.results.unsent() >= kResultBatch) flush_results();
  idle_actions();
  return spent;
}

bool SlaveCore::runnable() const {
  if (!frame_) return false;
  // A free process could start a pixel, or a process can go on; a slave whose
  // processes all wait for bricks is not runnable, so its loop sleeps in poll.
  if (frame_->remaining() > 0 && procs_.running() < procs_.size()) return true;
  return procs_.runnable(job_->dataset->bricks);
}

void SlaveCore::flush_results() {
  Frame& f = *frame_;
  while (f.results.unsent() > 0) {
    ComputationResult r{job_->id, f.number, id(), {}, {}, 0, {}, f.issue};
    f.results.take(r, kResultBatch);
    pack_pixels(r, job_->packing);
    send(kMaster, std::move(r));
  }
}

void SlaveCore::idle_actions() {
  Frame& f = *frame_;
  if (f.remaining() > 0 || procs_.running() > 0) return;
  // Appendix A: all our pixels are done: send them, then offer help, up first.
  flush_results();
  // A limit of the image's pixels or more turns cooperation off: no neighbour
  // could ever accept, so no offer is made.
  if (f.offered_to || job_->limit >= std::uint64_t{job_->width} * job_->height) return;
  if (f.victims.empty()) f.victims = victims();
  // Neighbours: up first, every time. Any slave: on from the last one asked,
  // so that each refusal costs one step, not a walk past all earlier ones.
  const std::size_t n = f.victims.size(), start = job_->help_any ? f.next_victim : 0;
  for (std::size_t k = 0; k < n && f.refused_by.size() < n; ++k) {
    const std::size_t at = (start + k) % n;
    const SlaveId to = f.victims[at];
    if (f.refused_by.count(to)) continue;
    f.next_victim = at;
    f.offered_to = to;
    stats_.help_offers_sent++;
    send(to, HelpOffer{job_->id, f.number, id(), f.issue});
    return;
  }
}

std::vector<SlaveId> SlaveCore::victims() const {
  std::vector<SlaveId> out;
  if (!job_->help_any) {
    for (int side : {-1, +1})
      if (const auto n = neighbour(side)) out.push_back(*n);
    return out;
  }
  for (const Peer& p : *frame_->order)
    if (p.id != id()) out.push_back(p.id);
  // The same order every run (the tests replay it), a different one for each slave and frame.
  std::mt19937_64 draw(std::uint64_t{id()} * 0x9e3779b97f4a7c15ull ^ frame_->number);
  std::shuffle(out.begin(), out.end(), draw);
  return out;
}

template <class Visit>
void SlaveCore::for_each_deadline(Visit&& visit) const {
  visit(Deadline{master_deadline(), Timer::MasterSilent});
  visit(Deadline{last_to_master_ + opts_.heartbeat_s, Timer::Heartbeat});
  if (frame_)
    for (const auto& [brick, asked] : db_.outstanding())
      visit(Deadline{asked + opts_.request_timeout_s, Timer::Request, brick});
}

void SlaveCore::fire(double now, const Deadline& d) {
  switch (d.timer) {
    case Timer::MasterSilent:
      hello_backoff_ = std::min(kMaxHelloBackoff, std::max(opts_.heartbeat_s, 2 * hello_backoff_));
      spdlog::warn("slave {}: nothing from the master for {:.1f} s; saying hello again{}", opts_.name,
                   now - last_from_master_, job_ ? fmt::format(" and dropping job {}", job_->id) : "");
      // A Hello tells the master we hold no work: it sets us up afresh (a
      // restarted master knows nothing of the old job, nor our old id). The
      // finished pixels go first, in case it is there after all (we may have
      // been the silent one, stopped): it takes them or drops them as stale.
      if (frame_) flush_results();
      job_.reset();
      frame_.reset();
      procs_.clear();
      last_from_master_ = now;
      start(now);
      break;
    case Timer::Heartbeat:
      // The heartbeat carries the pixels finished so far when there are any, so
      // a slave lost mid-frame takes at most a heartbeat's work with it.
      if (now < last_to_master_ + opts_.heartbeat_s) break;  // the Hello just sent was one
      if (frame_ && frame_->results.unsent() > 0) flush_results();
      else send(kMaster, Heartbeat{});
      break;
    case Timer::Request: {
      // A request that was lost (or a chain that is slow) falls back to the master.
      const auto it = db_.outstanding().find(d.brick);
      if (!frame_ || it == db_.outstanding().end() || now < it->second + opts_.request_timeout_s) break;
      db_.mark_requested(d.brick, now);
      send(kMaster, VoxelRequest{job_->id, frame_->number, job_->dataset->meta.content_hash, d.brick,
                                 static_cast<std::uint8_t>(RequestMode::Copy), id(), id()});
      break;
    }
  }
}

void SlaveCore::tick(double now) {
  now_ = now;
  std::vector<Deadline> due;
  for_each_deadline([&](const Deadline& d) {
    if (now >= d.due) due.push_back(d);
  });
  for (const Deadline& d : due) fire(now, d);
}

double SlaveCore::next_wakeup() const {
  double t = std::numeric_limits<double>::infinity();
  for_each_deadline([&](const Deadline& d) { t = std::min(t, d.due); });
  return t;
}

double SlaveCore::master_deadline() const {
  return last_from_master_ + std::max(opts_.heartbeat_s * liveness_, hello_backoff_);
}

void SlaveCore::leave(double now) {
  now_ = now;
  if (frame_) flush_results();
  send(kMaster, Goodbye{});
}

void SlaveCore::add_busy_time(double seconds, double cpu_seconds) {
  if (!frame_) return;
  stats_.busy_s += seconds;
  stats_.busy_cpu_s += cpu_seconds;
}

}  // namespace vrc::slave
