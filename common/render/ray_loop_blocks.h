// The blocks and bricks a ray passes: a brick's voxel strides, the transparent-cell scans, the block cursor.
// Part of the ray loop (ray_caster.cpp), not a header of its own: the loop
// includes it inside its CPU variant's namespace, after the standard headers
// and the VRC_* macros, once in each build (ray_loop.h).
#pragma once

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
