// The ray loop: the marches that ray_march_for() picks from for advance_ray()
// of ray_caster.h, for one CPU variant. This file is compiled as it stands for
// baseline x86-64 and again by ray_caster_v3.cpp (VRC_RAY_V3) for x86-64-v3,
// in another namespace (ray_loop.h). The v3 build may use wider registers,
// but every lane does exactly the baseline's IEEE float operations in the
// same order, and FMA stays off, so both give the same bytes (cpu_variant.h).
#include "common/render/ray_caster.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <glm/geometric.hpp>

#include "common/render/ray_loop.h"

// The v3 build: VRC_TARGET marks the functions compiled for x86-64-v3: the
// loop's roots and whatever uses AVX intrinsics. Whatever they inline (the
// VRC_HOT helpers, the headers' inline functions) is compiled into them for
// x86-64-v3 too, while the headers' own out-of-line copies stay baseline
// code: the linker merges those with the baseline build's, so they must run
// on any CPU. (A `#pragma GCC target` region would not do: GCC compiles the
// templates instantiated at the end of the file for the target in force there.)
#if VRC_RAY_V3
#define VRC_TARGET [[gnu::target("avx2,bmi,bmi2,f16c,lzcnt,movbe,popcnt")]]
#define VRC_RAY_NAMESPACE cpu_x86_64_v3
#else
#define VRC_TARGET
#define VRC_RAY_NAMESPACE cpu_baseline
#endif

namespace vrc::VRC_RAY_NAMESPACE {

namespace {

#if defined(__SSE2__)
#define VRC_SSE2 1
#else
#define VRC_SSE2 0
#endif
// The per-sample helpers must be inlined into the sample loop (GCC leaves some
// out once the loop grows big).
#define VRC_HOT [[gnu::always_inline]] inline
#define VRC_HOT_LAMBDA __attribute__((always_inline))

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

// A brick's voxel strides, and the offset of a cell's corner (0, 0, 0) in its voxels.
struct BrickCells {
  std::int64_t sx = 0, sxy = 0, base = 0;
  bool fits32 = false;  // every offset fits an int32 (so that 32-bit lanes, wrapping as they may, end on it)
  BrickCells() = default;
  explicit BrickCells(const Brick& b)
      : sx(b.size[0]),
        sxy(b.size[0] * b.size[1]),
        base(-(b.origin[0] + sx * b.origin[1] + sxy * b.origin[2])),
        fits32(sxy * b.size[2] <= std::numeric_limits<std::int32_t>::max()) {}
  VRC_HOT std::int64_t of(const std::int64_t c[3]) const { return c[0] + sx * c[1] + sxy * c[2] + base; }
};

#if VRC_SSE2
#if VRC_RAY_V3
// first_unclear() for four samples, i to i + 3, none of them the last of the
// ray (which sits at s_last): the mask of the transparent ones. Each lane
// does locate_inside()'s double arithmetic and truncation; the offset, taken
// modulo 2^32, is exact since it fits 32 bits.
VRC_TARGET inline unsigned transparent4(const SampleWalk& walk, const BrickCells& cells, const std::uint64_t* clear,
                                        __m256d i) {
  const __m256d s = _mm256_mul_pd(_mm256_add_pd(i, _mm256_set1_pd(walk.offset)), _mm256_set1_pd(walk.step));
  __m128i c[3];  // (a lambda would not be compiled for the v3 target)
#pragma GCC unroll 3
  for (int a = 0; a < 3; ++a)
    c[a] = _mm256_cvttpd_epi32(_mm256_add_pd(_mm256_set1_pd(walk.e[a]), _mm256_mul_pd(s, _mm256_set1_pd(walk.d[a]))));
  const __m128i offset =
      _mm_add_epi32(_mm_add_epi32(c[0], _mm_mullo_epi32(_mm_set1_epi32(static_cast<std::int32_t>(cells.sx)), c[1])),
                    _mm_add_epi32(_mm_mullo_epi32(_mm_set1_epi32(static_cast<std::int32_t>(cells.sxy)), c[2]),
                                  _mm_set1_epi32(static_cast<std::int32_t>(cells.base))));
  const __m256i words = _mm256_i32gather_epi64(reinterpret_cast<const long long*>(clear), _mm_srli_epi32(offset, 6), 8);
  const __m256i bits = _mm256_srlv_epi64(words, _mm256_cvtepu32_epi64(_mm_and_si128(offset, _mm_set1_epi32(63))));
  return static_cast<unsigned>(_mm256_movemask_pd(_mm256_castsi256_pd(_mm256_slli_epi64(bits, 63))));
}
#endif

// The first sample from i on, before end, whose cell the brick's mask does
// not mark transparent; end if none. The samples must need no clamping (see
// SampleWalk::locate_inside()). Most samples of a visible block end here.
// Kept out of march() so that this loop's few values stay in registers:
// inlined there, they were spilled and reloaded every sample.
[[gnu::noinline]] VRC_TARGET std::uint64_t first_unclear(const SampleWalk& walk, const BrickCells& cells,
                                                         const std::uint64_t* clear, std::uint64_t i,
                                                         std::uint64_t end) {
  // Only the cell of each position is used: inlined, the rest of locate_inside() drops out.
  auto transparent = [&](std::uint64_t j)
                         VRC_HOT_LAMBDA { return cell_transparent(clear, cells.of(walk.locate_inside(j).c)); };
#if VRC_RAY_V3
  if (cells.fits32) {
    const std::uint64_t end4 = std::min(end, walk.count - 1);  // the samples at (i + offset) step
    // i < count < 2^63: converted through int64, as distance() does.
    __m256d di = _mm256_add_pd(_mm256_set1_pd(static_cast<double>(static_cast<std::int64_t>(i))),
                               _mm256_setr_pd(0.0, 1.0, 2.0, 3.0));
    for (; i + 4 <= end4; i += 4, di = _mm256_add_pd(di, _mm256_set1_pd(4.0))) {
      const unsigned clear4 = transparent4(walk, cells, clear, di);
      if (clear4 != 15) return i + static_cast<unsigned>(std::countr_one(clear4));
    }
  }
#endif
  while (i < end && transparent(i)) ++i;
  return i;
}
#endif

// The block a ray is in. Samples are clamped into the volume, so the first
// block on an axis covers everything below it and the last everything above
// it; for clamped cells, testing c against [b S, (b + 1) S) gives the same
// answer. Rays move to a neighbouring block nearly always, so for a block
// size that is not a power of two the cursor steps there instead of dividing.
struct BlockCursor {
  int size = 1;    // S
  int shift = -1;  // log2(S) if S is a power of two (cells are >= 0: c >> shift == c / S)
  int count[3]{};  // blocks per axis
  int bc[3]{-1, -1, -1};
  std::int64_t lo[3]{0, 0, 0};
  std::uint64_t width = 0;  // 0 until the first move, so that contains() is false

  explicit BlockCursor(const GridConsts& k) : size(k.block), shift(k.block_shift) {
    for (int a = 0; a < 3; ++a) count[a] = k.blocks[a];
  }
  VRC_HOT bool contains(const std::int64_t c[3]) const {
    return (static_cast<std::uint64_t>(c[0] - lo[0]) < width) & (static_cast<std::uint64_t>(c[1] - lo[1]) < width) &
           (static_cast<std::uint64_t>(c[2] - lo[2]) < width);
  }
  std::uint32_t id() const { return bid; }
  // No face of the block is a face of the volume, so its cells need no clamping.
  bool interior() const {
    return bc[0] > 0 && bc[0] < count[0] - 1 && bc[1] > 0 && bc[1] < count[1] - 1 && bc[2] > 0 && bc[2] < count[2] - 1;
  }
  // The block the ray is expected to enter next (see march()): the
  // neighbour across one face, or this block itself if there is none.
  int gbc[3]{};
  std::int64_t glo[3]{};
  std::uint32_t bid = 0, gbid = 0;  // id() of the block and of the guess
  VRC_HOT bool guess_contains(const std::int64_t c[3]) const {
    return (static_cast<std::uint64_t>(c[0] - glo[0]) < width) & (static_cast<std::uint64_t>(c[1] - glo[1]) < width) &
           (static_cast<std::uint64_t>(c[2] - glo[2]) < width);
  }
  VRC_HOT void take_guess() {
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      bc[a] = gbc[a];
      lo[a] = glo[a];
    }
    bid = gbid;
  }
  // Moves to the block holding cell c (which lies inside the volume).
  VRC_HOT void move_to(const std::int64_t c[3]) {
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      int b = bc[a];
      if (shift >= 0) {
        b = static_cast<int>(c[a] >> shift);
      } else if (b < 0) {
        b = static_cast<int>(c[a] / size);
      } else {
        while (c[a] < std::int64_t{b} * size) --b;
        while (c[a] >= std::int64_t{b + 1} * size) ++b;
      }
      bc[a] = b;
      lo[a] = std::int64_t{b} * size;
    }
    bid = static_cast<std::uint32_t>(bc[0] + count[0] * (bc[1] + count[1] * bc[2]));
    width = static_cast<std::uint64_t>(size);
  }
};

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

struct SampleColor {
  float r, g, b;
};

// Blinn-Phong with a two-sided normal; no diffuse or specular where the
// gradient vanishes. This is the reference, one sample at a time.
//
// A light at the eye of a perspective camera (the default) lies on every
// ray, behind its samples: the light and half-way vectors are the view
// vector itself, exactly, so they need no per-sample arithmetic (nor the
// sample's position). The normal's dot products divide by its length once
// instead of normalising it first.
struct Shader : ShadeConsts {  // the frame's constants, and the ray's view vector
  glm::vec3 view;
  const float* spec;

  Shader(const FrameSetup& f, const glm::vec3& v) : ShadeConsts(f.shade), view(v), spec(f.specular_table.data()) {}

  SampleColor operator()(const glm::vec3& color, const glm::vec3& grad, const glm::vec3& world_pos) const {
    const float g2 = glm::dot(grad, grad);
    float diffuse = 0.0f, specular = 0.0f;
    if (g2 > 1e-30f) {
      const float length = std::sqrt(g2);
      glm::vec3 l = view, h = view;
      if (!headlight) {
        l = light - world_pos;
        const float l2 = glm::dot(l, l);
        l = l2 > 0.0f ? l / std::sqrt(l2) : view;
        h = l + view;
        const float h2 = glm::dot(h, h);
        h = h2 > 0.0f ? h / std::sqrt(h2) : l;
      }
      diffuse = std::abs(glm::dot(grad, l)) / length;
      const float nh = std::min(1.0f, std::abs(glm::dot(grad, h)) / length) * static_cast<float>(spec_last);
      // nh is in [0, spec_last]: the signed conversion truncates as the unsigned one would.
      const auto i = std::min(static_cast<std::int64_t>(nh), spec_last - 1);
      specular = lerp(spec[i], spec[i + 1], nh - static_cast<float>(i));
    }
    const float k = ka + kd * diffuse, s = ks * specular;
    return {std::min(1.0f, (color.r * k + s) * lc.r), std::min(1.0f, (color.g * k + s) * lc.g),
            std::min(1.0f, (color.b * k + s) * lc.b)};
  }
};

// Visible samples whose colour is still to be shaded. Shading does not feed
// the opacity, so the sample loop only queues a sample's classified colour,
// gradient, world position and weight; the queue is shaded a batch at a time
// and added to the ray's colour in sample order, so the sums are the same.
// With SSE2 a batch is shaded four samples to a register, one sample per lane,
// each lane doing exactly the reference's float operations (the branches
// become selects; lanes that took the other branch are discarded), which
// turns the long chain of square roots and divisions of one sample into one
// chain for four.
struct ShadeQueue {
  static constexpr int kSize = 8;
  // Zeroed once: a short last batch leaves lanes past n that are shaded and
  // dropped, which then hold a zero or an earlier sample, never garbage.
  alignas(16) float r[kSize]{}, g[kSize]{}, b[kSize]{};     // classified colour
  alignas(16) float gx[kSize]{}, gy[kSize]{}, gz[kSize]{};  // gradient (of either sign: see march())
  alignas(16) float wx[kSize]{}, wy[kSize]{}, wz[kSize]{};  // world position
  double wt[kSize];                                         // transmittance * alpha
  int n = 0;

  // world: the sample's position, or null for a light at the eye, which never reads it.
  void push(const ClassificationTable::Entry& e, const float grad[3], const float* world, double weight) {
    r[n] = e.r;
    g[n] = e.g;
    b[n] = e.b;
    gx[n] = grad[0];
    gy[n] = grad[1];
    gz[n] = grad[2];
    if (world) {
      wx[n] = world[0];
      wy[n] = world[1];
      wz[n] = world[2];
    }
    wt[n] = weight;
    ++n;
  }

  // Shades the queue and adds it to the accumulators, in order.
  VRC_TARGET void flush(const Shader& sh, double& acc_r, double& acc_g, double& acc_b) {
#if VRC_SSE2
    alignas(16) float cr[kSize], cg[kSize], cb[kSize];
    for (int i = 0; i < n; i += 4) shade4(sh, i, cr + i, cg + i, cb + i);
    for (int i = 0; i < n; ++i) {
      acc_r += wt[i] * cr[i];
      acc_g += wt[i] * cg[i];
      acc_b += wt[i] * cb[i];
    }
#else
    for (int i = 0; i < n; ++i) {
      const SampleColor c = sh({r[i], g[i], b[i]}, {gx[i], gy[i], gz[i]}, {wx[i], wy[i], wz[i]});
      acc_r += wt[i] * c.r;
      acc_g += wt[i] * c.g;
      acc_b += wt[i] * c.b;
    }
#endif
    n = 0;
  }

#if VRC_SSE2
  static __m128 select(__m128 mask, __m128 a, __m128 b) {
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
  }
  // glm::dot's order: (x x' + y y') + z z'.
  static __m128 dot(__m128 ax, __m128 ay, __m128 az, __m128 bx, __m128 by, __m128 bz) {
    return _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, bx), _mm_mul_ps(ay, by)), _mm_mul_ps(az, bz));
  }
  // The reference's `v = |v|^2 > 0 ? v / |v| : fallback`, lane by lane.
  static void normalize_or(__m128& x, __m128& y, __m128& z, __m128 fx, __m128 fy, __m128 fz) {
    const __m128 v2 = dot(x, y, z, x, y, z);
    const __m128 ok = _mm_cmpgt_ps(v2, _mm_setzero_ps());
    const __m128 length = _mm_sqrt_ps(v2);
    x = select(ok, _mm_div_ps(x, length), fx);
    y = select(ok, _mm_div_ps(y, length), fy);
    z = select(ok, _mm_div_ps(z, length), fz);
  }
  // Shader::operator() for samples i .. i + 3, one per lane.
  VRC_TARGET void shade4(const Shader& sh, int i, float* out_r, float* out_g, float* out_b) const {
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 Gx = _mm_load_ps(gx + i), Gy = _mm_load_ps(gy + i), Gz = _mm_load_ps(gz + i);
    const __m128 g2 = dot(Gx, Gy, Gz, Gx, Gy, Gz);
    const __m128 lit = _mm_cmpgt_ps(g2, _mm_set1_ps(1e-30f));  // the reference's `if`
    const __m128 length = _mm_sqrt_ps(g2);
    const __m128 vx = _mm_set1_ps(sh.view.x), vy = _mm_set1_ps(sh.view.y), vz = _mm_set1_ps(sh.view.z);
    __m128 lx = vx, ly = vy, lz = vz, hx = vx, hy = vy, hz = vz;
    if (!sh.headlight) {
      lx = _mm_sub_ps(_mm_set1_ps(sh.light.x), _mm_load_ps(wx + i));
      ly = _mm_sub_ps(_mm_set1_ps(sh.light.y), _mm_load_ps(wy + i));
      lz = _mm_sub_ps(_mm_set1_ps(sh.light.z), _mm_load_ps(wz + i));
      normalize_or(lx, ly, lz, vx, vy, vz);
      hx = _mm_add_ps(lx, vx), hy = _mm_add_ps(ly, vy), hz = _mm_add_ps(lz, vz);
      normalize_or(hx, hy, hz, lx, ly, lz);
    }
    const __m128 nl = _mm_div_ps(_mm_and_ps(abs_mask, dot(Gx, Gy, Gz, lx, ly, lz)), length);
    // A light at the eye makes h = l, so |n.h| is |n.l|, to the bit.
    const __m128 nh_raw = sh.headlight ? nl : _mm_div_ps(_mm_and_ps(abs_mask, dot(Gx, Gy, Gz, hx, hy, hz)), length);
    const __m128 diffuse = _mm_and_ps(lit, nl);
    // std::min(1.0f, x) is x < 1 ? x : 1, which is what minps(x, 1) returns (NaN included).
    __m128 nh = _mm_mul_ps(_mm_min_ps(nh_raw, one), _mm_set1_ps(static_cast<float>(sh.spec_last)));
    nh = _mm_and_ps(lit, nh);  // unlit lanes (possibly NaN) index entry 0; their result is dropped
    alignas(16) std::int32_t idx[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(idx), _mm_cvttps_epi32(nh));
    alignas(16) float s0[4], s1[4];
    for (int k = 0; k < 4; ++k) {
      const std::int64_t j = std::clamp<std::int64_t>(idx[k], 0, sh.spec_last - 1);
      idx[k] = static_cast<std::int32_t>(j);
      s0[k] = sh.spec[j];
      s1[k] = sh.spec[j + 1];
    }
    const __m128 t = _mm_sub_ps(nh, _mm_cvtepi32_ps(_mm_load_si128(reinterpret_cast<const __m128i*>(idx))));
    const __m128 a = _mm_load_ps(s0);
    const __m128 specular = _mm_and_ps(lit, _mm_add_ps(a, _mm_mul_ps(t, _mm_sub_ps(_mm_load_ps(s1), a))));
    const __m128 k = _mm_add_ps(_mm_set1_ps(sh.ka), _mm_mul_ps(_mm_set1_ps(sh.kd), diffuse));
    const __m128 s = _mm_mul_ps(_mm_set1_ps(sh.ks), specular);
    auto channel = [&](const float* c, float lc) {
      return _mm_min_ps(_mm_mul_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(c + i), k), s), _mm_set1_ps(lc)), one);
    };
    _mm_store_ps(out_r, channel(r, sh.lc.r));
    _mm_store_ps(out_g, channel(g, sh.lc.g));
    _mm_store_ps(out_b, channel(b, sh.lc.b));
  }
#endif
};

// One mode a row of blend_modes.h, composite split by shading.
enum class Mode { Mip, MinIp, Average, Flat, Shaded };

// Pre: pre-integrated classification. The ray then samples the ends of its
// steps instead of their middles, one more sample than steps, and each
// sample but the first classifies the step from the previous sample to it
// (shaded with its own gradient). A sample after a skipped block has no
// previous one; FrameSetup::skippable makes that step transparent.
//
// Stored: integer voxels whose stored values are their physical values
// (scale 1, offset 0, as for most CTs), for the composite paths without
// pre-integration. A sample's value is then its blend, which saves two
// float operations on the chain from the voxels to the table's opacity and
// gives the same bits: x * 1 + 0 is x for every x but -0, and a blend of
// integers is never -0 (a + t (b - a) is -0 only for a = -0).
template <class T, Mode M, bool Pre, bool Stored = false>
VRC_TARGET RayStatus march(RayState& ray, const FrameSetup& f, const BrickSet& bricks, std::uint32_t budget,
                           BrickId* needed, std::vector<std::uint8_t>* used) {
  constexpr bool projection = M == Mode::Mip || M == Mode::MinIp || M == Mode::Average;
  static_assert(!(projection && Pre), "pre-integration is for composite blending");
  const VolumeMeta& m = f.meta;
  const ClassificationTable& table = f.table;
  const PreintegrationTable* pre = f.preintegration.get();
  const double ert = f.settings.early_termination;
  const double step = f.step_mm;
  const double last_ds = ray.last_ds;
  const bool last_short = last_ds < step;
  const float vscale = static_cast<float>(m.value_scale), voffset = static_cast<float>(m.value_offset);
  const glm::vec3 grad_scale = f.gradient_scale;
  const Shader shade(f, -glm::vec3(ray.world_dir));
  ShadeQueue queue;
  const std::uint64_t count = sample_count(ray, Pre);
  const std::uint64_t seen_end = std::min(count, ray.end);  // from here on all lie in skipped blocks (begin_kept_ray())
  SampleWalk walk;
  double inv_d[3];
  for (int a = 0; a < 3; ++a) {
    walk.e[a] = ray.entry[a];
    walk.d[a] = ray.dir[a];
    inv_d[a] = ray.inv_dir[a];
  }
  walk.step = step;
  walk.offset = sample_offset(Pre);
  walk.s_last = static_cast<double>(ray.count - 1) * step + (1.0 - walk.offset) * last_ds;
  walk.count = count;
  const GridConsts& grid = f.grid_consts;
  walk.init(grid);
  const double inv_step = f.box.inv_step;
  BlockCursor cur(grid);
  BrickId brick_id = kNoBrick;
  bool in_skipped = false;
  const T* vox = nullptr;
  const CellMasks* masks = projection ? nullptr : f.cells.get();
  const std::uint64_t* clear_cells = nullptr;  // the brick's transparent cells, if masks
  BrickCells cells;                            // the current brick's
  std::uint32_t spent = 0;                     // cost units this call
  // The hot state lives in locals for the loop and goes back into `ray` on the way out.
  std::uint64_t next = ray.next;
  std::uint32_t block = ray.block;
  bool block_skipped = ray.block_skipped;
  std::uint32_t blocks_skipped = 0;   // this call's
  std::uint64_t samples_skipped = 0;  // this call's
  double acc_r = ray.r, acc_g = ray.g, acc_b = ray.b, trans = ray.transmittance;
  float extreme = ray.extreme;
  double sum = ray.sum;
  // Pre: the previous sample (the step's front) and, shading, its gradient.
  float front = ray.front;
  bool front_ok = ray.front_ok;
  float front_grad[3] = {ray.front_grad[0], ray.front_grad[1], ray.front_grad[2]};
  bool front_grad_ok = ray.front_grad_ok;
  // The gradient at sample j, from the current brick.
  auto gradient_at = [&](std::uint64_t j, float out[3]) {
    const Where wj = walk.locate(j);
    const T* qj = vox + cells.of(wj.c);
    float fx, fy, fz;
    wj.fractions(fx, fy, fz);
    typename Cell<T>::Differences g;
    Cell<T>(qj, cells.sx, cells.sxy).differences(qj, cells.sx, cells.sxy, g);
    Cell<T>::gradient(g, fx, fy, fz, out);
  };
  // A step is shaded with its ends' gradients, and its front may lie in a
  // brick the ray is about to leave: its gradient is kept before that.
  auto keep_front_gradient = [&] {
    if constexpr (Pre && M == Mode::Shaded)
      if (front_ok && !front_grad_ok && vox) {
        gradient_at(next - 1, front_grad);
        front_grad_ok = true;
      }
  };
  std::uint32_t samples = 0;
  auto save = [&](RayStatus st) {
    if (st != RayStatus::Done) keep_front_gradient();
    if constexpr (M == Mode::Shaded) queue.flush(shade, acc_r, acc_g, acc_b);
    ray.next = next;
    ray.r = acc_r;
    ray.g = acc_g;
    ray.b = acc_b;
    ray.transmittance = trans;
    ray.extreme = extreme;
    ray.sum = sum;
    ray.front = front;
    ray.front_ok = front_ok;
    for (int a = 0; a < 3; ++a) ray.front_grad[a] = front_grad[a];
    ray.front_grad_ok = front_grad_ok;
    ray.samples += samples;
    ray.cost += spent;
    ray.block = block;
    ray.block_skipped = block_skipped;
    ray.blocks_skipped += blocks_skipped;
    ray.samples_skipped += samples_skipped;
    ray.done = st == RayStatus::Done;
    return st;
  };

  // Where the ray leaves the current block, about: for each axis it can leave
  // through, (b S + face - e) / d, with b the block coordinate and face S or
  // 0 by the direction; none through the volume's faces or along a zero d.
  // The axis of the nearest exit also gives the block the ray most likely
  // enters next, the neighbour across that face: the cursor keeps it as its
  // guess. Entering a block tries the guess first (the sample's own cell
  // decides, exactly), which keeps the next block's coordinates off the chain
  // of arithmetic from one block's exit to the next block's: the processor
  // can work several blocks ahead, which matters in long runs of skipped
  // blocks.
  double exit_a[3], exit_b[3];  // the distance is b exit_a + exit_b
  int edge[3];                  // the block coordinate with no exit on the axis (-1: none)
  int dir[3];                   // +1 or -1: where the block coordinate goes
  std::int64_t lo_step[3];      // ... and the block's first cell
  std::uint32_t id_step[3];     // ... and its id (modulo 2^32)
  for (int a = 0; a < 3; ++a) {
    const double d = walk.d[a];
    edge[a] = d > 0.0 ? grid.blocks[a] - 1 : (d < 0.0 ? 0 : -1);
    dir[a] = d > 0.0 ? 1 : -1;
    lo_step[a] = std::int64_t{dir[a]} * grid.block;
    id_step[a] = static_cast<std::uint32_t>(dir[a] * (a == 0   ? 1
                                                      : a == 1 ? grid.blocks[0]
                                                               : grid.blocks[0] * grid.blocks[1]));
    exit_a[a] = d != 0.0 ? grid.block * inv_d[a] : 0.0;
    exit_b[a] =
        d != 0.0 ? ((d > 0.0 ? grid.block : 0) - walk.e[a]) * inv_d[a] : std::numeric_limits<double>::infinity();
  }
  const double count_d = static_cast<double>(static_cast<std::int64_t>(count));
  auto exit_estimate = [&]() VRC_HOT_LAMBDA {
    double t = std::numeric_limits<double>::infinity();
    int axis = -1;
    std::uint32_t id_move = 0;
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      const double ta = cur.bc[a] == edge[a] ? std::numeric_limits<double>::infinity()
                                             : static_cast<double>(cur.bc[a]) * exit_a[a] + exit_b[a];
      axis = ta < t ? a : axis;
      id_move = ta < t ? id_step[a] : id_move;
      t = ta < t ? ta : t;
    }
    cur.gbid = cur.bid + id_move;
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      cur.gbc[a] = cur.bc[a];
      cur.glo[a] = cur.lo[a];
    }
    if (axis >= 0) {
      cur.gbc[axis] += dir[axis];
      cur.glo[axis] += lo_step[axis];
    }
    return t;
  };

  // The first sample at or past distance t, checked with the loop's own
  // arithmetic: the sample before it must lie in the box of cells that
  // `inside` tests (the samples in a box being consecutive, all from `next`
  // on then do). The distance is only an estimate, so a target one too far
  // is moved back once; 0 if it still fails. *last, if given, gets where
  // the sample before the target lies. With `truncated`, no face of the box
  // lies on a face of the volume: a sample outside the volume is outside the
  // box whether its cell is clamped or not, so the cells need no clamps
  // (SampleWalk::locate_inside(); the Where it leaves in *last holds the
  // truncated cell, which is the sample's only if the sample needs no clamps).
  auto checked_end = [&](double t, auto inside, Where* last, [[maybe_unused]] bool truncated)
                         VRC_HOT_LAMBDA -> std::uint64_t {
    const double x = t * inv_step - walk.offset;  // first sample at or past t
    std::uint64_t to = next + 1;
    if (!(x < count_d)) to = count;
    else if (x > static_cast<double>(static_cast<std::int64_t>(to)))
      to = std::min(count, static_cast<std::uint64_t>(x) + 1);  // x > 0: truncation is floor
    for (int tries = 0; tries < 2 && to > next + 1; ++tries) {
#if VRC_SSE2
      const Where l = truncated ? walk.locate_inside(to - 1) : walk.locate(to - 1);
#else
      const Where l = walk.locate(to - 1);
#endif
      if (inside(l.c)) {
        if (last) *last = l;
        return to;
      }
      --to;
    }
    return 0;
  };

  // The first sample after `next` that is not in the current block, or an
  // index before it: next + 1 is safe when the check fails (sample `next` is
  // in the block, and *last is left alone). `interior`: the block is, and the
  // walk narrow (see checked_end()).
  auto block_end = [&](Where* last, bool interior) VRC_HOT_LAMBDA {
    const std::uint64_t to = checked_end(
        exit_estimate(), [&](const std::int64_t c[3]) { return cur.contains(c); }, last, interior);
    return to ? to : next + 1;
  };

  // The first sample past the cube of `reach` blocks from the current one
  // forward on every axis (all skippable, see clear_reach.h); 0 if the cube
  // is the block alone or the check fails. On an axis where the cube reaches
  // the volume's face the ray cannot leave through it: its samples there are
  // clamped into the cube.
  const std::uint8_t* clear_reach = f.clear[octant_of(walk.d[0], walk.d[1], walk.d[2])].data();
  auto leap_end = [&](int reach) VRC_HOT_LAMBDA -> std::uint64_t {
    if (reach < 2) return 0;
    double t = std::numeric_limits<double>::infinity();
    std::int64_t lo[3], width[3];
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      // The octant's sign (+ where d is 0: the ray stays in its block there).
      const bool back = walk.d[a] < 0.0;
      const int b_lo = back ? std::max(0, cur.bc[a] - (reach - 1)) : cur.bc[a];
      const int b_hi = back ? cur.bc[a] : std::min(grid.blocks[a] - 1, cur.bc[a] + (reach - 1));
      lo[a] = std::int64_t{b_lo} * grid.block;
      width[a] = std::min(grid.cells[a], std::int64_t{b_hi + 1} * grid.block) - lo[a];
      const int face = back ? b_lo : b_hi;
      if (edge[a] >= 0 && face != edge[a]) t = std::min(t, static_cast<double>(face) * exit_a[a] + exit_b[a]);
    }
    auto in_cube = [&](const std::int64_t c[3]) {
      return (static_cast<std::uint64_t>(c[0] - lo[0]) < static_cast<std::uint64_t>(width[0])) &
             (static_cast<std::uint64_t>(c[1] - lo[1]) < static_cast<std::uint64_t>(width[1])) &
             (static_cast<std::uint64_t>(c[2] - lo[2]) < static_cast<std::uint64_t>(width[2]));
    };
    return checked_end(t, in_cube, nullptr, false);
  };

  CellCache<T> cache;
  // One sample of a visible block: q points at its cell in the brick, fx, fy,
  // fz are its fractions and w its position, i its index. True if the ray terminates.
  auto take = [&](const T* q, float fx, float fy, float fz, bool last, std::uint64_t i, const Where& w) VRC_HOT_LAMBDA {
    const Cell<T>& cell = cache.at(q, cells.sx, cells.sxy);
    float value = cell.blend(fx, fy, fz);
    if constexpr (!Stored) value = value * vscale + voffset;
    if constexpr (M == Mode::Mip) {
      extreme = std::max(extreme, value);
      return false;
    } else if constexpr (M == Mode::MinIp) {
      extreme = std::max(extreme, -value);  // negation is exact: the smallest value, negated
      return false;
    } else if constexpr (M == Mode::Average) {
      sum += value;
      return false;
    } else {
      ClassificationTable::Entry e;
      [[maybe_unused]] float at = 1.0f;  // Pre: where along the step the colour comes from
      [[maybe_unused]] const bool had_front_grad = front_grad_ok;
      if constexpr (Pre) {
        const float from = front;
        const bool segment = front_ok;
        front = value;
        front_ok = true;
        front_grad_ok = false;
        if (!segment) return false;
        const PreintegrationTable::Segment sg = pre->segment(from, value);
        if (!(sg.entry.alpha > 0.0f)) return false;
        e = sg.entry;
        at = sg.at;
      } else {
        const float coord = table.coord(value);
        if (coord < table.clear_below()) return false;
        const ClassificationTable::Slot slot = table.slot(coord);
        // Between two entries of opacity 0 (of either sign) the lerp is a zero
        // (its weight is in [0, 1)), which this test drops like any other.
        const float alpha_f = table.alpha(slot);
        if (alpha_f <= 0.0f) return false;
        e = table.lookup(slot);
        e.alpha = alpha_f;
      }
      double alpha = e.alpha;
      if (last && last_short) alpha = ClassificationTable::correct(alpha, step, last_ds);
      const double wt = trans * alpha;
      if constexpr (M == Mode::Shaded) {
        float d[3], wp[3] = {0.0f, 0.0f, 0.0f};  // the position only for a light off the eye
        if constexpr (Pre) {
          // Shaded where the step's colour comes from: the gradient blended
          // from its ends' (the front's kept, or in this brick), the light
          // from that point.
          if (!had_front_grad) gradient_at(i - 1, front_grad);
          float back[3];
          cache.gradient(cells.sx, cells.sxy, fx, fy, fz, back);
          for (int a = 0; a < 3; ++a) {
            d[a] = lerp(front_grad[a], back[a], at);
            front_grad[a] = back[a];
          }
          front_grad_ok = true;
          const double sa = walk.distance(i - 1), sb = walk.distance(i);
          if (!shade.headlight) walk.locate_at(sa + static_cast<double>(at) * (sb - sa)).world(m.origin, m.spacing, wp);
        } else {
          cache.gradient(cells.sx, cells.sxy, fx, fy, fz, d);
          if (!shade.headlight) w.world(m.origin, m.spacing, wp);
        }
        // The reference shades -grad, but the shading is two-sided: it reads
        // the gradient only through |grad.l|, |grad.h| and |grad|^2, on which
        // a sign flip is exact, so the negation is left out.
        const float grad[3] = {d[0] * grad_scale.x, d[1] * grad_scale.y, d[2] * grad_scale.z};
        queue.push(e, grad, shade.headlight ? nullptr : wp, wt);
        if (queue.n == ShadeQueue::kSize) queue.flush(shade, acc_r, acc_g, acc_b);
      } else {
        acc_r += wt * e.r;
        acc_g += wt * e.g;
        acc_b += wt * e.b;
      }
      trans *= 1.0 - alpha;
      return ert < 1.0 && 1.0 - trans >= ert;
    }
  };

  Where w{};
  bool located = false;  // w already holds sample `next`
  int reach = 0;         // the block's clear reach (set on entering it: the cursor starts in none)
  while (next < seen_end) {
    if (spent >= budget) return save(RayStatus::OutOfBudget);
    if (!located) w = walk.locate(next);
    located = false;

    if (!cur.contains(w.c)) {
      if (cur.guess_contains(w.c)) cur.take_guess();
      else cur.move_to(w.c);
      const std::uint32_t blk = cur.id();
      // A ray resumed inside the block it was in must neither pay for entering
      // it again nor decide afresh whether to skip it: cost and image may not
      // depend on where the budget cut the ray.
      const bool new_visit = blk != block;
      reach = clear_reach[blk];  // > 0 exactly where f.skippable is set
      // A projection skips a block none of whose values could change its value.
      const bool no_extreme = (M == Mode::Mip && m.block_ranges[blk].max <= extreme) ||
                              (M == Mode::MinIp && -m.block_ranges[blk].min <= extreme);
      in_skipped = new_visit ? reach > 0 || (f.settings.skip_empty && no_extreme) : block_skipped;
      if (new_visit) {
        spent += 1;
        blocks_skipped += in_skipped;
      }
      block = blk;
      block_skipped = in_skipped;
      if (!in_skipped) {
        const BrickId bid = grid.block_brick[blk];
        if (bid != brick_id) {
          const Brick* brick = bricks.find(bid);
          if (!brick) {
            if (new_visit) {  // not entered after all: the visit is paid when the ray resumes
              block = kNoBrick;
              spent -= 1;
            }
            *needed = bid;
            return save(RayStatus::NeedBrick);
          }
          keep_front_gradient();
          brick_id = bid;
          if (used) (*used)[bid] = 1;
          vox = reinterpret_cast<const T*>(brick->data.data());
          if (masks) clear_cells = masks->of(*brick);
          cells = BrickCells(*brick);
        }
      }
    }
    if (in_skipped) {
      // Leap out of the clear cube around the block, or jump past the block
      // (or, if the jump fell short, on through it).
      std::uint64_t to = leap_end(reach);
      if (to == 0) to = block_end(nullptr, walk.narrow && cur.interior());
      samples_skipped += to - next;
      next = to;
      front_ok = false;
      continue;
    }

    // The samples from `next` on that lie in this (visible) block, up to the
    // budget: each costs one unit, so the budget test is the sample index.
    const std::uint64_t first = next;
    const std::uint64_t stop = std::min<std::uint64_t>(count, next + (budget - spent));
    bool terminated = false;
#if VRC_SSE2
    Where last_in = w;
    const bool interior = walk.narrow && cur.interior();
    const std::uint64_t run_end = block_end(&last_in, interior);
    const bool tail_unclamped = !interior && walk.narrow && walk.unclamped(last_in);
    if (interior || (tail_unclamped && walk.unclamped(w))) {
      // The samples block_end() vouches for lie in this block, and none of
      // them is clamped into the volume: inside the volume a block's cells
      // lie within it, and at its faces the positions of the run's ends (and
      // so of all its samples, each coordinate moving monotonically) are in
      // range (and at least 0, so truncation is floor). The run needs neither
      // clamps nor a per-sample block test.
      const std::uint64_t end = std::min(run_end, stop);
      for (; next < end; ++next) {
        Where r = walk.locate_inside(next);
        std::int64_t cell = cells.of(r.c);
        // Most visible samples follow a visible one: the call is for runs of transparent ones.
        if (clear_cells && cell_transparent(clear_cells, cell)) {
          next = first_unclear(walk, cells, clear_cells, next + 1, end);
          if (next == end) break;
          r = walk.locate_inside(next);
          cell = cells.of(r.c);
        }
        const bool last = next + 1 == count;
        const T* q = vox + cell;
        float fx, fy, fz;
        r.fractions_inside(fx, fy, fz);
        if (take(q, fx, fy, fz, last, next, r)) {
          terminated = true;
          ++next;
          break;
        }
      }
      if (!terminated && next < stop) {
        w = walk.locate(next);
        located = true;
      }
    } else
#endif
      for (;;) {
        const bool last = next + 1 == count;
        const std::int64_t cell = cells.of(w.c);
        ++next;
        if (!(clear_cells && cell_transparent(clear_cells, cell))) {
          float fx, fy, fz;
          w.fractions(fx, fy, fz);
          if (take(vox + cell, fx, fy, fz, last, next - 1, w)) {
            terminated = true;
            break;
          }
        }
        if (next >= stop) break;
        w = walk.locate(next);
        if (!cur.contains(w.c)) {
          located = true;
          break;
        }
#if VRC_SSE2
        // Past the clamped samples where the ray entered the volume through
        // this block's face, the rest of the run takes the path above.
        if (tail_unclamped && walk.unclamped(w)) {
          located = true;
          break;
        }
#endif
      }
    samples += static_cast<std::uint32_t>(next - first);
    spent += static_cast<std::uint32_t>(next - first);
    if (terminated) {
      ray.samples_terminated = count - next;
      next = count;
      break;
    }
  }
  samples_skipped += count - std::min(next, count);
  next = count;
  return save(RayStatus::Done);
}

// The march() for frames like f.
template <class T>
RayMarch march_for(const FrameSetup& f) {
  switch (f.blend) {
    case Blend::Mip:
      return &march<T, Mode::Mip, false>;
    case Blend::MinIp:
      return &march<T, Mode::MinIp, false>;
    case Blend::Average:
      return &march<T, Mode::Average, false>;
    case Blend::Composite:
      break;
  }
  const bool shaded = f.settings.shading.enabled;
  if (f.preintegration) return shaded ? &march<T, Mode::Shaded, true> : &march<T, Mode::Flat, true>;
  if constexpr (std::is_integral_v<T>)
    if (static_cast<float>(f.meta.value_scale) == 1.0f && static_cast<float>(f.meta.value_offset) == 0.0f)
      return shaded ? &march<T, Mode::Shaded, false, true> : &march<T, Mode::Flat, false, true>;
  return shaded ? &march<T, Mode::Shaded, false> : &march<T, Mode::Flat, false>;
}

}  // namespace

RayMarch ray_march_for(const FrameSetup& frame) {
  switch (frame.meta.type) {
    case ScalarType::Int8:
      return march_for<std::int8_t>(frame);
    case ScalarType::UInt8:
      return march_for<std::uint8_t>(frame);
    case ScalarType::Int16:
      return march_for<std::int16_t>(frame);
    case ScalarType::UInt16:
      return march_for<std::uint16_t>(frame);
    case ScalarType::Int32:
      return march_for<std::int32_t>(frame);
    case ScalarType::UInt32:
      return march_for<std::uint32_t>(frame);
    case ScalarType::Float32:
      return march_for<float>(frame);
    case ScalarType::Float64:
      return march_for<double>(frame);
  }
  // Not a ScalarType: nothing to march.
  return [](RayState&, const FrameSetup&, const BrickSet&, std::uint32_t, BrickId*, std::vector<std::uint8_t>*) {
    return RayStatus::Done;
  };
}

}  // namespace vrc::VRC_RAY_NAMESPACE
