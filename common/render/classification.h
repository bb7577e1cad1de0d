// The transfer function baked for one step size: a table of colour and
// step-corrected opacity over the value, built once per frame setup in double
// with det_math so every node gets the same bits, then read in float per sample.
#pragma once

#include <algorithm>
#include <vector>

#include "common/render/transfer_function.h"

namespace vrc {

class ClassificationTable {
 public:
  static constexpr int kEntries = 4096;

  ClassificationTable(const TransferFunction& tf, double step_mm);

  // Table coordinate of a physical value (clamped by lookup()).
  float coord(float value) const { return value * scale_ + bias_; }
  struct Entry {
    float r, g, b, alpha;  // alpha corrected for step_mm
  };
  // Where a coordinate falls in the table: entry i and the weight f of entry i + 1.
  struct Slot {
    int i;
    float f;
  };
  Slot slot(float c) const {
    // Written so that NaN (a corrupt voxel) lands on entry 0, not on an undefined cast.
    c = c > 0.0f ? (c < kEntries - 1 ? c : static_cast<float>(kEntries - 1)) : 0.0f;
    int i = static_cast<int>(c);
    if (i > kEntries - 2) i = kEntries - 2;
    return {i, c - static_cast<float>(i)};
  }
  // The step-corrected opacity alone, as lookup(c).alpha computes it: the
  // ray loop asks this first and reads colour only for visible samples. The
  // opacities also live in their own array, a quarter of the entries' bytes,
  // so the test that most samples end at stays in the L1 cache.
  float alpha(Slot s) const { return alpha_[s.i] + s.f * (alpha_[s.i + 1] - alpha_[s.i]); }
  float alpha(float c) const { return alpha(slot(c)); }
  // Every coordinate below this one has alpha() 0: slot() gives it two
  // entries of opacity 0 (or entry 0 alone, at weight 0). The ray loop tests
  // this before it computes the slot and reads the table: most samples it
  // classifies lie below the transfer function's first opaque value.
  float clear_below() const { return clear_below_; }
  Entry lookup(Slot s) const {
    const Entry& a = entries_[s.i];
    const Entry& b = entries_[s.i + 1];
    const float f = s.f;
    return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b), a.alpha + f * (b.alpha - a.alpha)};
  }
  Entry lookup(float c) const { return lookup(slot(c)); }
  // True if every value in [lo, hi] classifies to opacity exactly 0, as lookup() computes it:
  // opaque_between(first_entry(lo), last_entry(hi)) is false.
  bool transparent(float lo, float hi) const { return !opaque_between(first_entry(lo), last_entry(hi)); }
  // The entries lookup() can read for a value: from first_entry(v) to last_entry(v).
  int first_entry(float value) const { return entry(coord(value), false); }
  int last_entry(float value) const { return entry(coord(value), true); }
  // True if some entry in [a, b] has an opacity above 0.
  bool opaque_between(int a, int b) const { return opaque_prefix_[b + 1] - opaque_prefix_[a] != 0; }
  // True if transparent() answers the same as o.transparent() for every range.
  bool same_transparency(const ClassificationTable& o) const {
    return scale_ == o.scale_ && bias_ == o.bias_ && opaque_prefix_ == o.opaque_prefix_;
  }
  // Opacity for a segment of length ds instead of the table's step (a ray's last, shorter segment).
  static double correct(double alpha_step, double step_mm, double ds);
  double step_mm() const { return step_mm_; }

 private:
  // lookup() blends entries i = floor(c) and i + 1 with weight c - i, so
  // entry i + 1 matters only where that weight is not zero.
  static int entry(float c, bool upper) {
    c = c < 0.0f ? 0.0f : (c > static_cast<float>(kEntries - 1) ? static_cast<float>(kEntries - 1) : c);
    const int i = std::min(static_cast<int>(c), kEntries - 2);
    return upper && c > static_cast<float>(i) ? i + 1 : i;
  }

  std::vector<Entry> entries_;
  std::vector<float> alpha_;        // entries_[i].alpha
  std::vector<int> opaque_prefix_;  // opaque_prefix_[i]: entries before i with alpha > 0
  float scale_ = 1.0f, bias_ = 0.0f;
  float clear_below_ = 0.0f;
  double step_mm_;
};

// Opacity alpha_tf given per unit_length, for a path of length ds:
// 1 - (1 - alpha_tf)^(ds / unit_length), with no log(0) and no 0 * inf.
double corrected_opacity(double alpha_tf, double ds, double unit_length);

}  // namespace vrc
