// "Leave out what a scene does not need", measured: a transfer function that
// hides half the volume makes the frame cheaper and moves fewer bricks, in the
// renderer's counters and in the cluster's statistics, and the counters of the
// cluster add up to those of the single-process render of the same frame.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "common/render/ray_caster.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"
#include "tests/support/extreme_helpers.h"

using namespace vrc;

namespace {
// 33^3 voxels, bricks of 8: 4 x 4 x 4 bricks. Voxels x <= 16 hold about 200,
// the rest about 1000, so the cells of bricks x = 0 and 1 (cells 0..15, voxels
// 0..16) see only the low values: half the bricks.
std::shared_ptr<const BrickedVolume> halves() {
  return std::make_shared<const BrickedVolume>(make_bricks(function_volume({33, 33, 33}, {1, 1, 1}, ScalarType::Int16,
                                                                           [](auto i, auto j, auto k) {
                                                                             return (i <= 16 ? 200.0 : 1000.0) +
                                                                                    static_cast<double>((j + k) % 7);
                                                                           }),
                                                           8));
}

TransferFunction tf_of(double lo_alpha, double hi_alpha) {
  TransferFunction tf;
  tf.name = "halves";
  tf.color = {{0, {0.9, 0.7, 0.5}}};
  tf.opacity = {{590, lo_alpha}, {600, hi_alpha}};
  return tf;
}
const TransferFunction kShowAll = tf_of(0.02, 0.02), kHideLow = tf_of(0.0, 0.02);

Camera view(const VolumeMeta& m, double azimuth) {
  OrbitSpec o;
  o.azimuth_deg = azimuth;
  o.elevation_deg = 20;
  return orbit_camera(m, o, 48.0 / 40.0);
}

struct Frame {
  Image image;
  RenderCounters counters;
  std::uint32_t transparent_bricks;
};
Frame render(const BrickedVolume& vol, const TransferFunction& tf, const RenderSettings& s, double azimuth = 30) {
  const FrameSetup f(vol.meta, tf, s, view(vol.meta, azimuth), 48, 40);
  Frame out;
  out.image = test::render_checked(f, vol.bricks, 2, &out.counters);
  out.transparent_bricks = f.transparent_bricks();
  return out;
}
}  // namespace

TEST_CASE("a transfer function that hides half the volume: half the bricks skipped and unread, a cheaper frame") {
  const auto vol = halves();
  const std::uint32_t bricks = vol->meta.grid.brick_count();
  const Frame all = render(*vol, kShowAll, RenderSettings{}), half = render(*vol, kHideLow, RenderSettings{});
  CHECK(all.transparent_bricks == 0);
  CHECK(half.transparent_bricks == bricks / 2);
  CHECK(all.counters.bricks_read == bricks);  // the whole volume is in view
  CHECK(half.counters.bricks_read == bricks / 2);
  CHECK(half.counters.samples < 0.6 * all.counters.samples);
  CHECK(half.counters.samples_skipped > 0);  // rays that cross both halves jump over the hidden one
  CHECK(all.counters.samples_skipped == 0);
  CHECK(half.counters.cost < 0.7 * all.counters.cost);
  // What is left out is not seen: along z, rays over the low half are background, over the high half Beer-Lambert.
  Camera down;
  down.projection = Projection::Orthographic;
  down.center = volume_center(vol->meta);
  down.eye = down.center - glm::dvec3{0, 0, 100};
  down.up = {0, 1, 0};
  down.ortho_height = 32;
  const FrameSetup f(vol->meta, kHideLow, test::unshaded_exact(), down, 32, 32);
  const Image img = test::render_checked(f, vol->bricks, 2);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const double i = f.rays.ray(x, y).origin.x;
      if (i < 15.5) CHECK(img.pixels[y * 32 + x].a == 0.0f);
      if (i > 17.5)
        CHECK(img.pixels[y * 32 + x].a == doctest::Approx(test::beer_lambert_opacity(0.02, 1, 33.0L)).epsilon(1e-6));
    }
}

TEST_CASE(
    "samples saved by early termination: taken + skipped + saved is every sample position of every ray that enters a "
    "block") {
  const auto vol = halves();
  const TransferFunction dense = tf_of(0.6, 0.6);
  RenderSettings on, off;
  off.early_termination = 1.0;
  for (const TransferFunction* tf : {&dense, &kHideLow}) {
    const Frame a = render(*vol, *tf, on), b = render(*vol, *tf, off);
    CHECK(b.counters.samples_terminated == 0);
    CHECK(a.counters.samples + a.counters.samples_skipped + a.counters.samples_terminated ==
          b.counters.samples + b.counters.samples_skipped);
    if (tf == &dense) {
      CHECK(a.counters.samples_terminated > 2 * a.counters.samples);  // most of each ray is never sampled
      CHECK(a.counters.cost < b.counters.cost / 2);
    }
  }
}

namespace {
struct ClusterFrame {
  nlohmann::json stats;
  std::uint64_t cost = 0, samples = 0, skipped = 0, saved = 0, blocks_skipped = 0;
  std::uint64_t bricks_moved = 0;  // dealt by the master, fetched from it, or moved and copied between slaves
  std::uint64_t bytes = 0;         // of bricks received by slaves, dealt ones included
  std::uint64_t requests = 0;
  bool exact = true;  // the frame is the single-process render, byte for byte
};

std::vector<ClusterFrame> run_cluster(std::shared_ptr<const BrickedVolume> vol, const TransferFunction& tf) {
  proto::SubmitJob job = test::orbit_job("halves", "ct-bone", 48, 40, {30.0, 40.0}, 20.0);
  job.tf_json = to_json(tf).dump();
  job.brick_size = 8;
  test::ClusterSim sim(3, test::SimOptions{}, [vol](const master::DatasetRequest&) { return vol; });
  sim.submit(job);
  REQUIRE(sim.run());
  REQUIRE(sim.done_);
  std::vector<ClusterFrame> out;
  for (std::size_t f = 0; f < sim.frames.size(); ++f) {
    ClusterFrame c;
    c.stats = nlohmann::json::parse(sim.frames[f].stats_json);
    c.bricks_moved = c.stats["bricks_dealt"].get<std::uint64_t>();
    c.bytes = c.stats["bytes_dealt"].get<std::uint64_t>();
    for (const auto& s : c.stats["slaves"]) {
      c.cost += s["cost"].get<std::uint64_t>();
      c.samples += s["samples"].get<std::uint64_t>();
      c.skipped += s["samples_skipped"].get<std::uint64_t>();
      c.saved += s["samples_saved_by_termination"].get<std::uint64_t>();
      c.blocks_skipped += s["block_visits_skipped"].get<std::uint64_t>();
      c.bricks_moved += s["bricks_from_master"].get<std::uint64_t>() + s["bricks_moved_out"].get<std::uint64_t>() +
                        s["bricks_copied_out"].get<std::uint64_t>();
      c.bytes += s["bytes_received"].get<std::uint64_t>();
      c.requests += s["voxel_requests_sent"].get<std::uint64_t>();
    }
    const std::vector<PixelColor> ref = test::reference_frame(*vol, job, f);
    CHECK(test::invalid_pixel(ref).empty());
    c.exact = test::same_colors(sim.frames[f].colors, ref);
    out.push_back(std::move(c));
  }
  return out;
}
}  // namespace

TEST_CASE(
    "the cluster: hiding half the volume moves fewer bricks and costs less, and its counters add up to the "
    "renderer's") {
  const auto vol = halves();
  const auto all = run_cluster(vol, kShowAll), half = run_cluster(vol, kHideLow);
  REQUIRE(all.size() == 2);
  REQUIRE(half.size() == 2);
  const std::uint32_t bricks = vol->meta.grid.brick_count();
  for (std::size_t f = 0; f < 2; ++f) {
    CAPTURE(f);
    CHECK(all[f].exact);
    CHECK(half[f].exact);
    CHECK(all[f].stats["bricks_transparent"] == 0);
    CHECK(half[f].stats["bricks_transparent"] == bricks / 2);
    // No slave ever held a brick the transfer function hides.
    CHECK(half[f].stats["bricks_on_no_slave"].get<std::uint32_t>() >= bricks / 2);
    CHECK(all[f].stats["bricks_on_no_slave"] == 0);
    CHECK(half[f].cost < 0.7 * all[f].cost);
    // The slaves' counters add up to the single-process render of the frame.
    const Frame ref = render(*vol, kHideLow, RenderSettings{}, f == 0 ? 30.0 : 40.0);
    CHECK(half[f].cost == ref.counters.cost);
    CHECK(half[f].samples == ref.counters.samples);
    CHECK(half[f].skipped == ref.counters.samples_skipped);
    CHECK(half[f].saved == ref.counters.samples_terminated);
    CHECK(half[f].blocks_skipped == ref.counters.blocks_skipped);
  }
  // Frame 1 deals the bricks out; the hidden half is never dealt nor fetched.
  CHECK(all[0].stats["bricks_dealt"].get<std::uint32_t>() == bricks);
  CHECK(half[0].stats["bricks_dealt"].get<std::uint32_t>() == bricks / 2);
  CHECK(half[0].bricks_moved + half[1].bricks_moved < all[0].bricks_moved + all[1].bricks_moved);
  CHECK(half[0].bytes + half[1].bytes < 0.6 * (all[0].bytes + all[1].bytes));
}

TEST_CASE(
    "the cluster with an all-clear transfer function: the background, no brick dealt, requested or moved, no sample") {
  const auto vol = halves();
  const auto clear = run_cluster(vol, tf_of(0.0, 0.0));
  for (const auto& c : clear) {
    CHECK(c.exact);
    CHECK(c.bricks_moved == 0);
    CHECK(c.bytes == 0);
    CHECK(c.requests == 0);
    CHECK(c.samples == 0);
    CHECK(c.skipped == 0);  // no block is visible, so no ray enters one (ray_footprint.h)
    CHECK(c.stats["bricks_on_no_slave"] == vol->meta.grid.brick_count());
  }
}
