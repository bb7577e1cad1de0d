#include "common/render/reference_render.h"

#include <algorithm>
#include <cmath>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>
#include <stdexcept>
#include <vector>

#include "common/render/ray_caster.h"

namespace vrc {

namespace {

// The voxels as doubles in stored units, indices clamped into the volume
// (the bricks' ghost voxels repeat the edge the same way).
template <class T>
struct Voxels {
  const T* data;
  std::int64_t n[3];

  double at(std::int64_t i, std::int64_t j, std::int64_t k) const {
    i = std::clamp<std::int64_t>(i, 0, n[0] - 1);
    j = std::clamp<std::int64_t>(j, 0, n[1] - 1);
    k = std::clamp<std::int64_t>(k, 0, n[2] - 1);
    return static_cast<double>(data[i + n[0] * (j + n[1] * k)]);
  }
};

double lerp(double a, double b, double t) { return a + t * (b - a); }

// Trilinear blend of f(corner) over the 8 corners of cell c.
template <class F>
double trilinear(const std::int64_t c[3], const double t[3], F f) {
  double x[4];
  for (int jk = 0; jk < 4; ++jk) {
    const std::int64_t j = c[1] + (jk & 1), k = c[2] + (jk >> 1);
    x[jk] = lerp(f(c[0], j, k), f(c[0] + 1, j, k), t[0]);
  }
  return lerp(lerp(x[0], x[1], t[1]), lerp(x[2], x[3], t[1]), t[2]);
}

// Mean extinction (per unit_length) over a stretch along which the opacity
// alpha_tf runs linearly from a0 to a1: the mean of -ln(1 - alpha), exactly,
// as (G(a1) - G(a0)) / (a1 - a0) with G(a) = u ln u - u, u = 1 - a.
double mean_extinction(double a0, double a1) {
  a0 = std::clamp(a0, 0.0, 1.0);
  a1 = std::clamp(a1, 0.0, 1.0);
  if (std::abs(a1 - a0) < 1e-9) {
    const double a = 0.5 * (a0 + a1);
    return a >= 1.0 ? std::numeric_limits<double>::infinity() : -std::log1p(-a);
  }
  auto g = [](double a) {
    const double u = 1.0 - a;
    return u > 0.0 ? u * std::log(u) - u : 0.0;
  };
  return (g(a1) - g(a0)) / (a1 - a0);
}

struct Integrator {
  const FrameSetup& frame;
  glm::dvec3 grad_scale;       // stored units per voxel of central difference -> physical units per mm
  std::vector<double> breaks;  // the transfer function's control values, sorted

  explicit Integrator(const FrameSetup& f) : frame(f), grad_scale(f.meta.value_scale / (2.0 * f.meta.spacing)) {
    for (const auto& p : f.tf.color) breaks.push_back(p.value);
    for (const auto& p : f.tf.opacity) breaks.push_back(p.value);
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  }

  // Where index-space point p lies: its cell, clamped into the volume, and its fractions.
  struct Cell {
    std::int64_t c[3];
    double t[3];
  };
  Cell cell_of(const glm::dvec3& p) const {
    Cell k;
    for (int a = 0; a < 3; ++a) {
      k.c[a] = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(p[a])), 0, frame.meta.grid.cells(a) - 1);
      k.t[a] = std::clamp(p[a] - static_cast<double>(k.c[a]), 0.0, 1.0);
    }
    return k;
  }
  template <class T>
  double value(const Voxels<T>& vox, const Cell& k) const {
    return trilinear(k.c, k.t, [&](auto i, auto j, auto l) { return vox.at(i, j, l); }) * frame.meta.value_scale +
           frame.meta.value_offset;
  }
  // The normal's direction: against the interpolated central-difference gradient, as in the fast path.
  template <class T>
  glm::dvec3 normal_dir(const Voxels<T>& vox, const Cell& k) const {
    const auto* c = k.c;
    const auto* t = k.t;
    return {-grad_scale.x *
                trilinear(c, t, [&](auto x, auto y, auto z) { return vox.at(x + 1, y, z) - vox.at(x - 1, y, z); }),
            -grad_scale.y *
                trilinear(c, t, [&](auto x, auto y, auto z) { return vox.at(x, y + 1, z) - vox.at(x, y - 1, z); }),
            -grad_scale.z *
                trilinear(c, t, [&](auto x, auto y, auto z) { return vox.at(x, y, z + 1) - vox.at(x, y, z - 1); })};
  }

  // The samples lie at the steps' ends; over each step the value is taken as
  // linear between them (at 1/16 voxel the trilinear value barely bends) and
  // the transfer function is integrated exactly along that ramp: split at its
  // control values, each piece in halves, each half's opacity from its mean
  // extinction, its colour and gradient at its middle. So the reference
  // converges for transfer functions that change within one HU, which point
  // samples would step over.
  template <class T>
  PixelColor pixel(const Voxels<T>& vox, std::uint32_t index, std::uint32_t* samples) const {
    const VolumeMeta& m = frame.meta;
    const TransferFunction& tf = frame.tf;
    RayState ray;
    begin_ray_in_box(ray, frame, index);
    const glm::dvec3 view = -ray.world_dir;
    double trans = 1.0;
    glm::dvec3 acc(0.0);
    auto distance = [&](std::uint64_t k) {
      return k == ray.count ? static_cast<double>(ray.count - 1) * frame.step_mm + ray.last_ds
                            : static_cast<double>(k) * frame.step_mm;
    };
    double v_front = ray.count ? value(vox, cell_of(ray.entry)) : 0.0;
    std::vector<double> cuts;
    for (std::uint64_t k = 1; k <= ray.count && trans > 0.0; ++k) {
      const double s0 = distance(k - 1), s1 = distance(k);
      const double v0 = v_front, v1 = value(vox, cell_of(ray.entry + s1 * ray.dir));
      v_front = v1;
      // Where along the step (0 to 1) the ramp crosses a control value.
      cuts.assign({0.0});
      const auto lo = std::upper_bound(breaks.begin(), breaks.end(), std::min(v0, v1));
      const auto hi = std::lower_bound(breaks.begin(), breaks.end(), std::max(v0, v1));
      for (auto b = lo; b < hi; ++b) cuts.push_back((*b - v0) / (v1 - v0));
      std::sort(cuts.begin(), cuts.end());
      cuts.push_back(1.0);
      for (std::size_t p = 0; p + 1 < cuts.size(); ++p)
        for (int h = 0; h < 2; ++h) {
          const double t0 = cuts[p] + 0.5 * h * (cuts[p + 1] - cuts[p]), t1 = t0 + 0.5 * (cuts[p + 1] - cuts[p]);
          if (!(t1 > t0)) continue;
          auto at = [&](double t) { return v0 + t * (v1 - v0); };
          // Opacity is linear within the piece: from its values at the quarters, at the ends.
          const double q1 = tf.opacity_at(at(0.75 * t0 + 0.25 * t1)), q3 = tf.opacity_at(at(0.25 * t0 + 0.75 * t1));
          const double ext = mean_extinction(1.5 * q1 - 0.5 * q3, 1.5 * q3 - 0.5 * q1);
          if (!(ext > 0.0)) continue;
          const double alpha = -std::expm1(-(t1 - t0) * (s1 - s0) * ext / tf.unit_length);
          const double tm = 0.5 * (t0 + t1);
          glm::dvec3 color = tf.color_at(at(tm));
          if (frame.settings.shading.enabled) {
            const glm::dvec3 p = ray.entry + (s0 + tm * (s1 - s0)) * ray.dir;
            color = shade(color, normal_dir(vox, cell_of(p)), m.origin + p * m.spacing, view);
          }
          acc += (trans * alpha) * color;
          trans *= 1.0 - alpha;
        }
    }
    *samples = static_cast<std::uint32_t>(std::min<std::uint64_t>(ray.count + 1, UINT32_MAX));
    const glm::dvec3 bg = frame.settings.background;
    return {static_cast<float>(acc.r + trans * bg.r), static_cast<float>(acc.g + trans * bg.g),
            static_cast<float>(acc.b + trans * bg.b), static_cast<float>(1.0 - trans)};
  }

  // Blinn-Phong with a two-sided normal, the exponent taken with pow.
  glm::dvec3 shade(const glm::dvec3& color, const glm::dvec3& grad, const glm::dvec3& world,
                   const glm::dvec3& view) const {
    const Shading& sh = frame.settings.shading;
    double diffuse = 0.0, specular = 0.0;
    const double g2 = glm::dot(grad, grad);
    if (g2 > 1e-30) {
      const glm::dvec3 n = grad / std::sqrt(g2);
      glm::dvec3 l = frame.light_position - world;
      const double l2 = glm::dot(l, l);
      l = l2 > 0.0 ? l / std::sqrt(l2) : view;
      glm::dvec3 h = l + view;
      const double h2 = glm::dot(h, h);
      h = h2 > 0.0 ? h / std::sqrt(h2) : l;
      diffuse = std::abs(glm::dot(n, l));
      specular = std::pow(std::min(1.0, std::abs(glm::dot(n, h))), sh.shininess);
    }
    const double k = sh.ambient + sh.diffuse * diffuse, s = sh.specular * specular;
    return glm::min(glm::dvec3(1.0), (color * k + s) * sh.light_color);
  }
};

}  // namespace

Image reference_render(const FrameSetup& frame, const Volume& volume, int threads) {
  if (frame.blend != Blend::Composite) throw std::invalid_argument("the reference renders composite blending only");
  if (volume.dims != frame.meta.dims() || volume.type != frame.meta.type)
    throw std::invalid_argument("the reference's volume is not the one the frame was set up for");
  const Integrator integ(frame);
  Image img = frame_image(frame);
  const std::uint32_t n = frame.pixel_count();
  with_scalar_type(volume.type, [&](auto zero) {
    using T = decltype(zero);
    const Voxels<T> vox{reinterpret_cast<const T*>(volume.voxels.data()),
                        {volume.dims[0], volume.dims[1], volume.dims[2]}};
    for_pixel_chunks(n, threads, [&](std::uint32_t first, std::uint32_t count) {
      for (std::uint32_t i = first; i < first + count; ++i) img.pixels[i] = integ.pixel(vox, i, &img.cost[i]);
    });
  });
  return img;
}

}  // namespace vrc
