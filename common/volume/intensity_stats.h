// What a volume's values say about it: their range, the percentiles of the
// voxels above the background, and what the file says the volume is. The
// master reads them once a dataset (bricks.h) and picks the transfer
// function of a job that names none from them (render/auto_transfer_function.h).
#pragma once

#include <string>

#include "common/volume/volume.h"

namespace vrc {

struct IntensityStats {
  double min = 0, max = 0;
  // Percentiles of the voxels above `min` (within 1/4096 of the range);
  // both `min` if there are none.
  double p01 = 0, p99 = 0;
  std::string modality;  // Volume::modality: what the file says it is, if it says
};

// One pass over the voxels' physical values.
IntensityStats intensity_stats(const Volume& v);

}  // namespace vrc
