// A frame's pixels at the client. The master relays each result it takes as
// the slave sent it (ComputationResult, deflated or not) and then ends the
// frame with a FrameDelivery of its owners and statistics; the client puts
// the pixels where they go, so that no single node of the cluster copies
// every pixel in and then out again (bench/README, "bench/scale").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/render/pixel_format.h"
#include "proto/messages.h"

namespace vrc::cli {

// A whole frame, as `vrc orbit` writes it.
struct DeliveredFrame {
  proto::JobId job = 0;
  std::uint32_t frame = 0, width = 0, height = 0;
  std::uint8_t pixel_format = 0;
  std::vector<char> colors;            // per pixel in pixel_format
  std::vector<std::uint32_t> weights;  // cost per pixel
  std::vector<proto::OwnerRun> owners;
  std::string stats_json;  // the frame's and its slaves'
};

class FramePixels {
 public:
  FramePixels(std::uint32_t width, std::uint32_t height, PixelFormat format);
  // Puts a result's pixels in place (inflating them first). An error text if
  // it is malformed, names a pixel outside the image or one already placed.
  std::string add(proto::ComputationResult r);
  // The frame, once every pixel has come: its owners and statistics (made
  // JSON here) from `d`. An error text if some pixel is missing or `d` is not
  // of this size.
  std::string finish(proto::FrameDelivery d, DeliveredFrame& out);

 private:
  std::uint32_t width_, height_;
  PixelFormat format_;
  std::size_t bpp_;
  std::vector<char> colors_;
  std::vector<std::uint32_t> weights_;
  std::vector<std::uint8_t> placed_;  // a flag a pixel
  std::uint64_t count_ = 0;           // pixels placed
};

}  // namespace vrc::cli
