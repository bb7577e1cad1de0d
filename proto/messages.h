// The wire vocabulary: every message the master, the slaves and the client
// exchange. Plain structs; their msgpack encoding is in codec.h. Each message
// names its job and frame so a late one is recognised and dropped.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#ifndef MSGPACK_NO_BOOST
#define MSGPACK_NO_BOOST
#endif
#include <msgpack.hpp>

#include "common/config/cluster_defaults.h"

namespace vrc::proto {

// 3: re-issue numbers, heartbeats in JobAccepted, status.
// 4: SettingsMsg carries preintegrate and VolumeMetaMsg block_border_ranges (a
// peer without them would render other pixels).
// 5: a job's pixel_format (common/render/pixel_format.h): colours as 8-bit RGB unless
// the client asks for float RGBA.
// 6: weights in 16 bits when they fit (proto/pixel_weights.h), FrameDelivery's
// owners as runs.
// 7: NewComputation lists the bricks dealt to its slave, which come after it;
// SlaveFrameStats counts the rays' waits for them.
// 8: SlaveFrameStats carries busy_cpu_s.
// 9: Peer carries the slave's name, which its connections to neighbours give
// as their routing id; an accepting HelpReply names its helper and goes
// through the master, which hands the pixels over; ComputationResult carries
// its issue. JobQueued tells a client where its job stands in the queue.
// Results and frames may come deflated (JobSetup::deflate_results, FrameDelivery::packing, until 17).
// 10: a frame may have any number of slaves up to kMaxFrameSlaves (an owner's
// position is no longer one byte); NewComputation sends the frame's order
// only to a slave whose FrameStats did not say it has it (order_epoch).
// 11: JobSetup::help_any_slave (bench/scale's work stealing).
// 12: SubmitJob::series (a DICOM series); VoxelRequest::forwards (the master
// takes a request after SlaveOptions::max_forwards); SlaveFrameStats counts
// the slave's messages.
// 13: VoxelRequest::redirected (the master sends a request on to a slave it
// believes holds the brick).
// 14: PixelFormat::Rgba8 (PNGs with a transparent background); SubmitJob's
// explicit camera (eye, center, up), which the azimuths turn; JobQueued
// says, once started, how many slaves and bricks dealt.
// 15: SettingsMsg::blend 3 (MinIP) and 4 (average), rows of the blend table;
// StatusReport::rejected, the master's refusals by reason; JobEnded, so that
// a slave logs each job's summary line.
// 16: SlaveFrameStats carries held_bytes and peak_rss_bytes; VolumeMetaMsg's
// block ranges are bytes, deflated; DealReceived paces the deal, JobSetup says how often.
// 17: the master relays each result it takes to the client as it came (a
// ComputationResult, deflated or not), and FrameDelivery carries no pixels:
// the client assembles the frame, and no one node copies every pixel in and out;
// the slaves' statistics come as SlaveReports, which the client makes JSON.
// 18: JobSetup::result_packing (plain, deflated or LZ4) in place of deflate_results.
inline constexpr std::uint16_t kProtocolVersion = 18;

using JobId = std::uint64_t;
using SlaveId = std::uint32_t;
inline constexpr SlaveId kMaster = 0xffffffffu;  // a request's holder when no slave has the brick
// The slaves a master knows, and so at most a frame's: a frame's statistics
// and the orders it sends grow with them.
inline constexpr std::uint32_t kMaxFrameSlaves = 8192;

struct Vec3 {
  double x = 0, y = 0, z = 0;
  MSGPACK_DEFINE(x, y, z)
};

struct CameraMsg {
  Vec3 eye, center, up;
  double fov_deg = 30;
  std::uint8_t orthographic = 0;
  double ortho_height = 1;
  MSGPACK_DEFINE(eye, center, up, fov_deg, orthographic, ortho_height)
};

struct SettingsMsg {
  double step_mm = 0, early_termination = 0.99;
  bool skip_empty = true, shading = true;
  double ambient = 0.25, diffuse = 0.7, specular = 0.3, shininess = 24;
  Vec3 light_color{1, 1, 1};
  bool light_at_eye = true;
  Vec3 light_position;
  std::uint8_t blend = 0;  // 0: the transfer function's, else 1 + Blend (common/render/blend_modes.h)
  Vec3 background;
  bool preintegrate = false;
  MSGPACK_DEFINE(step_mm, early_termination, skip_empty, shading, ambient, diffuse, specular, shininess, light_color,
                 light_at_eye, light_position, blend, background, preintegrate)
};

// What a slave must know of a dataset to render it without holding it.
struct VolumeMetaMsg {
  std::uint64_t content_hash = 0;
  std::vector<std::int64_t> dims;  // 3
  Vec3 spacing, origin;
  std::uint8_t type = 0;  // vrc::ScalarType
  double value_scale = 1, value_offset = 0;
  std::int32_t brick_size = 32;
  // Float pairs in host order, as bytes: a dataset of gigabytes has millions
  // of blocks, and as msgpack floats their decoding took a slave seconds.
  std::vector<char> block_ranges;         // min, max per block
  std::vector<char> block_border_ranges;  // min, max per block and kBorderVoxels around
  // Both deflated (pixel_packing.h's kDeflated), as to_msg() sends them:
  // neighbouring blocks' ranges repeat (air), and the master sends the
  // tables to every slave of a job.
  std::uint8_t packing = 0;
  MSGPACK_DEFINE(content_hash, dims, spacing, origin, type, value_scale, value_offset, brick_size, block_ranges,
                 block_border_ranges, packing)
};

struct Peer {
  SlaveId id = 0;
  std::string endpoint;
  std::string name;  // the routing id of its connections to its neighbours' inboxes
  bool operator==(const Peer&) const = default;
  MSGPACK_DEFINE(id, endpoint, name)
};

struct PixelRange {
  std::uint32_t first = 0, count = 0;
  MSGPACK_DEFINE(first, count)
};
inline std::uint64_t pixel_count(const std::vector<PixelRange>& ranges) {
  std::uint64_t n = 0;
  for (const PixelRange& r : ranges) n += r.count;
  return n;
}

// --- registration and liveness ---
struct Hello {  // slave -> master
  std::string name, endpoint;
  std::uint32_t processes = kDefaultProcesses;
  MSGPACK_DEFINE(name, endpoint, processes)
};
struct Welcome {  // master -> slave
  SlaveId id = 0;
  std::uint32_t heartbeat_ms = kDefaultHeartbeatMs, liveness = kDefaultLiveness;
  MSGPACK_DEFINE(id, heartbeat_ms, liveness)
};
struct Heartbeat {
  MSGPACK_DEFINE()
};

// --- client <-> master ---
struct SubmitJob {
  std::string volume;   // path on the master, under its data root
  std::string tf_json;  // the transfer function itself; empty: the master picks one for the volume
                        // (common/render/auto_transfer_function.h)
  SettingsMsg settings;
  std::uint32_t width = 512, height = 512;
  std::int32_t brick_size = 32;
  Vec3 up_axis{0, 0, 1};
  double elevation_deg = 0, distance = 0, fov_deg = 30;
  std::uint8_t orthographic = 0;
  std::vector<double> azimuths_deg;  // one per frame
  std::uint8_t pixel_format = 0;     // PixelFormat of the frames' colours
  bool fit_visible = false;          // the orbit frames visible_box(), not the whole volume (--fit visible)
  std::string series;                // DICOM: the SeriesInstanceUID, where `volume` holds several
  // An explicit camera instead of the orbit's: frame i is it turned by
  // azimuths_deg[i] about `up` through `center` (common/render/camera.h, turned()).
  bool explicit_camera = false;
  Vec3 eye, center, up;
  MSGPACK_DEFINE(volume, tf_json, settings, width, height, brick_size, up_axis, elevation_deg, distance, fov_deg,
                 orthographic, azimuths_deg, pixel_format, fit_visible, series, explicit_camera, eye, center, up)
};
struct JobAccepted {
  JobId job = 0;
  std::uint32_t frames = 0, slaves = 0;
  // The client heartbeats at this interval while its job lives; the master
  // cancels the job of a client silent for `liveness` intervals, and the
  // client gives up on a master as silent.
  std::uint32_t heartbeat_ms = kDefaultHeartbeatMs, liveness = kDefaultLiveness;
  MSGPACK_DEFINE(job, frames, slaves, heartbeat_ms, liveness)
};
struct JobRejected {
  std::string reason;
  MSGPACK_DEFINE(reason)
};
// Pixels [first, first + count) were computed by the slave at `position` in
// the frame's order.
struct OwnerRun {
  std::uint32_t first = 0, count = 0;
  std::uint32_t position = 0;
  MSGPACK_DEFINE(first, count, position)
};
// What a slave counted in a frame: its FrameStats, in the frame's statistics.
struct SlaveFrameStats {
  std::uint32_t assigned = 0, computed = 0;
  std::uint64_t cost = 0;
  double busy_s = 0, idle_s = 0;
  std::uint32_t help_offers_sent = 0, help_offers_accepted = 0, help_offers_refused = 0;
  std::uint32_t pixels_given = 0, pixels_received = 0, notify_work_sent = 0;
  std::uint32_t voxel_requests_sent = 0, voxel_requests_forwarded = 0, voxel_requests_served = 0;
  std::uint32_t bricks_moved_out = 0, bricks_copied_out = 0, bricks_from_master = 0;
  std::uint64_t bytes_received = 0;
  std::uint32_t bricks_held = 0;
  std::uint64_t samples = 0, samples_skipped = 0;
  std::uint64_t bytes_from_master = 0;                       // of bytes_received
  std::uint64_t samples_terminated = 0, blocks_skipped = 0;  // as in RenderCounters
  std::uint32_t bricks_read = 0;           // bricks this slave's rays read (or waited for) in the frame
  std::uint32_t dealt_bricks_awaited = 0;  // dealt bricks its rays reached before they came: waited for, not asked
  // The CPU time of the slave's thread in busy_s: less than busy_s by the
  // time the slave was ready to run but had no core (a shared machine).
  double busy_cpu_s = 0;
  // Every message the slave sent (to the master and its neighbours) and
  // handled in the frame, from its first NewComputation to its FrameStats.
  std::uint32_t messages_sent = 0, messages_received = 0;
  // At the frame's end: the voxel bytes of the bricks it holds of the
  // dataset, and its process's peak resident memory (0 where not measured).
  std::uint64_t held_bytes = 0, peak_rss_bytes = 0;
  MSGPACK_DEFINE(assigned, computed, cost, busy_s, idle_s, help_offers_sent, help_offers_accepted, help_offers_refused,
                 pixels_given, pixels_received, notify_work_sent, voxel_requests_sent, voxel_requests_forwarded,
                 voxel_requests_served, bricks_moved_out, bricks_copied_out, bricks_from_master, bytes_received,
                 bricks_held, samples, samples_skipped, bytes_from_master, samples_terminated, blocks_skipped,
                 bricks_read, dealt_bricks_awaited, busy_cpu_s, messages_sent, messages_received, held_bytes,
                 peak_rss_bytes)
};
// A slave's part in a finished frame: what the master saw of it, and what it
// reported (FrameStats), for the frame's statistics.
struct SlaveReport {
  SlaveId id = 0;
  std::string name;
  std::uint32_t assigned = 0, assigned_first = 0, computed = 0;
  bool lost = false, stalled = false, dropped = false;
  std::uint64_t pixels_refused = 0;
  bool reported = false;  // its FrameStats came: `stats` holds them
  SlaveFrameStats stats;
  MSGPACK_DEFINE(id, name, assigned, assigned_first, computed, lost, stalled, dropped, pixels_refused, reported, stats)
};
// master -> client: a frame is over. Its pixels came before it, as the
// results the master took (ComputationResult, relayed as the slaves sent
// them), each pixel in exactly one; a frame's results may come while the one
// before it waits for its statistics, never later than that. Its slaves'
// statistics come as they are: the client makes them JSON (stats_json.h),
// which at 1024 slaves had cost the master tens of milliseconds a frame.
struct FrameDelivery {
  JobId job = 0;
  std::uint32_t frame = 0, width = 0, height = 0;
  std::uint8_t pixel_format = 0;    // the job's
  std::vector<OwnerRun> owners;     // in pixel order, each pixel in exactly one
  std::string stats_json;           // the frame's statistics but its slaves'
  std::vector<SlaveReport> slaves;  // in the frame's order
  MSGPACK_DEFINE(job, frame, width, height, pixel_format, owners, stats_json, slaves)
};
struct JobDone {
  JobId job = 0;
  std::uint32_t frames = 0;
  MSGPACK_DEFINE(job, frames)
};
struct JobFailed {
  JobId job = 0;
  std::string reason;
  std::uint32_t frames_delivered = 0;
  MSGPACK_DEFINE(job, reason, frames_delivered)
};

// --- master -> slaves: the work ---
struct JobSetup {
  JobId job = 0;
  VolumeMetaMsg volume;
  std::string tf_json;
  SettingsMsg settings;
  std::uint32_t width = 0, height = 0;
  std::uint32_t processes = kDefaultProcesses, minimum_cooperate_limit = kDefaultMinimumCooperateLimit;
  std::uint8_t pixel_format = 0;    // SubmitJob::pixel_format
  std::uint8_t result_packing = 0;  // the cluster's cluster.pack_pixels (pixel_packing.h's kPlain, ...)
  // A slave that runs dry offers help to any slave of the frame, in an order
  // of its own, not only to its neighbours: work stealing as in OSPRay's
  // MPI device, which bench/scale compares with the paper's neighbours.
  bool help_any_slave = false;
  // The slave confirms frame 1's deal (DealReceived) each time this many
  // more of its bytes came: an eighth of what the master keeps unconfirmed.
  std::uint64_t deal_confirm_bytes = std::uint64_t{4} << 20;
  MSGPACK_DEFINE(job, volume, tf_json, settings, width, height, processes, minimum_cooperate_limit, pixel_format,
                 result_packing, help_any_slave, deal_confirm_bytes)
};
struct NewComputation {
  JobId job = 0;
  std::uint32_t frame = 0;
  CameraMsg camera;
  PixelRange assigned;
  // The slaves of this frame, up to down. The master numbers each order it
  // makes, and leaves `order` empty once the slave's FrameStats said it holds
  // that epoch's (a NewComputation may be lost with a connection): with
  // thousands of slaves, sending every slave the whole order every frame
  // would cost the master's link and CPU the square of the slave count.
  std::vector<Peer> order;
  std::uint32_t order_epoch = 0;
  // 0 for the frame's first assignment, one more for each re-issue (after a
  // slave was lost): cooperation messages carry it, so one left over from an
  // earlier assignment of the same frame is recognised as stale.
  std::uint32_t issue = 0;
  // The bricks the master deals this slave (before a job's first frame),
  // sent after this message in this order: the slave starts computing at
  // once, and a ray that needs one of them waits for it instead of asking.
  std::vector<std::uint32_t> dealt;
  MSGPACK_DEFINE(job, frame, camera, assigned, order, order_epoch, issue, dealt)
};
struct JobEnded {  // master -> the job's slaves: it is over (done, failed or cancelled)
  JobId job = 0;
  MSGPACK_DEFINE(job)
};
// slave -> master: the voxel bytes of the job's dealt bricks it has taken in
// so far. The master keeps at most a window of the deal unconfirmed per
// slave, so that neither end queues a dataset of gigabytes.
struct DealReceived {
  JobId job = 0;
  SlaveId from = 0;
  std::uint64_t bytes = 0;
  MSGPACK_DEFINE(job, from, bytes)
};
struct FrameEnd {  // every pixel is in: report and forget the frame
  JobId job = 0;
  std::uint32_t frame = 0;
  MSGPACK_DEFINE(job, frame)
};

// --- between slaves (and the master as the holder of last resort) ---
enum class RequestMode : std::uint8_t { Move = 0, Copy = 1 };
struct VoxelRequest {
  JobId job = 0;
  std::uint32_t frame = 0;
  std::uint64_t dataset = 0;
  std::uint32_t brick = 0;
  std::uint8_t mode = 0;       // RequestMode
  SlaveId origin = 0;          // who needs it: the data goes straight there
  SlaveId from = 0;            // the previous hop
  std::uint16_t forwards = 0;  // slaves it has passed through
  // Sent on by the master to a slave it believes holds the brick (on the
  // master's link); one that does not hold it sends it back, and the master
  // serves it.
  bool redirected = false;
  MSGPACK_DEFINE(job, frame, dataset, brick, mode, origin, from, forwards, redirected)
};
struct VoxelData {
  JobId job = 0;
  std::uint32_t frame = 0;  // 0: dealt by the master before the job's first frame
  std::uint64_t dataset = 0;
  std::uint32_t brick = 0;
  bool moved = false;                      // the sender dropped its copy
  SlaveId sender = 0;                      // kMaster for the master
  std::vector<std::int64_t> origin, size;  // 3 each
  std::vector<char> data;
  MSGPACK_DEFINE(job, frame, dataset, brick, moved, sender, origin, size, data)
};
struct HelpOffer {
  JobId job = 0;
  std::uint32_t frame = 0;
  SlaveId from = 0;
  std::uint32_t issue = 0;  // NewComputation::issue
  MSGPACK_DEFINE(job, frame, from, issue)
};
// A refusal goes straight back to the helper. An acceptance goes to the
// master, which makes the helper responsible for the pixels and passes it on
// to the helper: the master then takes those pixels from the helper alone,
// and no result can reach it before the hand-over it depends on.
struct HelpReply {
  JobId job = 0;
  std::uint32_t frame = 0;
  SlaveId from = 0;
  bool accept = false;
  PixelRange pixels;        // handed over when accepted
  std::uint32_t issue = 0;  // the offer's
  SlaveId to = 0;           // the helper whose offer this answers
  MSGPACK_DEFINE(job, frame, from, accept, pixels, issue, to)
};
struct NotifyWork {
  JobId job = 0;
  std::uint32_t frame = 0;
  SlaveId from = 0;
  std::uint32_t issue = 0;
  MSGPACK_DEFINE(job, frame, from, issue)
};

// --- slaves -> master: the results ---
// Pixels one result holds at most: a 512x512 frame goes in 16 results of at
// most some 500 KiB (float RGBA, 4-byte weights, a range a pixel at worst),
// which bounds what the master must take in one message.
inline constexpr std::uint32_t kMaxResultPixels = 16384;
// slave -> master, and master -> client for the pixels the master took.
struct ComputationResult {
  JobId job = 0;
  std::uint32_t frame = 0;
  SlaveId from = 0;
  std::vector<PixelRange> ranges;
  std::vector<char> colors;       // per pixel in the job's pixel format, ranges in order
  std::uint8_t weight_bytes = 4;  // a weight's bytes in `weights`: 2 or 4
  std::vector<char> weights;      // cost per pixel, as the colours
  std::uint32_t issue = 0;        // NewComputation::issue of the assignment they were computed under
  std::uint8_t packing = 0;       // colours and weights each packed so (pixel_packing.h: kPlain, kDeflated, kLz4)
  MSGPACK_DEFINE(job, frame, from, ranges, colors, weight_bytes, weights, issue, packing)
};
struct FrameStats {
  JobId job = 0;
  std::uint32_t frame = 0;
  SlaveId from = 0;
  SlaveFrameStats stats;
  std::vector<std::uint32_t> bricks_held;  // ids, so the master knows where data lives
  std::uint32_t order_epoch = 0;           // of the order the slave holds (NewComputation::order_epoch)
  MSGPACK_DEFINE(job, frame, from, stats, bricks_held, order_epoch)
};

struct ErrorMsg {
  std::string text;
  MSGPACK_DEFINE(text)
};

// --- leaving, cancelling, asking ---
struct Goodbye {  // slave -> master: stopping now; drop me from the order
  MSGPACK_DEFINE()
};
struct CancelJob {  // client -> master: the client is leaving; free the cluster
  JobId job = 0;
  MSGPACK_DEFINE(job)
};
struct StatusRequest {  // `vrc status` -> master
  MSGPACK_DEFINE()
};
struct SlaveStatus {
  SlaveId id = 0;
  std::string name, endpoint;
  bool alive = false;
  double silent_s = 0;            // since the master last heard from it
  std::uint32_t bricks_held = 0;  // over all datasets, as far as the master knows
  // Its last frame: 0 if none yet.
  JobId last_job = 0;
  std::uint32_t last_frame = 0;
  bool lost_in_last_frame = false;
  std::uint32_t assigned = 0, computed = 0;  // as the master counted them
  bool stats_reported = false;               // whether `last` holds its report of that frame
  SlaveFrameStats last;
  MSGPACK_DEFINE(id, name, endpoint, alive, silent_s, bricks_held, last_job, last_frame, lost_in_last_frame, assigned,
                 computed, stats_reported, last)
};
struct StatusReport {  // master -> `vrc status`
  std::uint32_t heartbeat_ms = 0, liveness = 0;
  JobId job = 0;  // the running job; 0 when idle
  std::uint32_t frame = 0, frames = 0, jobs_queued = 0;
  std::vector<SlaveStatus> slaves;                // the alive ones in neighbour order, then the others
  std::map<std::string, std::uint64_t> rejected;  // the master's refusals since it started, by reason (refusal.h)
  MSGPACK_DEFINE(heartbeat_ms, liveness, job, frame, frames, jobs_queued, slaves, rejected)
};

// master -> client, before its job's first frame: where the job stands. Time
// queued does not count against the client's time-out.
struct JobQueued {
  JobId job = 0;
  std::uint32_t ahead = 0;           // jobs before it, the running one included
  std::uint32_t missing_slaves = 0;  // configured slaves it waits for (ahead 0), wait_s at most
  double wait_s = 0;
  bool started = false;  // its first frame is out: no more of these
  // With started: the first frame's slaves, and the bricks dealt to them before it.
  std::uint32_t slaves = 0, bricks_dealt = 0;
  std::uint64_t bytes_dealt = 0;
  MSGPACK_DEFINE(job, ahead, missing_slaves, wait_s, started, slaves, bricks_dealt, bytes_dealt)
};

// The order of the alternatives is the wire's type number: append only.
using Message = std::variant<Hello, Welcome, Heartbeat, SubmitJob, JobAccepted, JobRejected, FrameDelivery, JobDone,
                             JobFailed, JobSetup, NewComputation, FrameEnd, VoxelRequest, VoxelData, HelpOffer,
                             HelpReply, NotifyWork, ComputationResult, FrameStats, ErrorMsg, Goodbye, CancelJob,
                             StatusRequest, StatusReport, JobQueued, JobEnded, DealReceived>;

// For logs: "VoxelRequest", ...
const char* message_name(const Message& m);
template <class M>
const char* message_name() {
  return message_name(Message(std::in_place_type<M>));
}

}  // namespace vrc::proto
