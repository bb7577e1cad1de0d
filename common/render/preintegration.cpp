#include "common/render/preintegration.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <glm/vec3.hpp>
#include <list>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "common/render/det_math.h"

namespace vrc {

namespace {

constexpr int kQuadrature = 32;  // midpoint-rule points per interval of the node grid
// Extinction where alpha_tf = 1 (-log 0): a micrometre of it is already
// opaque to float precision, as a point sample of it is in the 1-D table.
constexpr double kOpaqueExtinction = 1e6;

// Where light is absorbed along a homogeneous piece of optical depth D, on
// average, as a fraction of its length: 1/D - 1/(e^D - 1) (1/2 as D -> 0).
double hit_fraction(double depth) {
  if (depth < 1e-6) return 0.5 - depth / 12.0;
  if (depth > 700.0) return 1.0 / depth;
  return 1.0 / depth - 1.0 / det::expm1(depth);
}

// Extinction coefficient per mm: alpha_tf is the opacity of unit_length mm.
double extinction(const TransferFunction& tf, double v) {
  const double a = tf.opacity_at(v);
  if (a <= 0.0) return 0.0;
  if (a >= 1.0) return kOpaqueExtinction / tf.unit_length;
  return -det::log1p(-a) / tf.unit_length;
}

}  // namespace

PreintegrationTable::PreintegrationTable(const TransferFunction& tf, double step_mm)
    : alpha_(kNodes * kNodes),
      red_(kNodes * kNodes),
      green_(kNodes * kNodes),
      blue_(kNodes * kNodes),
      at_(kNodes * kNodes),
      opaque_intervals_(kNodes, 0),
      opaque_nodes_(kNodes + 1, 0),
      step_mm_(step_mm) {
  constexpr int n = kNodes;
  double lo = tf.domain_lo(), hi = tf.domain_hi();
  if (!(hi > lo)) hi = lo + 1.0;  // one-point functions are constant; any span will do
  const double h = (hi - lo) / (n - 1);
  scale_ = static_cast<float>(1.0 / h);
  bias_ = static_cast<float>(-lo / h);
  lo_value_ = static_cast<float>(lo);
  hi_value_ = static_cast<float>(hi);
  auto store = [&](int front, int back, double alpha, const glm::dvec3& premultiplied, double at_premultiplied) {
    const std::size_t o = static_cast<std::size_t>(front) * n + static_cast<std::size_t>(back);
    alpha_[o] = static_cast<float>(alpha);
    red_[o] = static_cast<float>(premultiplied.r);
    green_[o] = static_cast<float>(premultiplied.g);
    blue_[o] = static_cast<float>(premultiplied.b);
    at_[o] = static_cast<float>(at_premultiplied);
  };

  // Interval k = [v_k, v_k+1]: its optical depth per mm of path and unit of
  // value (the integral of the extinction over it) and its colour weighted by extinction.
  std::vector<double> depth(n - 1);
  std::vector<glm::dvec3> color(n - 1);
  for (int k = 0; k + 1 < n; ++k) {
    double sum = 0.0;
    glm::dvec3 weighted(0.0);
    for (int q = 0; q < kQuadrature; ++q) {
      const double v = lo + (k + (q + 0.5) / kQuadrature) * h;
      const double tau = extinction(tf, v);
      sum += tau;
      weighted += tau * tf.color_at(v);
    }
    depth[k] = sum * (h / kQuadrature);
    color[k] = sum > 0.0 ? weighted / sum : tf.color_at(lo + (k + 0.5) * h);
    opaque_intervals_[k + 1] = opaque_intervals_[k] + (depth[k] > 0.0 ? 1 : 0);
  }

  // front == back: a constant segment, as the 1-D table classifies it.
  for (int i = 0; i < n; ++i) {
    const double v = lo + i * h;
    const double a = corrected_opacity(tf.opacity_at(v), step_mm, tf.unit_length);
    store(i, i, a, a * tf.color_at(v), a * hit_fraction(step_mm * extinction(tf, v)));
    opaque_nodes_[i + 1] = opaque_nodes_[i] + (alpha_[static_cast<std::size_t>(i) * n + i] > 0.0f ? 1 : 0);
  }

  // front != back, m intervals apart: the value runs through intervals at
  // (m h) / step_mm per mm, so interval k has opacity 1 - exp(-depth_k
  // step_mm / (m h)); the segment composites them front to back, in
  // ascending order for front < back and descending for front > back.
  // Each interval is 1/m of the segment, its light absorbed at hit_k of it.
  std::vector<double> a(n - 1), hit(n - 1);
  for (int m = 1; m < n; ++m) {
    const double per_depth = step_mm / (m * h);
    for (int k = 0; k + 1 < n; ++k) {
      a[k] = -det::expm1(-per_depth * depth[k]);
      hit[k] = hit_fraction(per_depth * depth[k]);
    }
    for (int i = 0; i + m < n; ++i) {
      double trans = 1.0, at = 0.0;
      glm::dvec3 c(0.0);
      for (int k = i; k < i + m; ++k) {
        const double w = trans * a[k];
        c += w * color[k];
        at += w * ((k - i) + hit[k]);
        trans *= 1.0 - a[k];
      }
      store(i, i + m, 1.0 - trans, c, at / m);
      trans = 1.0;
      at = 0.0;
      c = glm::dvec3(0.0);
      for (int k = i + m - 1; k >= i; --k) {
        const double w = trans * a[k];
        c += w * color[k];
        at += w * ((i + m - 1 - k) + hit[k]);
        trans *= 1.0 - a[k];
      }
      store(i + m, i, 1.0 - trans, c, at / m);
    }
  }
}

PreintegrationTable::Segment PreintegrationTable::segment_beyond(float front, float back) const {
  // NaN (a corrupt voxel) counts as the domain's low end, as the 1-D table puts it on entry 0.
  if (!(front == front)) front = lo_value_;
  if (!(back == back)) back = lo_value_;
  auto coord = [&](float v) { return std::clamp(v * scale_ + bias_, 0.0f, kLastNode); };
  const float fc = std::clamp(front, lo_value_, hi_value_), bc = std::clamp(back, lo_value_, hi_value_);
  if (fc == bc) return blend(coord(fc), coord(bc));  // all on one side: the constant end
  // The ramp leaves the domain: constant at fc up to t1, through the domain
  // to t2, constant at bc after it. Each piece is the table's segment
  // shortened to its fraction of the length, composited front to back.
  const double f = front, span = static_cast<double>(back) - f;
  const double t1 = (fc - f) / span, t2 = (bc - f) / span;
  const struct {
    float from, to;
    double start, fraction;
  } pieces[3] = {{fc, fc, 0.0, t1}, {fc, bc, t1, t2 - t1}, {bc, bc, t2, 1.0 - t2}};
  double trans = 1.0, at = 0.0;
  glm::dvec3 c(0.0);
  for (const auto& p : pieces) {
    if (!(p.fraction > 0.0)) continue;
    const Segment s = blend(coord(p.from), coord(p.to));
    if (!(s.entry.alpha > 0.0f)) continue;
    const double w = trans * corrected_opacity(s.entry.alpha, p.fraction, 1.0);
    c += w * glm::dvec3(s.entry.r, s.entry.g, s.entry.b);
    at += w * (p.start + s.at * p.fraction);
    trans -= w;
  }
  const double alpha = 1.0 - trans;
  if (!(alpha > 0.0)) return {{0.0f, 0.0f, 0.0f, 0.0f}, 0.0f};
  return {{static_cast<float>(c.r / alpha), static_cast<float>(c.g / alpha), static_cast<float>(c.b / alpha),
           static_cast<float>(alpha)},
          static_cast<float>(at / alpha)};
}

bool PreintegrationTable::transparent(float lo, float hi) const {
  // segment_beyond() reads the nodes of clamped coordinates.
  auto coord = [&](float v) {
    const float c = v * scale_ + bias_;
    return c > 0.0f ? (c < kLastNode ? c : kLastNode) : 0.0f;
  };
  return clear(coord(lo), coord(hi));
}

std::shared_ptr<const PreintegrationTable> shared_preintegration_table(const TransferFunction& tf, double step_mm) {
  // A few recent tables: a job renders all its frames with one (tf, step),
  // a benchmark sweeps a handful of steps.
  constexpr std::size_t kKept = 4;
  static std::mutex mu;
  static std::list<std::pair<std::string, std::shared_ptr<const PreintegrationTable>>> recent;
  std::string key = to_json(tf).dump() + '@' + std::to_string(std::bit_cast<std::uint64_t>(step_mm));
  std::lock_guard lock(mu);
  for (auto it = recent.begin(); it != recent.end(); ++it)
    if (it->first == key) {
      recent.splice(recent.begin(), recent, it);
      return it->second;
    }
  recent.emplace_front(std::move(key), std::make_shared<const PreintegrationTable>(tf, step_mm));
  if (recent.size() > kKept) recent.pop_back();
  return recent.front().second;
}

}  // namespace vrc
