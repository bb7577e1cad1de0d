// The real master and slave state machines, many nodes, no sockets, a
// virtual clock: the cluster's frames must equal single-process renders byte
// for byte, and the paper's mechanisms must show up.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "cluster_helpers.h"
#include "cluster_sim.h"

using namespace vrc;

namespace {
master::VolumeLoader loader_of(std::shared_ptr<const BrickedVolume> v) {
  return [v](const std::string&, int) { return v; };
}
}  // namespace

TEST_CASE("cluster frames equal single-process renders, for several slave and process counts, with reordering") {
  const auto vol = test::shared_phantom(40, 8);
  const auto job = test::orbit_job("phantom", "ct-skin-bone", 48, 40, {0.0, 5.0, 10.0});
  std::vector<std::vector<PixelColor>> refs;
  for (std::size_t f = 0; f < job.azimuths_deg.size(); ++f) refs.push_back(test::reference_frame(*vol, job, f));
  for (int slaves : {1, 2, 3, 5}) {
    for (std::uint32_t processes : {1u, 4u, 40u}) {
      test::SimOptions o;
      o.processes = processes;
      o.jitter_s = 0.004;
      o.seed = static_cast<std::uint64_t>(slaves * 100 + processes);
      test::ClusterSim sim(slaves, o, loader_of(vol));
      sim.submit(job);
      REQUIRE(sim.run());
      CAPTURE(slaves); CAPTURE(processes);
      REQUIRE(sim.done_);
      REQUIRE(sim.frames.size() == 3);
      for (std::size_t f = 0; f < 3; ++f) CHECK(test::same_colors(sim.frames[f].colors, refs[f]));
    }
  }
}
