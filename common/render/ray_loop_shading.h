// Shading a ray's visible samples: Blinn-Phong, four samples to a register with SSE2.
// Part of the ray loop (ray_caster.cpp), not a header of its own: the loop
// includes it inside its CPU variant's namespace, after the standard headers
// and the VRC_* macros, once in each build (ray_loop.h).
#pragma once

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
