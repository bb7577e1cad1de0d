// The three pictures of one delivered frame: frame_NNNN.png (the same bytes
// `vrc render` writes for that camera), ownership_NNNN.png (which slave
// computed each pixel) and weights_NNNN.png (each pixel's cost).
#pragma once

#include <filesystem>
#include <string>

#include "proto/messages.h"

namespace vrc::cli {

struct FrameFiles {
  std::string frame, ownership, weights;
};

// Empty if the delivery's buffers fit its width x height, else what is wrong.
std::string check_delivery(const proto::FrameDelivery& d);

// Writes the three files into `dir`; throws std::runtime_error.
FrameFiles write_frame_files(const std::filesystem::path& dir, const proto::FrameDelivery& d);

}  // namespace vrc::cli
