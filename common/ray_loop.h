// The ray loop's builds: ray_caster.cpp compiled for each CPU variant
// (cpu_variant.h), each in its own namespace. advance_ray() picks one.
#pragma once

#include "ray_caster.h"

namespace vrc {
namespace cpu_baseline {
RayStatus advance_ray(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                      BrickId* needed, std::vector<std::uint8_t>* used);
}
namespace cpu_x86_64_v3 {
RayStatus advance_ray(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                      BrickId* needed, std::vector<std::uint8_t>* used);
}
}  // namespace vrc
