// A sample's value and gradient from its cell's eight voxels (faster cells for 16-bit types), cached by cell.
// Part of the ray loop (ray_caster.cpp), not a header of its own: the loop
// includes it inside its CPU variant's namespace, after the standard headers
// and the VRC_* macros, once in each build (ray_loop.h).
#pragma once

inline float lerp(float a, float b, float t) { return a + t * (b - a); }

// Trilinear blend of the 8 values around a cell, x first, then y, then z.
inline float trilinear(const float v[8], float fx, float fy, float fz) {
  const float x00 = lerp(v[0], v[1], fx), x10 = lerp(v[2], v[3], fx);
  const float x01 = lerp(v[4], v[5], fx), x11 = lerp(v[6], v[7], fx);
  return lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz);
}

// The central differences at a cell's 8 corners: for each axis, v(corner +
// 1) - v(corner - 1), in stored units per voxel, in the corners' order. The
// corner values v are those the sample read; only the 24 voxels one beyond
// the cell on each side are added, each read once (instead of reading 16 per
// axis). Their trilinear blend is the sample's gradient.
template <class T>
VRC_HOT void differences(const T* q, std::int64_t sx, std::int64_t sxy, const float v[8], float d[3][8]) {
  auto at = [q](std::int64_t i) { return static_cast<float>(q[i]); };
  // x: corner (0, j, k) takes v(1, j, k) - v(-1, j, k); corner (1, j, k) takes v(2, j, k) - v(0, j, k).
#pragma GCC unroll 4
  for (int jk = 0; jk < 4; ++jk) {
    const std::int64_t o = (jk & 1) * sx + (jk >> 1) * sxy;
    d[0][2 * jk] = v[2 * jk + 1] - at(o - 1);
    d[0][2 * jk + 1] = at(o + 2) - v[2 * jk];
  }
  // y: corner (i, 0, k) takes v(i, 1, k) - v(i, -1, k); corner (i, 1, k) takes v(i, 2, k) - v(i, 0, k).
#pragma GCC unroll 4
  for (int ik = 0; ik < 4; ++ik) {
    const int i = ik & 1, k = ik >> 1;
    const std::int64_t o = i + k * sxy;
    d[1][4 * k + i] = v[4 * k + 2 + i] - at(o - sx);
    d[1][4 * k + 2 + i] = at(o + 2 * sx) - v[4 * k + i];
  }
  // z: corner (i, j, 0) takes v(i, j, 1) - v(i, j, -1); corner (i, j, 1) takes v(i, j, 2) - v(i, j, 0).
#pragma GCC unroll 4
  for (int ij = 0; ij < 4; ++ij) {
    const std::int64_t o = (ij & 1) + (ij >> 1) * sx;
    d[2][ij] = v[4 + ij] - at(o - sxy);
    d[2][4 + ij] = at(o + 2 * sxy) - v[ij];
  }
}

// The 8 voxels of a cell (q points at its corner (0, 0, 0)) as floats, in
// the order corner i + 2 j + 4 k, and their trilinear blend; the gradient
// from the cell's differences().
template <class T>
struct Cell {
  float v[8];
  struct Differences {
    float d[3][8];
  };
  Cell() = default;
  Cell(const T* q, std::int64_t sx, std::int64_t sxy) {
    const T* r[4] = {q, q + sx, q + sxy, q + sxy + sx};
    for (int jk = 0; jk < 4; ++jk) {
      v[2 * jk] = static_cast<float>(r[jk][0]);
      v[2 * jk + 1] = static_cast<float>(r[jk][1]);
    }
  }
  float blend(float fx, float fy, float fz) const { return trilinear(v, fx, fy, fz); }
  void differences(const T* q, std::int64_t sx, std::int64_t sxy, Differences& out) const {
    VRC_RAY_NAMESPACE::differences(q, sx, sxy, v, out.d);
  }
  static void gradient(const Differences& g, float fx, float fy, float fz, float out[3]) {
    for (int a = 0; a < 3; ++a) out[a] = trilinear(g.d[a], fx, fy, fz);
  }
};

#if VRC_SSE2
// 16-bit voxels, four lerps at a time. lerp is a + t (b - a) lane by lane
// exactly as in trilinear(), and the int-to-float conversions are exact, so
// the result is the same float to the bit.
template <class T>
struct Cell16 {
  __m128 a, b;  // corners (0, j, k) and (1, j, k) for jk = 00, 10, 01, 11

  Cell16() = default;

  static __m128i pair(const T* p) {
    std::int32_t x;
    std::memcpy(&x, p, sizeof x);
    return _mm_cvtsi32_si128(x);
  }
  VRC_HOT Cell16(const T* q, std::int64_t sx, std::int64_t sxy) {
    const __m128i all = _mm_unpacklo_epi64(_mm_unpacklo_epi32(pair(q), pair(q + sx)),
                                           _mm_unpacklo_epi32(pair(q + sxy), pair(q + sxy + sx)));
    __m128i lo, hi;  // the even (x = 0) and odd (x = 1) 16-bit lanes, widened to 32 bits
    if constexpr (std::is_signed_v<T>) {
      lo = _mm_srai_epi32(_mm_slli_epi32(all, 16), 16);
      hi = _mm_srai_epi32(all, 16);
    } else {
      lo = _mm_and_si128(all, _mm_set1_epi32(0xffff));
      hi = _mm_srli_epi32(all, 16);
    }
    a = _mm_cvtepi32_ps(lo);
    b = _mm_cvtepi32_ps(hi);
  }
  VRC_HOT float blend(float fx, float fy, float fz) const {
    const __m128 x = _mm_add_ps(a, _mm_mul_ps(_mm_set1_ps(fx), _mm_sub_ps(b, a)));  // x00 x10 x01 x11
    const __m128 y0 = _mm_shuffle_ps(x, x, _MM_SHUFFLE(2, 0, 2, 0));                // x00 x01
    const __m128 y1 = _mm_shuffle_ps(x, x, _MM_SHUFFLE(3, 1, 3, 1));                // x10 x11
    const __m128 y = _mm_add_ps(y0, _mm_mul_ps(_mm_set1_ps(fy), _mm_sub_ps(y1, y0)));
    return lerp(_mm_cvtss_f32(y), _mm_cvtss_f32(_mm_shuffle_ps(y, y, 1)), fz);
  }
  // Four 16-bit pairs (p[0], p[1]) at the given offsets from q, widened: the
  // first elements in `first`, the second in `second`.
  static void pairs(const T* q, std::int64_t o0, std::int64_t o1, std::int64_t o2, std::int64_t o3, __m128& first,
                    __m128& second) {
    const __m128i all = _mm_unpacklo_epi64(_mm_unpacklo_epi32(pair(q + o0), pair(q + o1)),
                                           _mm_unpacklo_epi32(pair(q + o2), pair(q + o3)));
    if constexpr (std::is_signed_v<T>) {
      first = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_slli_epi32(all, 16), 16));
      second = _mm_cvtepi32_ps(_mm_srai_epi32(all, 16));
    } else {
      first = _mm_cvtepi32_ps(_mm_and_si128(all, _mm_set1_epi32(0xffff)));
      second = _mm_cvtepi32_ps(_mm_srli_epi32(all, 16));
    }
  }
  static __m128 lerp4(__m128 a, __m128 b, __m128 t) { return _mm_add_ps(a, _mm_mul_ps(t, _mm_sub_ps(b, a))); }

  // The scalar differences() and gradient() with the lanes of four of their
  // lerps in one register: every lane computes the same float from the same
  // voxels as the scalar code. Lanes run over the corners' (j, k) = 00, 10,
  // 01, 11 as in a and b; the A members hold the differences at the x = 0
  // corners and the B members at the x = 1 corners.
  struct Differences {
    __m128 ax, bx, ay, by, az, bz;
  };
  VRC_HOT void differences(const T* q, std::int64_t sx, std::int64_t sxy, Differences& g) const {
    __m128 lo, hi;
    // x: A = v(1, j, k) - v(-1, j, k), B = v(2, j, k) - v(0, j, k).
    __m128 m1, p2, unused;
    pairs(q, -1, sx - 1, sxy - 1, sxy + sx - 1, m1, unused);  // v(-1, j, k)
    pairs(q, 1, sx + 1, sxy + 1, sxy + sx + 1, unused, p2);   // v(2, j, k)
    g.ax = _mm_sub_ps(b, m1);
    g.bx = _mm_sub_ps(p2, a);
    // y: for j = 0, v(i, 1, k) - v(i, -1, k); for j = 1, v(i, 2, k) - v(i, 0, k). The pairs
    // give e(i) = v(i, -1, 0), v(i, 2, 0), v(i, -1, 1), v(i, 2, 1).
    pairs(q, -sx, 2 * sx, sxy - sx, sxy + 2 * sx, lo, hi);
    auto ydiff = [](__m128 c, __m128 e) {
      const __m128 l = _mm_unpacklo_ps(c, e), h = _mm_unpackhi_ps(c, e);  // c0 e0 c1 e1, c2 e2 c3 e3
      return _mm_sub_ps(_mm_shuffle_ps(l, h, _MM_SHUFFLE(3, 2, 3, 2)),    // c1 e1 c3 e3
                        _mm_shuffle_ps(l, h, _MM_SHUFFLE(0, 1, 0, 1)));   // e0 c0 e2 c2
    };
    g.ay = ydiff(a, lo);
    g.by = ydiff(b, hi);
    // z: for k = 0, v(i, j, 1) - v(i, j, -1); for k = 1, v(i, j, 2) - v(i, j, 0). The pairs
    // give f(i) = v(i, 0, -1), v(i, 1, -1), v(i, 0, 2), v(i, 1, 2).
    pairs(q, -sxy, sx - sxy, 2 * sxy, 2 * sxy + sx, lo, hi);
    auto zdiff = [](__m128 c, __m128 f) {
      return _mm_sub_ps(_mm_shuffle_ps(c, f, _MM_SHUFFLE(3, 2, 3, 2)),  // c2 c3 f2 f3
                        _mm_movelh_ps(f, c));                           // f0 f1 c0 c1
    };
    g.az = zdiff(a, lo);
    g.bz = zdiff(b, hi);
  }
  VRC_HOT static void gradient(const Differences& g, float fx, float fy, float fz, float out[3]) {
    // trilinear(): x, then y (pairs 00-10 and 01-11), then z.
    const __m128 tx = _mm_set1_ps(fx), ty = _mm_set1_ps(fy), tz = _mm_set1_ps(fz);
    const __m128 xx = lerp4(g.ax, g.bx, tx), xy = lerp4(g.ay, g.by, tx), xz = lerp4(g.az, g.bz, tx);
    const __m128 yxy = lerp4(_mm_shuffle_ps(xx, xy, _MM_SHUFFLE(2, 0, 2, 0)),  // x axis lo hi, y axis lo hi
                             _mm_shuffle_ps(xx, xy, _MM_SHUFFLE(3, 1, 3, 1)), ty);
    const __m128 yz =
        lerp4(_mm_shuffle_ps(xz, xz, _MM_SHUFFLE(2, 0, 2, 0)), _mm_shuffle_ps(xz, xz, _MM_SHUFFLE(3, 1, 3, 1)), ty);
    const __m128 r = lerp4(_mm_shuffle_ps(yxy, yz, _MM_SHUFFLE(0, 0, 2, 0)),  // lo of x, y, z
                           _mm_shuffle_ps(yxy, yz, _MM_SHUFFLE(1, 1, 3, 1)), tz);
    alignas(16) float v[4];
    _mm_store_ps(v, r);
    out[0] = v[0];
    out[1] = v[1];
    out[2] = v[2];
  }
};
template <>
struct Cell<std::int16_t> : Cell16<std::int16_t> {
  using Cell16::Cell16;
};
template <>
struct Cell<std::uint16_t> : Cell16<std::uint16_t> {
  using Cell16::Cell16;
};
#endif

// The cell the last sample read, with what came from its voxels: a step is
// about half a voxel, so consecutive samples often share a cell, and then
// all that is read or derived from its voxels is the same. For one march()
// call (the bricks it reads stay put, so a cell is known by its address).
template <class T>
struct CellCache {
  const T* q = nullptr;  // the cell's corner (0, 0, 0); null: none yet
  bool have_differences = false;
  Cell<T> cell{};  // (zeroed only so that GCC sees them set before use)
  typename Cell<T>::Differences g{};

  VRC_HOT const Cell<T>& at(const T* p, std::int64_t sx, std::int64_t sxy) {
    if (p != q) {
      cell = Cell<T>(p, sx, sxy);
      q = p;
      have_differences = false;
    }
    return cell;
  }
  // The gradient in the cell at() last gave.
  VRC_HOT void gradient(std::int64_t sx, std::int64_t sxy, float fx, float fy, float fz, float out[3]) {
    if (!have_differences) {
      cell.differences(q, sx, sxy, g);
      have_differences = true;
    }
    Cell<T>::gradient(g, fx, fy, fz, out);
  }
};
