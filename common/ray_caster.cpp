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

// The brick a ray is in, and the cells it covers. At the volume's faces the
// cover extends to infinity, because samples there are clamped into the
// border bricks.
struct BrickCursor {
  BrickId id = kNoBrick;
  const Brick* brick = nullptr;
  std::int64_t lo[3]{}, hi[3]{};

  bool contains(const std::int64_t c[3]) const {
    return id != kNoBrick && c[0] >= lo[0] && c[0] < hi[0] && c[1] >= lo[1] && c[1] < hi[1] && c[2] >= lo[2] &&
           c[2] < hi[2];
  }
  void enter(const BrickGrid& g, BrickId bid) {
    id = bid;
    const auto bc = g.coords(bid);
    for (int a = 0; a < 3; ++a) {
      lo[a] = bc[a] == 0 ? std::numeric_limits<std::int64_t>::min() : g.cell_begin(a, bc[a]);
      hi[a] = bc[a] == g.bricks(a) - 1 ? std::numeric_limits<std::int64_t>::max() : g.cell_end(a, bc[a]);
    }
  }
  // Distance along the ray at which it leaves the cover.
  double exit_distance(const glm::dvec3& entry, const glm::dvec3& dir) const {
    double s = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (dir[a] > 0.0 && hi[a] != std::numeric_limits<std::int64_t>::max())
        s = std::min(s, (static_cast<double>(hi[a]) - entry[a]) / dir[a]);
      else if (dir[a] < 0.0 && lo[a] != std::numeric_limits<std::int64_t>::min())
        s = std::min(s, (static_cast<double>(lo[a]) - entry[a]) / dir[a]);
    }
    return s;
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
RayStatus march(RayState& ray, const FrameSetup& f, const BrickSet& bricks, std::uint32_t budget, BrickId* needed) {
  const VolumeMeta& m = f.meta;
  const BrickGrid& g = m.grid;
  const std::int64_t cells[3] = {g.cells(0), g.cells(1), g.cells(2)};
  const int B = g.brick_size;
  const bool mip = f.blend == Blend::Mip;
  const bool shading = f.settings.shading.enabled && !mip;
  const double ert = f.settings.early_termination;
  const double step = f.step_mm;
  const float vscale = static_cast<float>(m.value_scale), voffset = static_cast<float>(m.value_offset);
  const glm::vec3 view = -glm::vec3(ray.world_dir);
  const glm::vec3 grad_scale(static_cast<float>(m.value_scale / (2.0 * m.spacing.x)),
                             static_cast<float>(m.value_scale / (2.0 * m.spacing.y)),
                             static_cast<float>(m.value_scale / (2.0 * m.spacing.z)));
  BrickCursor cur;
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

    if (!cur.contains(c)) {
      const BrickId bid = g.id(static_cast<int>(c[0] / B), static_cast<int>(c[1] / B), static_cast<int>(c[2] / B));
      cur.enter(g, bid);
      // A ray resumed inside the brick it was in must neither pay for entering
      // it again nor decide afresh whether to skip it: cost and image may not
      // depend on where the budget cut the ray.
      const bool new_visit = bid != ray.brick;
      const bool skip = new_visit ? f.skippable[bid] || (mip && f.settings.skip_empty && m.ranges[bid].max <= mip_max)
                                  : ray.brick_skipped;
      if (skip) {
        if (new_visit) {
          ray.cost += 1;
          ray.bricks_skipped += 1;
          spent += 1;
        }
        ray.brick = bid;
        ray.brick_skipped = true;
        // Jump to two samples short of where the ray leaves this brick; the
        // per-sample test above takes it from there, so rounding in the
        // jump can never skip a sample of the next brick.
        const double exit = cur.exit_distance(ray.entry, ray.dir);
        const double k = std::floor(exit / step - 0.5) - 1.0;
        std::uint64_t to = next + 1;
        if (k > static_cast<double>(to)) to = k >= static_cast<double>(count) ? count : static_cast<std::uint64_t>(k);
        ray.samples_skipped += to - next;
        next = to;
        cur.brick = nullptr;
        continue;
      }
      cur.brick = bricks.find(bid);
      if (!cur.brick) {
        *needed = bid;
        return save(RayStatus::NeedBrick);
      }
      if (new_visit) {
        ray.cost += 1;
        spent += 1;
      }
      ray.brick = bid;
      ray.brick_skipped = false;
      vox = {reinterpret_cast<const T*>(cur.brick->data.data()), cur.brick->size[0],
             cur.brick->size[0] * cur.brick->size[1]};
    } else if (!cur.brick) {
      // Still inside a skipped brick (the jump above is conservative).
      ray.samples_skipped += 1;
      next += 1;
      continue;
    }

    const Brick& br = *cur.brick;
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
                      BrickId* needed) {
  if (ray.done) return RayStatus::Done;
  switch (frame.meta.type) {
    case ScalarType::Int8: return march<std::int8_t>(ray, frame, bricks, budget, needed);
    case ScalarType::UInt8: return march<std::uint8_t>(ray, frame, bricks, budget, needed);
    case ScalarType::Int16: return march<std::int16_t>(ray, frame, bricks, budget, needed);
    case ScalarType::UInt16: return march<std::uint16_t>(ray, frame, bricks, budget, needed);
    case ScalarType::Int32: return march<std::int32_t>(ray, frame, bricks, budget, needed);
    case ScalarType::UInt32: return march<std::uint32_t>(ray, frame, bricks, budget, needed);
    case ScalarType::Float32: return march<float>(ray, frame, bricks, budget, needed);
    case ScalarType::Float64: return march<double>(ray, frame, bricks, budget, needed);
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
