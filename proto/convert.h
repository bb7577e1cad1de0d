// Between wire structs and the renderer's types. The from_* functions check
// what they take (sizes, ranges, finite numbers) and throw ProtocolError, so a
// bad message is refused before it reaches the renderer.
#pragma once

#include <memory>
#include <stdexcept>

#include "common/render/camera.h"
#include "common/render/render_settings.h"
#include "common/volume/bricks.h"
#include "messages.h"

namespace vrc::proto {

struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Vec3 to_msg(const glm::dvec3& v);
glm::dvec3 from_msg(const Vec3& v);

CameraMsg to_msg(const Camera& c);
Camera from_msg(const CameraMsg& c);

SettingsMsg to_msg(const RenderSettings& s);
RenderSettings from_msg(const SettingsMsg& s);

VolumeMetaMsg to_msg(const VolumeMeta& m);
VolumeMeta from_msg(const VolumeMetaMsg& m);

// A brick of `meta` as VoxelData (job, frame, sender and moved left to the caller).
VoxelData to_voxel_data(const Brick& b, std::uint64_t dataset);
// Checks the brick's id, origin, size and byte count against the grid it belongs to.
std::shared_ptr<const Brick> from_voxel_data(const VoxelData& d, const VolumeMeta& meta);

}  // namespace vrc::proto
