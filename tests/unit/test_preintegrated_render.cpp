// The stiff case pre-integration is for: a transfer function with a step
// from 0 to 1 within one unit and a peak one unit wide, on a smooth synthetic
// volume, against the converged double-precision reference.
#include <doctest/doctest.h>

#include <cmath>

#include "common/render/reference_render.h"
#include "image_error.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {

// Nested shells: the value falls from 240 at the centre by about 15 per
// voxel (a soft-tissue edge in CT), with a gentle wobble.
Volume shells() {
  return function_volume({32, 32, 32}, {1.0, 1.0, 1.0}, ScalarType::Float32, [](auto i, auto j, auto k) {
    const double x = i - 15.5, y = j - 15.5, z = (k - 15.5) * 1.2;
    return 240.0 - 15.0 * std::sqrt(x * x + y * y + z * z) + 6.0 * std::sin(0.4 * i) * std::cos(0.3 * j);
  });
}

}  // namespace

// Early termination is off in every render: the test is about sampling.
// (On a gentle volume, 4 units per voxel, point sampling at 1/8 voxel is not
// stiff yet and wins unshaded: pre-integration takes the value between two
// samples as linear and so misses thin grazing hits at the silhouettes.)
TEST_CASE("stiff transfer function: pre-integration at 1 voxel errs no more than point sampling at 1/8 voxel") {
  Volume v = shells();
  const BrickedVolume vol = make_bricks(Volume(v), 8);
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  const Camera cam = orbit_camera(vol.meta, o, 1.0);
  const TransferFunction tf = test::stiff_tf(4.0);  // a peak one unit wide at 80, a step within one unit at 160
  for (bool shading : {true, false}) {
    auto setup = [&](double step, bool pre) {
      RenderSettings s;
      s.step_mm = step;
      s.preintegrate = pre;
      s.early_termination = 1.0;
      s.shading.enabled = shading;
      return FrameSetup(vol.meta, tf, s, cam, 48, 48);
    };
    const Image ref = reference_render(setup(1.0 / 32, false), v, 0);
    const double ref_error = cli::image_error(reference_render(setup(1.0 / 16, false), v, 0), ref).linear.rmse;
    auto error = [&](double step, bool pre) {
      return cli::image_error(render_image(setup(step, pre), vol.bricks, 0), ref).linear.rmse;
    };
    const double pre_1 = error(1.0, true), point_8 = error(1.0 / 8, false), point_1 = error(1.0, false);
    CAPTURE(shading);
    MESSAGE("shading " << shading << ": RMSE pre-integrated 1 voxel " << pre_1 << ", point-sampled 1/8 voxel "
                       << point_8 << ", point-sampled 1 voxel " << point_1 << "; reference at 1/16 against 1/32 "
                       << ref_error);
    CHECK(pre_1 <= point_8);
    CHECK(pre_1 < 0.25 * point_1);   // and far better than point sampling at its own step
    CHECK(ref_error < 0.1 * pre_1);  // the reference is converged well beyond what is compared
  }
}
