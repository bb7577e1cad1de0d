// One frame being put together from the slaves' results.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/pixel_format.h"
#include "proto/messages.h"

namespace vrc::master {

class FrameAssembly {
 public:
  FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format);

  // Takes a result from the slave at `position`. Pixels already held are
  // ignored (a re-issued range may come twice). Returns an error text for a
  // malformed result, which is then taken not at all.
  std::string add(const proto::ComputationResult& r, std::uint8_t position);
  bool complete() const { return received_ == held_.size(); }
  std::uint32_t received() const { return received_; }
  std::uint32_t computed_by(std::uint8_t position) const { return computed_[position]; }
  // The smallest range holding every pixel not yet received (count 0 when complete).
  proto::PixelRange missing_span() const;

  // The colours, bytes_per_pixel(format) a pixel, handed over for the
  // delivery (nothing reads them after that).
  std::vector<char> take_colors() { return std::move(colors_); }
  const std::vector<std::uint32_t>& weights() const { return weights_; }
  // Who computed which pixels: in pixel order, neighbouring runs of one
  // slave joined. Whole (covering the image) once complete.
  std::vector<proto::OwnerRun> owner_runs() const;

 private:
  std::size_t bpp_;
  std::vector<char> colors_;
  std::vector<std::uint32_t> weights_;
  std::vector<std::uint8_t> held_;        // per pixel: taken yet
  std::vector<proto::OwnerRun> runs_;     // as taken: disjoint, in no order
  std::uint32_t received_ = 0;
  std::array<std::uint32_t, 256> computed_{};  // pixels taken, by position
};

}  // namespace vrc::master
