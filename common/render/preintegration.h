// Pre-integrated classification: the transfer function integrated over a
// whole ray segment instead of read at one point, so a transfer function that
// rises from 0 to 1 within one HU or has a peak one HU wide is not missed by
// a step that jumps over those values.
//
// A segment of length step_mm is taken to run linearly from the value at its
// front to the value at its back. A 2-D table over (front, back) on a grid of
// kNodes values across the transfer function's domain holds the segment's
// opacity, opacity-weighted colour and where along it the colour comes from,
// with the attenuation inside the segment, composited from the domain's
// intervals (each integrated finely).
// It is built in double with det_math, so every node gets the same bits, once
// per transfer function and step (shared_preintegration_table() keeps it
// across frames), and read per segment in float with bilinear weights.
// A segment that leaves the domain (the transfer function is constant beyond
// its end points) is split there, so air before a bone edge does not stretch
// the bone's opacity over the whole segment.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include "common/render/classification.h"
#include "common/render/transfer_function.h"

namespace vrc {

class PreintegrationTable {
 public:
  static constexpr int kNodes = 512;
  using Entry = ClassificationTable::Entry;  // colour is the segment's mean (opacity-weighted) colour
  struct Segment {
    Entry entry;
    float at;  // where the colour comes from, on average: 0 the front, 1 the back (shading samples the gradient there)
  };

  PreintegrationTable(const TransferFunction& tf, double step_mm);

  // The segment of length step_mm from value `front` to value `back`; all
  // zero where the segment is transparent.
  Segment segment(float front, float back) const {
    const float cf = front * scale_ + bias_, cb = back * scale_ + bias_;
    if (cf >= 0.0f && cf <= kLastNode && cb >= 0.0f && cb <= kLastNode) {
      // Most segments cross no opacity at all: two small tables say so.
      if (clear(std::min(cf, cb), std::max(cf, cb))) return {{0.0f, 0.0f, 0.0f, 0.0f}, 0.0f};
      return blend(cf, cb);
    }
    return segment_beyond(front, back);  // also NaN
  }
  // True if every segment between values in [lo, hi] has opacity exactly 0, as segment() computes it.
  bool transparent(float lo, float hi) const;
  double step_mm() const { return step_mm_; }

 private:
  static constexpr float kLastNode = static_cast<float>(kNodes - 1);

  // True if no node that blend() reads between coordinates lo <= hi (in
  // [0, kLastNode]) has opacity, nor any interval between them: blend() would give 0.
  bool clear(float lo, float hi) const {
    const int a = std::min(static_cast<int>(lo), kNodes - 2);
    int b = std::min(static_cast<int>(hi), kNodes - 2);
    if (hi > static_cast<float>(b)) ++b;  // the upper node, where its weight is not zero
    return opaque_nodes_[b + 1] - opaque_nodes_[a] == 0 && opaque_intervals_[b] - opaque_intervals_[a] == 0;
  }

  Segment blend(float cf, float cb) const {
    const int i = cf < kLastNode ? static_cast<int>(cf) : kNodes - 2;
    const int j = cb < kLastNode ? static_cast<int>(cb) : kNodes - 2;
    const float fi = cf - static_cast<float>(i), fj = cb - static_cast<float>(j);
    const std::size_t o = static_cast<std::size_t>(i) * kNodes + static_cast<std::size_t>(j);
    auto bilinear = [&](const std::vector<float>& t) {
      const float lo = t[o] + fj * (t[o + 1] - t[o]);
      const float hi = t[o + kNodes] + fj * (t[o + kNodes + 1] - t[o + kNodes]);
      return lo + fi * (hi - lo);
    };
    const float a = bilinear(alpha_);
    if (!(a > 0.0f)) return {{0.0f, 0.0f, 0.0f, 0.0f}, 0.0f};
    return {{bilinear(red_) / a, bilinear(green_) / a, bilinear(blue_) / a, a}, bilinear(at_) / a};
  }
  Segment segment_beyond(float front, float back) const;

  // Row `front` node, column `back` node; colours and positions premultiplied by opacity.
  std::vector<float> alpha_, red_, green_, blue_, at_;
  std::vector<int> opaque_intervals_;  // prefix counts: intervals [v_k, v_k+1] with extinction > 0
  std::vector<int> opaque_nodes_;      // prefix counts: nodes v_k with opacity > 0
  float scale_ = 1.0f, bias_ = 0.0f;
  float lo_value_ = 0.0f, hi_value_ = 1.0f;  // the domain's ends
  double step_mm_;
};

// The table for (tf, step_mm), built on first use and kept for the next
// frames of a job: the master and every slave set up each frame afresh.
std::shared_ptr<const PreintegrationTable> shared_preintegration_table(const TransferFunction& tf, double step_mm);

}  // namespace vrc
