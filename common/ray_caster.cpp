#include "ray_caster.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace vrc {

void begin_ray(RayState& ray, const FrameSetup& frame, std::uint32_t pixel) {
  ray = RayState{};
  ray.pixel = pixel;
  ray.cost = kRayBoxCost;
  const auto x = static_cast<int>(pixel % static_cast<std::uint32_t>(frame.width));
  const auto y = static_cast<int>(pixel / static_cast<std::uint32_t>(frame.width));
  const Ray world = frame.rays.ray(x, y);
  const VolumeMeta& m = frame.meta;
  const glm::dvec3 o = (world.origin - m.origin) / m.spacing;
  const glm::dvec3 d = world.dir / m.spacing;

  // Slab test against the box [-0.5, N - 0.5]^3 in index space: each voxel is
  // a cell of its spacing, so even a one-voxel axis has thickness.
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = -0.5, hi = static_cast<double>(m.dims()[a]) - 0.5;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] > hi) return;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  const double length = t1 - t0;
  if (!(length > 0.0)) return;
  const double steps = std::ceil(length / frame.step_mm);
  ray.count = static_cast<std::uint64_t>(std::max(1.0, steps));
  ray.last_ds = length - static_cast<double>(ray.count - 1) * frame.step_mm;
  if (ray.last_ds <= 0.0) {  // rounding put the exit on a segment boundary
    ray.count -= 1;
    ray.last_ds = length - static_cast<double>(ray.count - 1) * frame.step_mm;
  }
  ray.entry = o + t0 * d;
  ray.dir = d;
  ray.world_dir = world.dir;
  ray.done = false;
}

namespace {

// The block a ray is in, and the cells it covers. At the volume's faces the
// cover extends to infinity, because samples there are clamped into the
// border blocks. Rays move to a neighbouring block nearly always, so the
// cursor steps there instead of dividing.
struct BlockCursor {
  static constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  static constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  int size = 1;      // S
  int count[3]{};    // blocks per axis
  int bc[3]{-1, -1, -1};
  std::int64_t lo[3]{}, hi[3]{};

  explicit BlockCursor(const BrickGrid& g) : size(g.block_size()) {
    for (int a = 0; a < 3; ++a) count[a] = g.blocks(a);
  }
  bool valid() const { return bc[0] >= 0; }
  bool contains(const std::int64_t c[3]) const {
    return c[0] >= lo[0] && c[0] < hi[0] && c[1] >= lo[1] && c[1] < hi[1] && c[2] >= lo[2] && c[2] < hi[2];
  }
  std::uint32_t id() const { return static_cast<std::uint32_t>(bc[0] + count[0] * (bc[1] + count[1] * bc[2])); }
  // Moves to the block holding cell c (which lies inside the volume).
  void move_to(const std::int64_t c[3]) {
    for (int a = 0; a < 3; ++a) {
      int b = bc[a];
      if (b < 0) {
        b = static_cast<int>(c[a] / size);
      } else {
        while (c[a] < std::int64_t{b} * size) --b;
        while (c[a] >= std::int64_t{b + 1} * size) ++b;
      }
      bc[a] = b;
      lo[a] = b == 0 ? kMin : std::int64_t{b} * size;
      hi[a] = b == count[a] - 1 ? kMax : std::int64_t{b + 1} * size;
    }
  }
  // Distance along the ray at which it leaves the cover.
  double exit_distance(const glm::dvec3& entry, const glm::dvec3& dir) const {
    double s = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (dir[a] > 0.0 && hi[a] != kMax)
        s = std::min(s, (static_cast<double>(hi[a]) - entry[a]) / dir[a]);
      else if (dir[a] < 0.0 && lo[a] != kMin)
        s = std::min(s, (static_cast<double>(lo[a]) - entry[a]) / dir[a]);
    }
    return s;
  }
};

// The brick that holds a cell, found by stepping like the block cursor.
struct BrickLocator {
  const BrickGrid& g;
  std::int64_t lo[3]{1, 1, 1}, hi[3]{0, 0, 0};  // empty until the first find
  BrickId id = kNoBrick;

  BrickId find(const std::int64_t c[3]) {
    if (!(c[0] >= lo[0] && c[0] < hi[0] && c[1] >= lo[1] && c[1] < hi[1] && c[2] >= lo[2] && c[2] < hi[2])) {
      int b[3];
      for (int a = 0; a < 3; ++a) {
        b[a] = static_cast<int>(c[a] / g.brick_size);
        lo[a] = g.cell_begin(a, b[a]);
        hi[a] = g.cell_end(a, b[a]);
      }
      id = g.id(b[0], b[1], b[2]);
    }
    return id;
  }
};

template <class T>
struct Voxels {
  const T* d;
  std::int64_t sx, sxy;
  float at(std::int64_t i) const { return static_cast<float>(d[i]); }
};

inline float lerp(float a, float b, float t) { return a + t * (b - a); }

// Trilinear blend of the 8 values around a cell, x first, then y, then z.
inline float trilinear(const float v[8], float fx, float fy, float fz) {
  const float x00 = lerp(v[0], v[1], fx), x10 = lerp(v[2], v[3], fx);
  const float x01 = lerp(v[4], v[5], fx), x11 = lerp(v[6], v[7], fx);
  return lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz);
}

// The 8 corner values of the cell at `base`, each shifted by `off` voxels
// (off = 0: the cell itself; the gradient takes the +-1 shifts).
template <class T>
inline void corners(const Voxels<T>& v, std::int64_t base, std::int64_t off, float out[8]) {
  const std::int64_t b = base + off;
  out[0] = v.at(b);
  out[1] = v.at(b + 1);
  out[2] = v.at(b + v.sx);
  out[3] = v.at(b + v.sx + 1);
  out[4] = v.at(b + v.sxy);
  out[5] = v.at(b + v.sxy + 1);
  out[6] = v.at(b + v.sxy + v.sx);
  out[7] = v.at(b + v.sxy + v.sx + 1);
}

// Interpolated central difference along one axis (stride), in stored units per voxel.
template <class T>
inline float difference(const Voxels<T>& v, std::int64_t base, std::int64_t stride, float fx, float fy, float fz) {
  float plus[8], minus[8];
  corners(v, base, stride, plus);
  corners(v, base, -stride, minus);
  float diff[8];
  for (int i = 0; i < 8; ++i) diff[i] = plus[i] - minus[i];
  return trilinear(diff, fx, fy, fz);
}

struct SampleColor {
  float r, g, b;
};

// Blinn-Phong with a two-sided normal; no diffuse or specular where the
// gradient vanishes.
inline SampleColor shade(const FrameSetup& f, const ClassificationTable::Entry& e, const glm::vec3& grad,
                         const glm::vec3& world_pos, const glm::vec3& view) {
  const auto& sh = f.settings.shading;
  const float ka = static_cast<float>(sh.ambient), kd = static_cast<float>(sh.diffuse),
              ks = static_cast<float>(sh.specular);
  const glm::vec3 lc(sh.light_color);
  const float g2 = glm::dot(grad, grad);
  float diffuse = 0.0f, specular = 0.0f;
  if (g2 > 1e-30f) {
    const glm::vec3 n = grad / std::sqrt(g2);
    glm::vec3 l = glm::vec3(f.light_position) - world_pos;
    const float l2 = glm::dot(l, l);
    l = l2 > 0.0f ? l / std::sqrt(l2) : view;
    glm::vec3 h = l + view;
    const float h2 = glm::dot(h, h);
    h = h2 > 0.0f ? h / std::sqrt(h2) : l;
    diffuse = std::abs(glm::dot(n, l));
    const float nh = std::min(1.0f, std::abs(glm::dot(n, h))) * static_cast<float>(f.specular_table.size() - 1);
    const auto i = std::min(static_cast<std::size_t>(nh), f.specular_table.size() - 2);
    specular = lerp(f.specular_table[i], f.specular_table[i + 1], nh - static_cast<float>(i));
  }
  const float k = ka + kd * diffuse, s = ks * specular;
  return {std::min(1.0f, (e.r * k + s) * lc.r), std::min(1.0f, (e.g * k + s) * lc.g),
          std::min(1.0f, (e.b * k + s) * lc.b)};
}

// floor() for the sample loop: std::floor is a library call on baseline x86-64.
inline std::int64_t floor_to_int(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return static_cast<double>(i) > x ? i - 1 : i;
}

template <class T>
RayStatus march(RayState& ray, const FrameSetup& f, const BrickSet& bricks, std::uint32_t budget, BrickId* needed,
                std::vector<std::uint8_t>* used) {
  const VolumeMeta& m = f.meta;
  const BrickGrid& g = m.grid;
  const std::int64_t cells[3] = {g.cells(0), g.cells(1), g.cells(2)};
  const bool mip = f.blend == Blend::Mip;
  const bool shading = f.settings.shading.enabled && !mip;
  const double ert = f.settings.early_termination;
  const double step = f.step_mm;
  const float vscale = static_cast<float>(m.value_scale), voffset = static_cast<float>(m.value_offset);
  const glm::vec3 view = -glm::vec3(ray.world_dir);
  const glm::vec3 grad_scale(static_cast<float>(m.value_scale / (2.0 * m.spacing.x)),
                             static_cast<float>(m.value_scale / (2.0 * m.spacing.y)),
                             static_cast<float>(m.value_scale / (2.0 * m.spacing.z)));
  BlockCursor cur(g);
  BrickLocator locate{g};
  const Brick* brick = nullptr;
  BrickId brick_id = kNoBrick;
  bool in_skipped = false;
  Voxels<T> vox{nullptr, 0, 0};
  std::uint32_t spent = 0;
  // The hot state lives in locals for the loop and goes back into `ray` on the way out.
  std::uint64_t next = ray.next;
  const std::uint64_t count = ray.count;
  double acc_r = ray.r, acc_g = ray.g, acc_b = ray.b, trans = ray.transmittance;
  float mip_max = ray.mip_max;
  std::uint32_t samples = 0;
  auto save = [&](RayStatus st) {
    ray.next = next;
    ray.r = acc_r;
    ray.g = acc_g;
    ray.b = acc_b;
    ray.transmittance = trans;
    ray.mip_max = mip_max;
    ray.samples += samples;
    ray.cost += samples;
    ray.done = st == RayStatus::Done;
    return st;
  };

  while (next < count) {
    if (spent >= budget) return save(RayStatus::OutOfBudget);
    const bool last = next + 1 == count;
    const double s = last ? static_cast<double>(count - 1) * step + 0.5 * ray.last_ds
                          : (static_cast<double>(next) + 0.5) * step;
    const glm::dvec3 p = ray.entry + s * ray.dir;
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp<std::int64_t>(floor_to_int(p[a]), 0, cells[a] - 1);

    if (!cur.valid() || !cur.contains(c)) {
      cur.move_to(c);
      const std::uint32_t blk = cur.id();
      // A ray resumed inside the block it was in must neither pay for entering
      // it again nor decide afresh whether to skip it: cost and image may not
      // depend on where the budget cut the ray.
      const bool new_visit = blk != ray.block;
      in_skipped = new_visit ? f.skippable[blk] || (mip && f.settings.skip_empty && m.block_ranges[blk].max <= mip_max)
                             : ray.block_skipped;
      if (new_visit) {
        ray.cost += 1;
        spent += 1;
        ray.blocks_skipped += in_skipped;
      }
      ray.block = blk;
      ray.block_skipped = in_skipped;
      if (in_skipped) {
        // Jump to two samples short of where the ray leaves this block; the
        // per-sample test above takes it from there, so rounding in the
        // jump can never skip a sample of the next block.
        const double exit = cur.exit_distance(ray.entry, ray.dir);
        const double k = std::floor(exit / step - 0.5) - 1.0;
        std::uint64_t to = next + 1;
        if (k > static_cast<double>(to)) to = k >= static_cast<double>(count) ? count : static_cast<std::uint64_t>(k);
        ray.samples_skipped += to - next;
        next = to;
        continue;
      }
      const BrickId bid = locate.find(c);
      if (bid != brick_id) {
        brick = bricks.find(bid);
        if (!brick) {
          if (new_visit) {  // not entered after all: the visit is paid when the ray resumes
            ray.block = kNoBrick;
            ray.cost -= 1;
          }
          *needed = bid;
          return save(RayStatus::NeedBrick);
        }
        brick_id = bid;
        if (used) (*used)[bid] = 1;
        vox = {reinterpret_cast<const T*>(brick->data.data()), brick->size[0], brick->size[0] * brick->size[1]};
      }
    } else if (in_skipped) {
      // Still inside a skipped block (the jump above is conservative).
      ray.samples_skipped += 1;
      next += 1;
      continue;
    }

    const Brick& br = *brick;
    const std::int64_t base = (c[0] - br.origin[0]) + vox.sx * (c[1] - br.origin[1]) + vox.sxy * (c[2] - br.origin[2]);
    const float fx = std::clamp(static_cast<float>(p[0] - static_cast<double>(c[0])), 0.0f, 1.0f);
    const float fy = std::clamp(static_cast<float>(p[1] - static_cast<double>(c[1])), 0.0f, 1.0f);
    const float fz = std::clamp(static_cast<float>(p[2] - static_cast<double>(c[2])), 0.0f, 1.0f);
    float v8[8];
    corners(vox, base, 0, v8);
    const float value = trilinear(v8, fx, fy, fz) * vscale + voffset;
    samples += 1;
    spent += 1;
    next += 1;

    if (mip) {
      mip_max = std::max(mip_max, value);
      continue;
    }
    const float tc = f.table.coord(value);
    const float alpha_f = f.table.alpha(tc);
    if (alpha_f <= 0.0f) continue;
    const ClassificationTable::Entry e = f.table.lookup(tc);
    double alpha = alpha_f;
    if (last && ray.last_ds < step) alpha = ClassificationTable::correct(alpha, step, ray.last_ds);
    SampleColor col{e.r, e.g, e.b};
    if (shading) {
      const glm::vec3 grad(difference(vox, base, 1, fx, fy, fz) * grad_scale.x,
                           difference(vox, base, vox.sx, fx, fy, fz) * grad_scale.y,
                           difference(vox, base, vox.sxy, fx, fy, fz) * grad_scale.z);
      const glm::vec3 wp = glm::vec3(m.origin + p * m.spacing);
      col = shade(f, e, -grad, wp, view);
    }
    const double w = trans * alpha;
    acc_r += w * col.r;
    acc_g += w * col.g;
    acc_b += w * col.b;
    trans *= 1.0 - alpha;
    if (ert < 1.0 && 1.0 - trans >= ert) {
      next = count;
      break;
    }
  }
  return save(RayStatus::Done);
}

}  // namespace

RayStatus advance_ray(RayState& ray, const FrameSetup& frame, const BrickSet& bricks, std::uint32_t budget,
                      BrickId* needed, std::vector<std::uint8_t>* used) {
  if (ray.done) return RayStatus::Done;
  switch (frame.meta.type) {
    case ScalarType::Int8: return march<std::int8_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::UInt8: return march<std::uint8_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::Int16: return march<std::int16_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::UInt16: return march<std::uint16_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::Int32: return march<std::int32_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::UInt32: return march<std::uint32_t>(ray, frame, bricks, budget, needed, used);
    case ScalarType::Float32: return march<float>(ray, frame, bricks, budget, needed, used);
    case ScalarType::Float64: return march<double>(ray, frame, bricks, budget, needed, used);
  }
  return RayStatus::Done;
}

PixelColor finish_ray(const RayState& ray, const FrameSetup& frame) {
  const glm::dvec3 bg = frame.settings.background;
  if (frame.blend == Blend::Mip) {
    if (ray.mip_max == -std::numeric_limits<float>::infinity())
      return {static_cast<float>(bg.r), static_cast<float>(bg.g), static_cast<float>(bg.b), 0.0f};
    const glm::dvec3 c = frame.tf.color_at(ray.mip_max);
    const double a = frame.tf.opacity_at(ray.mip_max);
    const glm::dvec3 out = a * c + (1.0 - a) * bg;
    return {static_cast<float>(out.r), static_cast<float>(out.g), static_cast<float>(out.b), static_cast<float>(a)};
  }
  const double t = ray.transmittance;
  return {static_cast<float>(ray.r + t * bg.r), static_cast<float>(ray.g + t * bg.g),
          static_cast<float>(ray.b + t * bg.b), static_cast<float>(1.0 - t)};
}

}  // namespace vrc
