// The part of a volume a transfer function shows, for the camera to frame
// (--fit visible): a CT's table and the air around the head fill most of a
// frame fitted to the whole box.
#pragma once

#include <optional>

#include "common/render/camera.h"
#include "common/render/render_settings.h"
#include "common/render/transfer_function.h"
#include "common/volume/bricks.h"

namespace vrc {

// The world box of the bricks not wholly transparent under `tf` (composite
// blending; their cells' extent), or nothing if every brick is (and for MIP,
// where nothing is skipped, the whole volume's box).
std::optional<Box> visible_box(const VolumeMeta& meta, const TransferFunction& tf, const RenderSettings& settings);

}  // namespace vrc
