// The transfer function vrc picks for a volume when none is asked for (--tf
// auto, SubmitJob with no transfer function).
//
// A CT is in Hounsfield units: air at -1000. An MRI has no absolute scale:
// its values are non-negative and their range depends on the scanner, so a
// fixed preset fits one series and hides or floods the next. Hence: a
// volume the file calls a CT (DICOM's Modality CT) or, where the file does
// not say, whose lowest value is -500 or less, is a CT (ct-bone); any other
// is taken for an MRI, and gets mri-brain stretched over the 1st to 99th
// percentile of its values above the lowest one (the background).
#pragma once

#include <string>

#include "common/render/transfer_function.h"
#include "common/volume/intensity_stats.h"

namespace vrc {

struct AutoTransferFunction {
  TransferFunction tf;
  std::string why;  // one line: what was chosen, and from what
};
AutoTransferFunction auto_transfer_function(const IntensityStats& s);

}  // namespace vrc
