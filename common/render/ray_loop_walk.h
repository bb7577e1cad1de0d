// Where a ray's samples lie: the walk from its entry, sample by sample, and each sample's cell.
// Part of the ray loop (ray_caster.cpp), not a header of its own: the loop
// includes it inside its CPU variant's namespace, after the standard headers
// and the VRC_* macros, once in each build (ray_loop.h).
#pragma once

// floor() for the sample loop: std::floor is a library call on baseline x86-64.
inline std::int64_t floor_to_int(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return static_cast<double>(i) > x ? i - 1 : i;
}

// Where a sample lies: its index-space position p, its cell floor(p) clamped
// into the volume, and (on demand) the position's fraction within that cell.
struct Where {
  std::int64_t c[3];
#if VRC_SSE2
  __m128d pxy, cxy;  // x and y of p and of the cell, as doubles
  double pz, cz;
#else
  double p[3];
#endif

  // clamp(float(p - c), 0, 1) per axis.
  VRC_HOT void fractions(float& fx, float& fy, float& fz) const {
#if VRC_SSE2
    // std::clamp(v, 0, 1) is v < 0 ? 0 : (1 < v ? 1 : v): maxps(0, minps(1, v)), NaN and -0 included.
    const __m128 f = _mm_max_ps(_mm_setzero_ps(), _mm_min_ps(_mm_set1_ps(1.0f), _mm_cvtpd_ps(_mm_sub_pd(pxy, cxy))));
    fx = _mm_cvtss_f32(f);
    fy = _mm_cvtss_f32(_mm_shuffle_ps(f, f, 1));
    fz = std::clamp(static_cast<float>(pz - cz), 0.0f, 1.0f);
#else
    fx = std::clamp(static_cast<float>(p[0] - static_cast<double>(c[0])), 0.0f, 1.0f);
    fy = std::clamp(static_cast<float>(p[1] - static_cast<double>(c[1])), 0.0f, 1.0f);
    fz = std::clamp(static_cast<float>(p[2] - static_cast<double>(c[2])), 0.0f, 1.0f);
#endif
  }
#if VRC_SSE2
  // fractions() where p lies in the cell c: p - c is in [0, 1) and the clamp changes nothing.
  VRC_HOT void fractions_inside(float& fx, float& fy, float& fz) const {
    const __m128 f = _mm_cvtpd_ps(_mm_sub_pd(pxy, cxy));
    fx = _mm_cvtss_f32(f);
    fy = _mm_cvtss_f32(_mm_shuffle_ps(f, f, 1));
    fz = static_cast<float>(pz - cz);
  }
#endif
  // origin + p * spacing, in float: the sample's world position.
  void world(const glm::dvec3& origin, const glm::dvec3& spacing, float out[3]) const {
#if VRC_SSE2
    const __m128 w =
        _mm_cvtpd_ps(_mm_add_pd(_mm_set_pd(origin.y, origin.x), _mm_mul_pd(pxy, _mm_set_pd(spacing.y, spacing.x))));
    out[0] = _mm_cvtss_f32(w);
    out[1] = _mm_cvtss_f32(_mm_shuffle_ps(w, w, 1));
    out[2] = static_cast<float>(origin.z + pz * spacing.z);
#else
    for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(origin[a] + p[a] * spacing[a]);
#endif
  }
};

// A ray's samples: sample i sits at distance s(i) from the entry, at
// index-space position entry + s * dir, in cell floor(position) clamped into
// the volume. Every test of where a sample lies goes through here, so the
// sample loop and the skipped-block jump agree to the bit. Along the ray the
// cells move monotonically on every axis (each step of the arithmetic rounds
// monotonically), so the samples inside any box of cells are consecutive.
struct SampleWalk {
  double e[3], d[3];
  double step, s_last;
  double offset;  // sample i lies at (i + offset) step: 0.5, the middle of step i; 0, its front (pre-integration)
  std::uint64_t count;
  std::int64_t cmax[3];  // last cell per axis
#if VRC_SSE2
  __m128d exy, dxy, cmaxxy, cellsxy;
  double cellsz;
  bool narrow = true;  // every axis has fewer than 2^30 cells: the 32-bit conversions below are exact

  // The grid's part from the frame's constants, the ray's lanes from e and d.
  void init(const GridConsts& k) {
    for (int a = 0; a < 3; ++a) cmax[a] = k.cmax[a];
    narrow = k.narrow;
    exy = _mm_set_pd(e[1], e[0]);
    dxy = _mm_set_pd(d[1], d[0]);
    cmaxxy = _mm_loadu_pd(k.cmax_xy);
    cellsxy = _mm_loadu_pd(k.cells_xy);
    cellsz = k.cells_z;
  }
#else
  void init(const GridConsts& k) {
    for (int a = 0; a < 3; ++a) cmax[a] = k.cmax[a];
  }
#endif

  VRC_HOT double distance(std::uint64_t i) const {
    // i < count < 2^63: the signed conversion gives the same double as the unsigned one, in one instruction.
    return i + 1 == count ? s_last : (static_cast<double>(static_cast<std::int64_t>(i)) + offset) * step;
  }
  VRC_HOT Where locate(std::uint64_t i) const { return locate_at(distance(i)); }
  // Where the point at distance s lies.
  VRC_HOT Where locate_at(double s) const {
    Where w;
#if VRC_SSE2
    if (!narrow) [[unlikely]] {  // the scalar arithmetic, in the SSE2 layout
      double p[3];
      for (int a = 0; a < 3; ++a) {
        p[a] = e[a] + s * d[a];
        w.c[a] = std::clamp<std::int64_t>(floor_to_int(p[a]), 0, cmax[a]);
      }
      w.pxy = _mm_set_pd(p[1], p[0]);
      w.cxy = _mm_set_pd(static_cast<double>(w.c[1]), static_cast<double>(w.c[0]));
      w.pz = p[2];
      w.cz = static_cast<double>(w.c[2]);
      return w;
    }
    // x and y in one register. The axes have fewer than 2^30 cells and p
    // lies within the box [-0.5, N - 0.5], so the 32-bit truncation is exact;
    // floor and clamp then happen in double on integers, exactly.
    w.pxy = _mm_add_pd(exy, _mm_mul_pd(_mm_set1_pd(s), dxy));
    const __m128d t = _mm_cvtepi32_pd(_mm_cvttpd_epi32(w.pxy));
    const __m128d fl = _mm_sub_pd(t, _mm_and_pd(_mm_cmpgt_pd(t, w.pxy), _mm_set1_pd(1.0)));
    w.cxy = _mm_min_pd(_mm_max_pd(fl, _mm_setzero_pd()), cmaxxy);
    const __m128i ci = _mm_cvttpd_epi32(w.cxy);
    w.c[0] = _mm_cvtsi128_si32(ci);
    w.c[1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(ci, 1));
    w.pz = e[2] + s * d[2];
    w.c[2] = std::clamp<std::int64_t>(floor_to_int(w.pz), 0, cmax[2]);
    w.cz = static_cast<double>(w.c[2]);
#else
    for (int a = 0; a < 3; ++a) {
      w.p[a] = e[a] + s * d[a];
      w.c[a] = std::clamp<std::int64_t>(floor_to_int(w.p[a]), 0, cmax[a]);
    }
#endif
    return w;
  }
#if VRC_SSE2
  // locate() for a sample whose position needs no clamping (see unclamped()):
  // there p >= 0, so truncation is floor. Position and cell (c and, as
  // doubles, cxy and cz).
  VRC_HOT Where locate_inside(std::uint64_t i) const {
    const double s = distance(i);
    Where w;
    w.pxy = _mm_add_pd(exy, _mm_mul_pd(_mm_set1_pd(s), dxy));
    w.pz = e[2] + s * d[2];
    const __m128i ci = _mm_cvttpd_epi32(w.pxy);
    w.cxy = _mm_cvtepi32_pd(ci);
    w.c[0] = _mm_cvtsi128_si32(ci);
    w.c[1] = _mm_cvtsi128_si32(_mm_shuffle_epi32(ci, 1));
    w.c[2] = static_cast<std::int64_t>(w.pz);
    w.cz = static_cast<double>(w.c[2]);
    return w;
  }
  // 0 <= p < cells on every axis: floor(p) needs no clamping.
  VRC_HOT bool unclamped(const Where& w) const {
    const __m128d in = _mm_and_pd(_mm_cmpge_pd(w.pxy, _mm_setzero_pd()), _mm_cmplt_pd(w.pxy, cellsxy));
    return _mm_movemask_pd(in) == 3 && w.pz >= 0.0 && w.pz < cellsz;
  }
#endif
};
