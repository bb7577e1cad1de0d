// The statistics of a rendered frame, as written to --stats files.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/render/frame_setup.h"
#include "common/render/render_image.h"

namespace vrc {

// min / max / mean / total of the per-pixel cost (the paper's pixel weights).
nlohmann::json cost_summary(const std::vector<std::uint32_t>& cost);
// Camera, settings, image size, counters: what a frame's statistics always carry.
nlohmann::json frame_stats(const FrameSetup& frame, const RenderCounters& counters,
                           const std::vector<std::uint32_t>& cost);

}  // namespace vrc
