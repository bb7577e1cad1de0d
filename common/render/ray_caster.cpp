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

// The loop's parts, in this namespace and in this order, each on the ones before.
// clang-format off
#include "common/render/ray_loop_walk.h"
#include "common/render/ray_loop_blocks.h"
#include "common/render/ray_loop_voxels.h"
#include "common/render/ray_loop_shading.h"
// clang-format on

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
