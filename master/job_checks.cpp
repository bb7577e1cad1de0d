#include "job_checks.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "common/render/pixel_format.h"
#include "proto/codec.h"
#include "proto/convert.h"

namespace vrc::master {

using proto::ProtocolError;

namespace {
// A FrameDelivery carries the frame's owners as runs, and its statistics:
// some 750 bytes a slave (seen with 300), at most twice that with long names
// and numbers. The slaves' results make the runs: a few hundred a frame, but
// at worst one a pixel, of at most 16 bytes (msgpack's [uint32, uint32,
// uint32]). Its pixels travel in the results, each within a message's size.
constexpr std::uint64_t kDeliveryBytesPerPixel = 16;
constexpr std::uint64_t kDeliveryBytesPerSlave = 1536;
constexpr std::uint64_t kDeliveryOverhead = 1 << 20;
// Envelope and fields of a VoxelData around its voxels.
constexpr std::uint64_t kBrickOverhead = 256;
constexpr std::size_t kMaxTransferFunctionBytes = 1 << 20;
constexpr double kMaxDegrees = 1e6, kMaxDistanceMm = 1e12;

void refuse(const std::string& why) { throw ProtocolError(why); }
}  // namespace

std::uint64_t master_inbound_bytes(const Limits& limits) {
  // msgpack: a double takes 9 bytes, a uint32 at most 5; a result's pixel
  // 16 bytes of colour, 4 of weight and, at worst, a range of its own (11).
  constexpr std::uint64_t kEnvelope = 64 << 10;
  const std::uint64_t submission = 9 * std::uint64_t{limits.max_frames} + kMaxTransferFunctionBytes + kEnvelope;
  const std::uint64_t stats = 5 * std::uint64_t{limits.max_bricks} + kEnvelope;
  const std::uint64_t result = std::uint64_t{proto::kMaxResultPixels} * (16 + 4 + 11) + kEnvelope;
  return std::min<std::uint64_t>(limits.max_message_bytes, std::max({submission, stats, result}));
}

std::uint64_t delivery_bytes(const proto::SubmitJob& m, std::size_t slaves) {
  const std::uint64_t pixels = std::uint64_t{m.width} * m.height;
  return pixels * kDeliveryBytesPerPixel + kDeliveryBytesPerSlave * slaves + kDeliveryOverhead;
}

void check_submission(const proto::SubmitJob& m, const Limits& limits, std::size_t slaves) {
  const std::uint64_t pixels = std::uint64_t{m.width} * m.height;
  if (m.width < 1 || m.height < 1 || pixels > limits.max_image_pixels)
    refuse(fmt::format("image size {}x{} is outside the master's limit of {} pixels", m.width, m.height,
                       limits.max_image_pixels));
  if (!valid_pixel_format(m.pixel_format)) refuse("pixel format is 0 (8-bit RGB), 1 (float RGBA) or 2 (8-bit RGBA)");
  if (delivery_bytes(m, slaves) > limits.max_message_bytes)
    refuse(fmt::format("a frame of {}x{} would not fit in one message of at most {} bytes (limits.max_message_bytes)",
                       m.width, m.height, limits.max_message_bytes));
  if (m.azimuths_deg.empty() || m.azimuths_deg.size() > limits.max_frames)
    refuse(fmt::format("a job needs 1..{} frames, not {}", limits.max_frames, m.azimuths_deg.size()));
  // Angles past a million degrees are typing errors; their sines lose all precision.
  for (double a : m.azimuths_deg)
    if (!(std::abs(a) <= kMaxDegrees)) refuse("azimuths must be finite, within a million degrees");
  if (!(std::abs(m.elevation_deg) <= kMaxDegrees) || !(std::abs(m.distance) <= kMaxDistanceMm) ||
      !(m.fov_deg > 0 && m.fov_deg < 180))
    refuse("camera numbers out of range");
  const proto::Vec3& u = m.up_axis;
  const double up_length = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
  if (!std::isfinite(up_length) || !(up_length > 0)) refuse("the up axis must be finite and not zero");
  if (m.orthographic > 1) refuse("projection is 0 or 1");
  if (m.explicit_camera) {
    // As `vrc render` checks --eye, --center and --up.
    const glm::dvec3 eye = proto::from_msg(m.eye), center = proto::from_msg(m.center), up = proto::from_msg(m.up);
    for (const glm::dvec3& v : {eye, center, up})
      for (int a = 0; a < 3; ++a)
        if (!(std::abs(v[a]) <= kMaxDistanceMm)) refuse("the explicit camera's vectors must be finite");
    if (eye == center) refuse("the explicit camera's eye and centre must differ");
    if (glm::cross(center - eye, up) == glm::dvec3(0.0))
      refuse("the explicit camera's up vector must not be parallel to the view direction");
  }
  if (m.brick_size < 1 || m.brick_size > 1024) refuse("brick size must lie in 1..1024");
  if (m.tf_json.size() > kMaxTransferFunctionBytes)
    refuse(fmt::format("the transfer function is over {} bytes", kMaxTransferFunctionBytes));
}

void check_bricking(const std::string& path, const Volume& volume, int brick_size, const Limits& limits) {
  BrickGrid grid;
  grid.dims = volume.dims;
  grid.brick_size = brick_size;
  // In 64 bits: at brick size 1 the grid's own 32-bit count can overflow.
  // A brick holds at most brick_size cells a side and 3 voxels of ghosts.
  std::uint64_t bricks = 1, voxels_a_brick = 1;
  for (int a = 0; a < 3; ++a) {
    bricks *= static_cast<std::uint64_t>(grid.bricks(a));
    voxels_a_brick *= static_cast<std::uint64_t>(std::min<std::int64_t>(brick_size, grid.cells(a))) + 3;
  }
  if (bricks > limits.max_bricks)
    refuse(
        fmt::format("'{}' in bricks of {} cells makes more than {} bricks (limits.max_bricks): choose a larger "
                    "brick size",
                    path, brick_size, limits.max_bricks));
  const std::uint64_t bytes = bricks * voxels_a_brick * scalar_size(volume.type);
  if (bytes > limits.max_volume_bytes)
    refuse(
        fmt::format("'{}' in bricks of {} cells takes {} bytes with their ghost voxels, over the master's limit of "
                    "{} (limits.max_volume_bytes): choose a larger brick size",
                    path, brick_size, bytes, limits.max_volume_bytes));
}

proto::VolumeMetaMsg check_dataset(const proto::SubmitJob& m, const BrickedVolume& volume, const Limits& limits) {
  const VolumeMeta& meta = volume.meta;
  if (meta.voxel_bytes() > limits.max_volume_bytes)
    refuse(fmt::format("'{}' holds {} bytes of voxels, over the master's limit of {}", m.volume, meta.voxel_bytes(),
                       limits.max_volume_bytes));
  const std::uint64_t brick_bytes = meta.brick_bytes(0);  // a largest one
  if (brick_bytes + kBrickOverhead > limits.max_message_bytes)
    refuse(fmt::format("bricks of {} cells of this dataset take {} bytes, over the message limit of {}",
                       meta.grid.brick_size, brick_bytes, limits.max_message_bytes));
  // The setup must pass the slaves' own decoder (its size and element count).
  const proto::JobSetup setup{0, proto::to_msg(meta), m.tf_json, m.settings, m.width, m.height, 1, 1};
  const proto::Decoded d = proto::decode(proto::encode(setup), limits.max_message_bytes);
  std::string why = d.error;
  if (d.message) try {
      proto::from_msg(setup.volume);
    } catch (const proto::ProtocolError& e) {
      why = e.what();
    }
  if (!why.empty())
    refuse(fmt::format("the job's setup for bricks of {} cells would be refused by the slaves: {}",
                       meta.grid.brick_size, why));
  return setup.volume;
}

}  // namespace vrc::master
