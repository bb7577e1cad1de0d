// Image sizes at the extremes: one pixel, and more slaves and ray processes
// than pixels in the cluster (the virtual-clock harness).
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"
#include "tests/support/extreme_helpers.h"

using namespace vrc;

TEST_CASE("a 1x1 image is the one ray through the view's centre, in either projection") {
  const BrickedVolume vol = make_bricks(constant_volume({10, 7, 5}, {1, 1, 1}, 5.0f), 4);
  for (const Projection p : {Projection::Perspective, Projection::Orthographic})
    for (double az : {0.0, 90.0}) {
      OrbitSpec o;
      o.azimuth_deg = az;
      o.projection = p;
      const Camera cam = orbit_camera(vol.meta, o, 1.0);
      const auto r = test::check_homogeneous(vol, cam, 1, 1, 0.1);
      CHECK(r.hits == 1);
      CHECK(r.max_error < 1e-6);
      // Azimuth 0 looks along +y through the centre: the depth is the y extent, 7 mm; azimuth 90 along x, 10 mm.
      const FrameSetup f(vol.meta, test::constant_tf(test::kRgb, 0.1), test::unshaded_exact(), cam, 1, 1);
      CHECK(test::render_checked(f, vol.bricks, 1).pixels[0].a ==
            doctest::Approx(test::beer_lambert_opacity(0.1, 1.0, az == 0.0 ? 7.0L : 10.0L)).epsilon(1e-6));
    }
}

TEST_CASE("more slaves and processes than pixels: 1x1 on 6 slaves, 2x1 on 5 with 1 process, every frame exact") {
  const auto vol = test::shared_phantom(24, 8);
  for (const auto& [w, h, slaves, processes] : {std::tuple{1u, 1u, 6, 40u}, {2u, 1u, 5, 1u}, {1u, 3u, 4, 40u}}) {
    CAPTURE(w);
    CAPTURE(h);
    CAPTURE(slaves);
    CAPTURE(processes);
    const auto job = test::orbit_job("phantom", "ct-skin-bone", w, h, {0.0, 10.0, 20.0});
    test::SimOptions o;
    o.processes = processes;
    test::ClusterSim sim(slaves, o, [vol](const master::DatasetRequest&) { return vol; });
    sim.submit(job);
    REQUIRE(sim.run());
    REQUIRE(sim.done_);
    REQUIRE(sim.frames.size() == 3);
    for (std::size_t f = 0; f < 3; ++f) {
      CAPTURE(f);
      const std::vector<PixelColor> ref = test::reference_frame(*vol, job, f);
      CHECK(test::invalid_pixel(ref).empty());
      CHECK(test::same_colors(sim.frames[f].colors, ref));
      const auto stats = nlohmann::json::parse(sim.frames[f].stats_json);
      REQUIRE(stats["slaves"].size() == static_cast<std::size_t>(slaves));
      std::uint32_t assigned = 0, computed = 0;
      int idle = 0;
      for (const auto& s : stats["slaves"]) {
        assigned += s["assigned"].get<std::uint32_t>();
        computed += s["computed"].get<std::uint32_t>();
        idle += s["computed"] == 0;
      }
      CHECK(assigned == w * h);
      CHECK(computed == w * h);
      CHECK(idle >= slaves - static_cast<int>(w * h));  // a pixel is computed once, so most slaves have none
    }
  }
}

TEST_CASE("a job whose step is too fine for its volume is refused with the reason; the master goes on") {
  const auto vol = test::shared_phantom(24, 8);
  auto job = test::orbit_job("phantom", "ct-skin-bone", 4, 4, {0.0});
  job.settings.step_mm = 1e-9;
  test::ClusterSim sim(2, test::SimOptions{}, [vol](const master::DatasetRequest&) { return vol; });
  sim.submit(job);
  REQUIRE(sim.run());
  REQUIRE(sim.failed_);
  const auto* rejected = std::get_if<proto::JobRejected>(&sim.to_client.back());
  REQUIRE(rejected);
  CHECK(rejected->reason.find("too small for this volume") != std::string::npos);
  sim.failed_ = false;
  job.settings.step_mm = 0.0;
  sim.submit(job);
  REQUIRE(sim.run());
  CHECK(sim.done_);
  CHECK(test::same_colors(sim.frames.at(0).colors, test::reference_frame(*vol, job, 0)));
}
