#include "common/render/classification.h"

#include <algorithm>
#include <limits>

#include "common/render/det_math.h"

namespace vrc {

double corrected_opacity(double alpha_tf, double ds, double unit_length) {
  if (alpha_tf <= 0.0 || ds <= 0.0) return 0.0;
  if (alpha_tf >= 1.0) return 1.0;
  // -expm1(r log1p(-a)) keeps full precision for tiny steps and tiny opacities.
  return -det::expm1(ds / unit_length * det::log1p(-alpha_tf));
}

double ClassificationTable::correct(double alpha_step, double step_mm, double ds) {
  return corrected_opacity(alpha_step, ds, step_mm);
}

ClassificationTable::ClassificationTable(const TransferFunction& tf, double step_mm)
    : entries_(kEntries), alpha_(kEntries), opaque_prefix_(kEntries + 1, 0), step_mm_(step_mm) {
  double lo = tf.domain_lo(), hi = tf.domain_hi();
  if (!(hi > lo)) hi = lo + 1.0;  // one-point functions are constant; any span will do
  const double step = (hi - lo) / (kEntries - 1);
  scale_ = static_cast<float>(1.0 / step);
  bias_ = static_cast<float>(-lo / step);
  for (int i = 0; i < kEntries; ++i) {
    const double v = lo + i * step;
    const auto c = tf.color_at(v);
    entries_[i] = {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b),
                   static_cast<float>(corrected_opacity(tf.opacity_at(v), step_mm, tf.unit_length))};
    alpha_[i] = entries_[i].alpha;
    opaque_prefix_[i + 1] = opaque_prefix_[i] + (entries_[i].alpha > 0.0f ? 1 : 0);
  }
  // With z the first entry of opacity above 0, a coordinate c < z - 1 has
  // floor(c) + 1 < z (c < 0 clamps to entry 0, weight 0). For z = 0 none does.
  const int z =
      static_cast<int>(std::find_if(alpha_.begin(), alpha_.end(), [](float a) { return a > 0.0f; }) - alpha_.begin());
  clear_below_ = z == 0 ? -std::numeric_limits<float>::infinity() : static_cast<float>(z - 1);
}

}  // namespace vrc
