#include <doctest/doctest.h>

#include <cmath>

#include "common/render/det_math.h"

TEST_CASE("deterministic exp, log, log1p, expm1, pow and sincos agree with libm") {
  for (double x = -30; x < 30; x += 0.173) CHECK(vrc::det::exp(x) == doctest::Approx(std::exp(x)).epsilon(1e-14));
  for (double x = 1e-8; x < 1e8; x *= 1.7) CHECK(vrc::det::log(x) == doctest::Approx(std::log(x)).epsilon(1e-14));
  for (double x = 1e-15; x < 0.9; x *= 3.1) {
    CHECK(vrc::det::log1p(-x) == doctest::Approx(std::log1p(-x)).epsilon(1e-14));
    CHECK(vrc::det::expm1(-x) == doctest::Approx(std::expm1(-x)).epsilon(1e-14));
  }
  CHECK(vrc::det::pow(2.0, 10.0) == doctest::Approx(1024.0).epsilon(1e-14));
  CHECK(vrc::det::pow(0.0, 3.0) == 0.0);
  for (double x = -20; x < 20; x += 0.31) {
    double s, c;
    vrc::det::sincos(x, s, c);
    CHECK(s == doctest::Approx(std::sin(x)).epsilon(1e-13));
    CHECK(c == doctest::Approx(std::cos(x)).epsilon(1e-13));
  }
  CHECK(vrc::det::tan(vrc::det::radians(45.0)) == doctest::Approx(1.0).epsilon(1e-15));
}
