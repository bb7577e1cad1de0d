// The ray loop's builds: ray_caster.cpp compiled for each CPU variant
// (cpu_variant.h), each in its own namespace. ray_march_for() picks one.
#pragma once

#include "common/render/ray_caster.h"

namespace vrc {
namespace cpu_baseline {
RayMarch ray_march_for(const FrameSetup& frame);
}
namespace cpu_x86_64_v3 {
RayMarch ray_march_for(const FrameSetup& frame);
}
}  // namespace vrc
