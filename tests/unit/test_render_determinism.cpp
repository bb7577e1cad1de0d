// Invariant 1: a pixel is a pure function of its inputs. However the image is
// split (ranges, order, threads, budgets) and whatever the brick size, the
// bytes are the same.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "common/render/ray_caster.h"
#include "tests/support/render_helpers.h"

using namespace vrc;

namespace {
constexpr int kW = 48, kH = 40;

Camera view(const VolumeMeta& m) {
  OrbitSpec o;
  o.azimuth_deg = 30;
  o.elevation_deg = 20;
  return orbit_camera(m, o, static_cast<double>(kW) / kH);
}

Image render(int brick_size, const RenderSettings& s, int threads, const TransferFunction& tf) {
  BrickedVolume vol = make_bricks(shepp_logan_volume(40), brick_size);
  const FrameSetup f(vol.meta, tf, s, view(vol.meta), kW, kH);
  return render_image(f, vol.bricks, threads);
}

TransferFunction tissue() { return load_transfer_function("ct-skin-bone"); }
}  // namespace

TEST_CASE("random disjoint ranges in random order give the same bytes as one range") {
  BrickedVolume vol = make_bricks(shepp_logan_volume(40), 8);
  const FrameSetup f(vol.meta, tissue(), RenderSettings{}, view(vol.meta), kW, kH);
  const Image whole = render_image(f, vol.bricks, 1);
  std::mt19937 rng(7);
  std::vector<std::uint32_t> cuts{0, f.pixel_count()};
  for (int i = 0; i < 25; ++i) cuts.push_back(rng() % f.pixel_count());
  std::sort(cuts.begin(), cuts.end());
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges;
  for (std::size_t i = 1; i < cuts.size(); ++i) ranges.emplace_back(cuts[i - 1], cuts[i] - cuts[i - 1]);
  std::shuffle(ranges.begin(), ranges.end(), rng);
  std::vector<PixelColor> pieced(f.pixel_count());
  std::vector<std::uint32_t> cost(f.pixel_count());
  for (auto [first, count] : ranges)
    render_pixels(f, vol.bricks, first, count, pieced.data() + first, cost.data() + first);
  CHECK(test::same_bytes(whole.pixels, pieced));
  CHECK(whole.cost == cost);
}

TEST_CASE("thread count and brick size do not change a byte") {
  for (bool pre : {false, true}) {
    RenderSettings s;
    s.preintegrate = pre;
    CAPTURE(pre);
    const Image ref = render(32, s, 1, tissue());
    for (int threads : {2, 3, 8}) CHECK(test::same_bytes(ref.pixels, render(32, s, threads, tissue()).pixels));
    for (int b : {1, 3, 7, 16, 64}) {
      CAPTURE(b);
      CHECK(test::same_bytes(ref.pixels, render(b, s, 2, tissue()).pixels));
    }
  }
}

TEST_CASE("with early termination off, skipping on gives the same bytes as skipping off") {
  // With pre-integration a step reaches into the neighbouring blocks (on
  // this small phantom at brick size 8 that leaves none to skip); at brick
  // size 2 and a step of 2.5 voxels it reaches two blocks.
  for (const auto& [preset, pre, brick] : {std::tuple{"ct-bone", false, 8},
                                           {"ct-skin-bone", false, 8},
                                           {"mip-grey", false, 8},
                                           {"ct-bone", true, 4},
                                           {"ct-skin-bone", true, 4},
                                           {"ct-skin-bone", true, 2}}) {
    RenderSettings on, off;
    on.early_termination = off.early_termination = 1.0;
    off.skip_empty = false;
    on.preintegrate = off.preintegrate = pre;
    if (brick == 2) on.step_mm = off.step_mm = 2.5;
    const auto tf = load_transfer_function(preset);
    const Image a = render(brick, on, 2, tf), b = render(brick, off, 2, tf);
    CAPTURE(preset);
    CAPTURE(pre);
    CAPTURE(brick);
    CHECK(test::same_bytes(a.pixels, b.pixels));
    std::uint64_t ca = 0, cb = 0;
    for (auto c : a.cost) ca += c;
    for (auto c : b.cost) cb += c;
    CHECK(ca < cb);  // skipping must actually save work
  }
}

TEST_CASE(
    "MinIP skips blocks no smaller than the ray's smallest value, and its bytes do not change; the average skips "
    "none") {
  for (const Blend blend : {Blend::Mip, Blend::MinIp, Blend::Average}) {
    RenderSettings on, off;
    on.blend = off.blend = blend;
    off.skip_empty = false;
    const auto tf = load_transfer_function("mip-grey");
    const Image a = render(8, on, 2, tf), b = render(8, off, 2, tf);
    CAPTURE(blend_name(blend));
    CHECK(test::same_bytes(a.pixels, b.pixels));
    std::uint64_t ca = 0, cb = 0;
    for (auto c : a.cost) ca += c;
    for (auto c : b.cost) cb += c;
    if (blend == Blend::Average) CHECK(ca == cb);
    else CHECK(ca < cb);
  }
}

TEST_CASE("a ray advanced in small budgets ends exactly as one advanced in one go, cost included") {
  BrickedVolume vol = make_bricks(shepp_logan_volume(40), 8);
  RenderSettings pre, minip, average;
  pre.preintegrate = true;
  minip.blend = Blend::MinIp;
  average.blend = Blend::Average;
  for (const auto& [preset, s] : {std::pair{"ct-skin-bone", RenderSettings{}},
                                  {"mip-grey", RenderSettings{}},
                                  {"ct-skin-bone", pre},
                                  {"mip-grey", minip},
                                  {"mip-grey", average}}) {
    const FrameSetup f(vol.meta, load_transfer_function(preset), s, view(vol.meta), kW, kH);
    for (std::uint32_t pixel : {0u, 20u * kW + 24u, 25u * kW + 10u, f.pixel_count() - 1}) {
      RayState whole, sliced;
      BrickId need = kNoBrick;
      begin_ray(whole, f, pixel);
      advance_ray(whole, f, vol.bricks, UINT32_MAX, &need);
      for (std::uint32_t budget : {1u, 2u, 7u, 64u}) {
        begin_ray(sliced, f, pixel);
        int calls = 0;
        while (advance_ray(sliced, f, vol.bricks, budget, &need) == RayStatus::OutOfBudget) ++calls;
        const PixelColor a = finish_ray(whole, f), b = finish_ray(sliced, f);
        CAPTURE(preset);
        CAPTURE(s.preintegrate);
        CAPTURE(pixel);
        CAPTURE(budget);
        CHECK(std::memcmp(&a, &b, sizeof a) == 0);
        CHECK(whole.cost == sliced.cost);
        if (whole.cost > 2 * budget + kRayBoxCost) CHECK(calls > 0);
      }
    }
  }
}

TEST_CASE("a ray stops at a brick it lacks and resumes to the same result once it has it") {
  BrickedVolume vol = make_bricks(shepp_logan_volume(40), 8);
  for (bool pre : {false, true}) {
    RenderSettings s;
    s.preintegrate = pre;
    CAPTURE(pre);
    const FrameSetup f(vol.meta, tissue(), s, view(vol.meta), kW, kH);
    const std::uint32_t pixel = 20u * kW + 24u;
    RayState ref, ray;
    BrickId need = kNoBrick;
    begin_ray(ref, f, pixel);
    REQUIRE(advance_ray(ref, f, vol.bricks, UINT32_MAX, &need) == RayStatus::Done);

    BrickSet partial(vol.bricks.capacity());  // starts empty, is handed bricks as the ray asks
    begin_ray(ray, f, pixel);
    int fetched = 0;
    RayStatus st;
    while ((st = advance_ray(ray, f, partial, UINT32_MAX, &need)) == RayStatus::NeedBrick) {
      REQUIRE(partial.find(need) == nullptr);
      CHECK_FALSE(f.brick_transparent(need));  // transparent bricks are never asked for
      partial.put(vol.bricks.get(need));
      ++fetched;
    }
    CHECK(st == RayStatus::Done);
    CHECK(fetched > 0);
    const PixelColor a = finish_ray(ref, f), b = finish_ray(ray, f);
    CHECK(std::memcmp(&a, &b, sizeof a) == 0);
    CHECK(ref.cost == ray.cost);
  }
}

TEST_CASE("integer voxels that hold their physical values give the bytes of the same values in float") {
  // The ray loop reads such voxels' blends as the values (march's Stored);
  // float voxels take value * scale + offset. Both must land on the same bits.
  const Volume ints = shepp_logan_volume(40);
  REQUIRE(ints.type == ScalarType::Int16);
  REQUIRE(ints.value_scale == 1.0);
  REQUIRE(ints.value_offset == 0.0);
  const Volume floats = function_volume(ints.dims, ints.spacing, ScalarType::Float32,
                                        [&](auto i, auto j, auto k) { return ints.value_at(i, j, k); });
  const BrickedVolume a = make_bricks(Volume(ints), 16), b = make_bricks(Volume(floats), 16);
  for (bool shading : {true, false}) {
    RenderSettings s;
    s.shading.enabled = shading;
    const FrameSetup fa(a.meta, tissue(), s, view(a.meta), kW, kH), fb(b.meta, tissue(), s, view(b.meta), kW, kH);
    const Image ia = render_image(fa, a.bricks, 1), ib = render_image(fb, b.bricks, 1);
    CAPTURE(shading);
    CHECK(test::same_bytes(ia.pixels, ib.pixels));
    CHECK(ia.cost == ib.cost);
  }
}
