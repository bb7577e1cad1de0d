// Frames a hostile or broken peer might send: random bytes, and real
// encodings of every message type with bytes overwritten, cut short or
// lengthened. Deterministic for a seed.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "common/volume/synthetic_volumes.h"
#include "proto/codec.h"
#include "proto/convert.h"

namespace vrc::test {

// One real message of every type, with contents like a run's (a job that
// names no dataset the master has, so no mutation of it is a job to run).
inline std::vector<std::string> message_seeds() {
  using namespace proto;
  const BrickedVolume vol = make_bricks(shepp_logan_volume(12), 8);
  SubmitJob job;
  job.volume = "flood/no-such-volume.nrrd";
  job.tf_json = R"({"color": [[0, 1, 1, 1]], "opacity": [[0, 0], [100, 1]]})";
  job.azimuths_deg = {0, 5};
  job.pixel_format = 1;  // float RGBA: 16 bytes a pixel below
  VoxelData brick = to_voxel_data(*vol.bricks.find(0), vol.meta.content_hash);
  brick.job = 1;
  brick.frame = 1;
  const Message all[] = {Hello{"zz", "tcp://127.0.0.1:1", 4},
                         Welcome{3, 1000, 3},
                         Heartbeat{},
                         job,
                         JobAccepted{1, 2, 2},
                         JobRejected{"no"},
                         FrameDelivery{1, 1, 2, 1, 1, {{0, 1, 0}, {1, 1, 1}}, "{}"},
                         JobDone{1, 2},
                         JobFailed{1, "lost", 1},
                         JobSetup{1, to_msg(vol.meta), job.tf_json, SettingsMsg{}, 8, 8, 4, 10, 1},
                         NewComputation{1,
                                        1,
                                        CameraMsg{{0, -50, 0}, {0, 0, 0}, {0, 0, 1}, 30, 0, 1},
                                        {0, 32},
                                        {{1, "tcp://h:1", "s1"}, {2, "tcp://h:2", "s2"}},
                                        1,
                                        0,
                                        {}},
                         FrameEnd{1, 1},
                         VoxelRequest{1, 1, vol.meta.content_hash, 0, 0, 1, 1},
                         brick,
                         HelpOffer{1, 1, 1},
                         HelpReply{1, 1, 1, true, {0, 16}},
                         NotifyWork{1, 1, 1},
                         ComputationResult{1, 1, 1, {{0, 2}}, std::vector<char>(32), 2, std::vector<char>(4)},
                         FrameStats{1, 1, 1, SlaveFrameStats{}, {0, 1}},
                         ErrorMsg{"job 1: no"},
                         JobEnded{1},
                         DealReceived{1, 1, 4096}};
  std::vector<std::string> out;
  for (const Message& m : all) out.push_back(encode(m));
  return out;
}

inline std::vector<std::string> hostile_frames(std::size_t n, std::uint32_t seed) {
  const std::vector<std::string> seeds = message_seeds();
  std::mt19937 rng(seed);
  auto below = [&](std::size_t k) { return static_cast<std::size_t>(rng() % k); };
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) {
    std::string f;
    if (below(6) == 0) {
      f.resize(below(300));
      for (char& c : f) c = static_cast<char>(rng());
    } else {
      f = seeds[below(seeds.size())];
      for (std::size_t k = 1 + below(8); k > 0; --k) f[below(f.size())] = static_cast<char>(rng());
      if (below(4) == 0) f.resize(below(f.size()));
      if (below(8) == 0) f += std::string(1 + below(16), static_cast<char>(rng()));
    }
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace vrc::test
