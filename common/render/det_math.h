// Transcendental functions built from + - * / and sqrt only.
//
// libm's exp/log/pow/sin pick different code paths per CPU (glibc switches to
// FMA variants at run time), so two slaves on different machines could round
// a table entry differently and break invariant 1 (byte-identical images).
// IEEE-754 makes + - * / sqrt exact-rounded everywhere, and the build forbids
// contraction, so these give the same bits on every machine. They run only
// when tables and cameras are set up, never per sample.
#pragma once

#include <cmath>
#include <limits>

namespace vrc::det {

inline constexpr double kLn2Hi = 6.93147180369123816490e-01;
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;
inline constexpr double kPi = 3.14159265358979323846;

// e^x: x = k ln2 + r with |r| <= ln2/2, then a Taylor polynomial of r.
inline double exp(double x) {
  if (std::isnan(x)) return x;
  if (x > 709.0) return std::numeric_limits<double>::infinity();
  if (x < -745.0) return 0.0;
  const double k = std::floor(x / (kLn2Hi + kLn2Lo) + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  const double inv_fact[] = {1.0 / 479001600.0,
                             1.0 / 39916800.0,
                             1.0 / 3628800.0,
                             1.0 / 362880.0,
                             1.0 / 40320.0,
                             1.0 / 5040.0,
                             1.0 / 720.0,
                             1.0 / 120.0,
                             1.0 / 24.0,
                             1.0 / 6.0,
                             0.5,
                             1.0,
                             1.0};
  for (double c : inv_fact) p = p * r + c;
  return std::ldexp(p, static_cast<int>(k));
}

// ln x for x > 0: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(s).
inline double log(double x) {
  if (std::isnan(x) || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752440) {
    m *= 2.0;
    e -= 1;
  }
  const double s = (m - 1.0) / (m + 1.0), s2 = s * s;
  double series = 1.0 / 23.0;
  for (int n = 21; n >= 1; n -= 2) series = series * s2 + 1.0 / n;
  return e * kLn2Hi + (e * kLn2Lo + 2.0 * s * series);
}

// ln(1+x), accurate for tiny x (Goldberg's correction).
inline double log1p(double x) {
  const double u = 1.0 + x;
  if (u == 1.0) return x;
  return log(u) * x / (u - 1.0);
}

// e^x - 1, accurate for tiny x (Kahan's correction).
inline double expm1(double x) {
  if (x < -40.0) return -1.0;
  const double u = exp(x);
  if (u == 1.0) return x;
  const double um1 = u - 1.0;
  if (um1 == -1.0) return -1.0;
  return um1 * x / log(u);
}

// a^b for a >= 0.
inline double pow(double a, double b) {
  if (b == 0.0) return 1.0;
  if (a == 0.0) return b > 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return exp(b * log(a));
}

// sin and cos of x (radians), reduced to |r| <= pi/4 around a multiple of pi/2.
inline void sincos(double x, double& s, double& c) {
  constexpr double kHalfPiHi = 1.57079632673412561417e+00;
  constexpr double kHalfPiLo = 6.07710050650619224932e-11;
  const double k = std::floor(x / (kHalfPiHi + kHalfPiLo) + 0.5);
  const double r = (x - k * kHalfPiHi) - k * kHalfPiLo, r2 = r * r;
  double ps = 0.0, pc = 0.0;  // Taylor series to r^17 / r^18
  double term_s = r, term_c = 1.0;
  for (int n = 1; n <= 17; n += 2) {
    ps += term_s;
    pc += term_c;
    term_s = -term_s * r2 / ((n + 1.0) * (n + 2.0));
    term_c = -term_c * r2 / ((n) * (n + 1.0));
  }
  const long q = static_cast<long>(std::fmod(k, 4.0) + 4.0) % 4;
  switch (q) {
    case 0:
      s = ps;
      c = pc;
      break;
    case 1:
      s = pc;
      c = -ps;
      break;
    case 2:
      s = -ps;
      c = -pc;
      break;
    default:
      s = -pc;
      c = ps;
      break;
  }
}

inline double tan(double x) {
  double s, c;
  sincos(x, s, c);
  return s / c;
}

inline double radians(double deg) { return deg * (kPi / 180.0); }

}  // namespace vrc::det
