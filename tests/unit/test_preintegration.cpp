// The pre-integration table against a direct integration of the segment it
// stands for, and its transparency test against the segments themselves.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "common/render/preintegration.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {

// The segment of length ds from value f to value b, integrated directly in
// many tiny steps of the transfer function itself: opacity, mean colour and
// where it comes from.
PreintegrationTable::Segment direct_segment(const TransferFunction& tf, double f, double b, double ds) {
  constexpr int kSteps = 20000;
  double trans = 1.0, at = 0.0;
  glm::dvec3 c(0.0);
  for (int i = 0; i < kSteps; ++i) {
    const double t = (i + 0.5) / kSteps, v = f + (b - f) * t;
    const double w = trans * corrected_opacity(tf.opacity_at(v), ds / kSteps, tf.unit_length);
    c += w * tf.color_at(v);
    at += w * t;
    trans -= w;
  }
  const double alpha = 1.0 - trans;
  if (alpha <= 0.0) return {{0, 0, 0, 0}, 0};
  return {{static_cast<float>(c.r / alpha), static_cast<float>(c.g / alpha), static_cast<float>(c.b / alpha),
           static_cast<float>(alpha)},
          static_cast<float>(at / alpha)};
}

}  // namespace

TEST_CASE("a constant transfer function: every segment has the step's corrected opacity and the colour") {
  const TransferFunction tf = test::constant_tf({0.3, 0.6, 0.9}, 0.2, 2.0);
  const PreintegrationTable t(tf, 0.7);
  const double want = corrected_opacity(0.2, 0.7, 2.0);
  for (const auto& [f, b] : {std::pair{0.0f, 0.0f}, {-5e5f, 5e5f}, {12.5f, -300.25f}, {-2e6f, 3e6f}, {7e5f, 7e5f}}) {
    const auto e = t.segment(f, b).entry;
    CAPTURE(f);
    CAPTURE(b);
    CHECK(e.alpha == doctest::Approx(want).epsilon(1e-6));
    CHECK(e.r == doctest::Approx(0.3).epsilon(1e-5));
    CHECK(e.g == doctest::Approx(0.6).epsilon(1e-5));
    CHECK(e.b == doctest::Approx(0.9).epsilon(1e-5));
  }
}

TEST_CASE("segments through a stiff transfer function match a direct integration of the ramp") {
  const TransferFunction tf = test::stiff_tf();
  for (double ds : {0.25, 1.0, 3.0}) {
    const PreintegrationTable t(tf, ds);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> value(-20.0f, 80.0f);  // also beyond the domain [0, 60]
    double worst_alpha = 0.0, worst_color = 0.0, worst_at = 0.0;
    for (int i = 0; i < 300; ++i) {
      const float f = value(rng), b = i % 10 == 0 ? f : value(rng);
      const auto got = t.segment(f, b), want = direct_segment(tf, f, b, ds);
      const auto &g = got.entry, &w = want.entry;
      worst_alpha = std::max(worst_alpha, static_cast<double>(std::abs(g.alpha - w.alpha)));
      if (w.alpha > 0.05f) {
        for (const auto& [x, y] : {std::pair{g.r, w.r}, {g.g, w.g}, {g.b, w.b}})
          worst_color = std::max(worst_color, static_cast<double>(std::abs(x - y)));
        worst_at = std::max(worst_at, static_cast<double>(std::abs(got.at - want.at)));
      }
    }
    CAPTURE(ds);
    MESSAGE("step " << ds << ": worst errors: opacity " << worst_alpha << ", colour " << worst_color
                    << ", where along the step " << worst_at);
    CHECK(worst_alpha < 0.005);
    CHECK(worst_color < 0.01);
    CHECK(worst_at < 0.02);
  }
  const PreintegrationTable t(tf, 1.0);
  // Crossing the whole peak: a point sample at either end sees nothing, the segment does, half-way along.
  const auto peak = t.segment(15.0f, 25.0f);
  CHECK(peak.entry.alpha > 0.01f);
  CHECK(peak.entry.alpha == doctest::Approx(direct_segment(tf, 15, 25, 1.0).entry.alpha).epsilon(0.02));
  CHECK(peak.at == doctest::Approx(0.5).epsilon(0.02));
  // Into the opaque step: all of the colour comes from where the ramp crosses 40.
  CHECK(t.segment(30.0f, 50.0f).entry.alpha == doctest::Approx(1.0));
  CHECK(t.segment(30.0f, 50.0f).at == doctest::Approx(0.5).epsilon(0.03));
  CHECK(t.segment(50.0f, 35.0f).at < 0.02f);
  // Air before the peak: a ramp from -1000 spends most of its length below the domain, where opacity is 0.
  const auto air = t.segment(-1000.0f, 30.0f), want = direct_segment(tf, -1000, 30, 1.0);
  CHECK(air.entry.alpha == doctest::Approx(want.entry.alpha).epsilon(0.02));
  CHECK(air.at == doctest::Approx(want.at).epsilon(0.01));
  CHECK(air.entry.alpha < 0.1f * t.segment(0.0f, 30.0f).entry.alpha);
}

TEST_CASE("transparent() holds exactly: where it says so, every segment is zero, and it says so nowhere else") {
  const TransferFunction tf = test::stiff_tf();
  const PreintegrationTable t(tf, 1.0);
  std::mt19937 rng(5);
  for (const auto& [lo, hi, clear] : {std::tuple{-100.0f, 19.4f, true},
                                      {20.6f, 39.4f, true},
                                      {-5.0f, 19.6f, false},
                                      {19.9f, 20.1f, false},
                                      {30.0f, 45.0f, false},
                                      {61.0f, 900.0f, false}}) {
    CAPTURE(lo);
    CAPTURE(hi);
    CHECK(t.transparent(lo, hi) == clear);
    if (!clear) continue;
    std::uniform_real_distribution<float> v(lo, hi);
    for (int i = 0; i < 2000; ++i) CHECK(t.segment(v(rng), v(rng)).entry.alpha == 0.0f);
    CHECK(t.segment(lo, hi).entry.alpha == 0.0f);
    CHECK(t.segment(hi, lo).entry.alpha == 0.0f);
  }
}

TEST_CASE("the table is built once per transfer function and step") {
  const TransferFunction tf = test::stiff_tf();
  const auto a = shared_preintegration_table(tf, 0.5), b = shared_preintegration_table(tf, 0.5);
  CHECK(a.get() == b.get());
  CHECK(shared_preintegration_table(tf, 0.25).get() != a.get());
  TransferFunction other = tf;
  other.opacity.back().alpha = 0.5;
  CHECK(shared_preintegration_table(other, 0.5).get() != a.get());
}
