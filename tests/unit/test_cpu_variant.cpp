// The ray loop's CPU variants (cpu_variant.h) render the same bytes: the
// x86-64-v3 build against the baseline build, in one process, on CT-like
// volumes of every scalar type the fast paths treat apart, for every mode of
// the loop.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "common/render/cpu_variant.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {

// A head in pseudo-HU: air -1000, a skull shell about 1000, soft tissue
// around 40 with a ripple (so that gradients vary), a dense core, and specks
// of bone in one tissue voxel of 29: runs of transparent samples broken by
// lone visible ones, which the wide transparent-cell scan must not jump.
double head(std::int64_t i, std::int64_t j, std::int64_t k, std::int64_t n) {
  const double c = 0.5 * static_cast<double>(n - 1);
  const double x = (i - c) / c, y = (j - c) / c, z = (k - c) / (0.8 * c);
  const double r = std::sqrt(x * x + y * y + z * z);
  if (r > 0.92) return -1000.0;
  if (r > 0.8) return 900.0 + 150.0 * std::sin(7.0 * x + 3.0 * z);
  if (r < 0.3) return 440.0;
  if ((i * 7919 + j * 104729 + k * 1299709) % 29 == 0) return 320.0;
  return 40.0 + 30.0 * std::sin(11.0 * x) * std::cos(9.0 * y + 2.0 * z);
}

BrickedVolume ct_like(ScalarType type, int brick) {
  constexpr std::int64_t n = 40;
  // Unsigned types hold HU + 1024, as CT scanners store them, 8 bits a tenth
  // of that: the value scale and offset give back HU.
  const bool is_unsigned = type == ScalarType::UInt16 || type == ScalarType::UInt8;
  const double scale = type == ScalarType::UInt8 ? 10.0 : 1.0, offset = is_unsigned ? -1024.0 : 0.0;
  Volume v = function_volume({n, n, n - 6}, {0.9, 0.9, 1.4}, type, [&](std::int64_t i, std::int64_t j, std::int64_t k) {
    return (head(i, j, k, n) - offset) / scale;
  });
  v.value_scale = scale;
  v.value_offset = offset;
  return make_bricks(std::move(v), brick);
}

struct Config {
  const char* name;
  const char* tf;
  RenderSettings settings;
  bool ortho = false;
};

std::vector<Config> configs() {
  std::vector<Config> all;
  RenderSettings shaded;
  all.push_back({"shaded", "ct-skin-bone", shaded});
  RenderSettings flat;
  flat.shading.enabled = false;
  all.push_back({"unshaded", "ct-skin-bone", flat});
  RenderSettings mip;
  mip.blend = Blend::Mip;
  all.push_back({"mip", "mip-grey", mip});
  RenderSettings minip;
  minip.blend = Blend::MinIp;
  all.push_back({"minip", "mip-grey", minip});
  RenderSettings average;
  average.blend = Blend::Average;
  all.push_back({"average", "mip-grey", average});
  RenderSettings pre;
  pre.preintegrate = true;
  all.push_back({"pre-integrated", "ct-skin-bone", pre});
  RenderSettings pre_flat = pre;
  pre_flat.shading.enabled = false;
  all.push_back({"pre-integrated unshaded", "ct-bone", pre_flat});
  all.push_back({"orthographic", "ct-bone", shaded, true});
  RenderSettings light = shaded;
  light.shading.light_position = glm::dvec3(-80.0, 120.0, 90.0);
  all.push_back({"light off the eye", "ct-skin-bone", light});
  RenderSettings pre_light = pre;
  pre_light.shading.light_position = glm::dvec3(60.0, -50.0, 140.0);
  all.push_back({"pre-integrated, light off the eye", "ct-bone", pre_light});
  RenderSettings exact = shaded;
  exact.early_termination = 1.0;
  exact.step_mm = 0.31;
  all.push_back({"no early termination, odd step", "ct-skin-bone", exact});
  return all;
}

struct Rendered {
  Image image;
  RenderCounters counters;
};

Rendered render(CpuVariant v, const BrickedVolume& vol, const Config& c) {
  REQUIRE(set_ray_cpu_variant(v));
  REQUIRE(ray_cpu_variant() == v);
  Camera cam;
  if (c.ortho) {
    cam = test::ortho_along_x(vol.meta);
    cam.ortho_height = 2.2 * volume_radius(vol.meta);
  } else {
    OrbitSpec o;
    o.azimuth_deg = 35;
    o.elevation_deg = 25;
    cam = orbit_camera(vol.meta, o, 64.0 / 48.0);
  }
  const FrameSetup f(vol.meta, load_transfer_function(c.tf), c.settings, cam, 64, 48);
  Rendered r;
  r.image = render_image(f, vol.bricks, 2, &r.counters);
  return r;
}

// Puts the variant the process chose back when a test case ends.
struct RestoreVariant {
  CpuVariant was = ray_cpu_variant();
  ~RestoreVariant() { set_ray_cpu_variant(was); }
};

}  // namespace

TEST_CASE("VRC_CPU picks the variant, and a name the CPU cannot follow gives the baseline with a reason") {
  CHECK(choose_cpu_variant(nullptr, true).variant == CpuVariant::X86_64_V3);
  CHECK(choose_cpu_variant(nullptr, false).variant == CpuVariant::Baseline);
  CHECK(choose_cpu_variant("", true).variant == CpuVariant::X86_64_V3);
  CHECK(choose_cpu_variant("auto", true).variant == CpuVariant::X86_64_V3);
  CHECK(choose_cpu_variant("auto", true).problem.empty());
  CHECK(choose_cpu_variant("baseline", true).variant == CpuVariant::Baseline);
  CHECK(choose_cpu_variant("baseline", true).problem.empty());
  CHECK(choose_cpu_variant("x86-64-v3", true).variant == CpuVariant::X86_64_V3);
  const CpuChoice lacking = choose_cpu_variant("x86-64-v3", false);
  CHECK(lacking.variant == CpuVariant::Baseline);
  CHECK(lacking.problem.find("lacks AVX2") != std::string::npos);
  const CpuChoice unknown = choose_cpu_variant("avx512", true);
  CHECK(unknown.variant == CpuVariant::Baseline);
  CHECK(unknown.problem == "VRC_CPU=avx512: not one of auto, baseline, x86-64-v3");
  CHECK(std::string(cpu_variant_name(CpuVariant::Baseline)) == "baseline");
  CHECK(std::string(cpu_variant_name(CpuVariant::X86_64_V3)) == "x86-64-v3");
}

TEST_CASE("the x86-64-v3 ray loop gives the baseline's bytes, costs and counters") {
  RestoreVariant restore;
  const bool v3 = cpu_supports(CpuVariant::X86_64_V3);
  if (!v3) {
    MESSAGE("this CPU lacks x86-64-v3 (AVX2 ...): only the baseline variant is tested");
    CHECK_FALSE(set_ray_cpu_variant(CpuVariant::X86_64_V3));
    CHECK(ray_cpu_variant() == CpuVariant::Baseline);
  }
  for (const auto& [type, brick] : {std::pair{ScalarType::Int16, 8},
                                    {ScalarType::UInt16, 16},
                                    {ScalarType::Int16, 7},
                                    {ScalarType::UInt8, 8},
                                    {ScalarType::Float32, 8}}) {
    const BrickedVolume vol = ct_like(type, brick);
    for (const Config& c : configs()) {
      CAPTURE(scalar_name(type));
      CAPTURE(brick);
      CAPTURE(c.name);
      const Rendered base = render(CpuVariant::Baseline, vol, c);
      REQUIRE(base.counters.samples > 0);
      CHECK(std::count_if(base.image.pixels.begin(), base.image.pixels.end(),
                          [](const PixelColor& p) { return p.a > 0.05f; }) > 200);  // the head is in view
      if (!c.settings.blend) CHECK(base.counters.blocks_skipped > 0);
      if (!v3) continue;
      const Rendered fast = render(CpuVariant::X86_64_V3, vol, c);
      CHECK(test::same_bytes(base.image.pixels, fast.image.pixels));
      CHECK(base.image.cost == fast.image.cost);
      CHECK(base.counters.samples == fast.counters.samples);
      CHECK(base.counters.samples_skipped == fast.counters.samples_skipped);
      CHECK(base.counters.samples_terminated == fast.counters.samples_terminated);
      CHECK(base.counters.blocks_skipped == fast.counters.blocks_skipped);
      CHECK(base.counters.cost == fast.counters.cost);
      CHECK(base.counters.bricks_read == fast.counters.bricks_read);
    }
  }
}
