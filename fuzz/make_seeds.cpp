// Writes the fuzzers' seed corpora from real encodings: every message of a
// simulated cluster run (the real master and slave state machines, the real
// codec; tests/support/cluster_sim.h) and volume files of every format
// (tests/support/volume_files.h). Usage: make_seeds OUT_DIR; writes OUT_DIR/decode,
// OUT_DIR/master, OUT_DIR/slave, OUT_DIR/client and OUT_DIR/volume.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

#include "client_job.h"
#include "common/volume/volume_formats.h"
#include "frames.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"
#include "tests/support/volume_files.h"

using namespace vrc;
namespace fs = std::filesystem;

namespace {

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string as_string(const std::vector<std::byte>& b) {
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

// The messages the master, slave s0 and the client received in one orbit, as frames.
struct Recording {
  std::string to_master, to_slave, to_client;
  double master_last = 0, slave_last = 0, client_last = 0;
  std::map<std::uint8_t, int> per_type;  // first byte of the type number -> seeds written
};

std::uint8_t ticks(double dt) { return static_cast<std::uint8_t>(std::clamp(std::lround(dt / 0.01), 0L, 255L)); }

void record_run(const fs::path& out, int run, std::vector<double> azimuths, std::uint32_t w, std::uint32_t h) {
  const auto vol = test::shared_phantom(16, 8);
  test::ClusterSim sim(2, {}, [vol](const master::DatasetRequest&) { return vol; });
  Recording r;
  sim.on_post = [&](int dest, const std::string& from, const std::string& bytes) {
    const auto type = static_cast<std::uint8_t>(bytes.size() > 2 ? bytes[2] : 0);
    if (r.per_type[type]++ < 3)
      write(out / "decode",
            "run" + std::to_string(run) + "_" + std::to_string(bytes.size()) + "_" + std::to_string(type), bytes);
    if (dest == -1) {
      const std::uint8_t who = from == "client" ? 0 : from == "s0" ? 1 : 2;
      fuzz::append_frame(r.to_master, who, ticks(sim.now() - r.master_last), bytes);
      r.master_last = sim.now();
    } else if (dest == 0) {
      // A neighbour's frames carry its index above the link bit: its connection's name.
      const auto who = static_cast<std::uint8_t>(from == "master" ? 0 : 1 | (std::stoi(from.substr(1)) << 1));
      fuzz::append_frame(r.to_slave, who, ticks(sim.now() - r.slave_last), bytes);
      r.slave_last = sim.now();
    }
  };
  sim.on_to_client = [&](const proto::Message& m) {
    fuzz::append_frame(r.to_client, 0, ticks(sim.now() - r.client_last), proto::encode(m));
    r.client_last = sim.now();
  };
  auto job = test::orbit_job("phantom", "ct-bone", w, h, std::move(azimuths));
  // fuzz_client submits the job of its seeds; other runs' would not fit it.
  const proto::SubmitJob client_job = fuzz::client_seed_job();
  const bool for_client = job.width == client_job.width && job.height == client_job.height &&
                          job.azimuths_deg == client_job.azimuths_deg && job.pixel_format == client_job.pixel_format;
  sim.submit(job);
  if (!sim.run() || !sim.done_) throw std::runtime_error("the simulated run did not finish");
  write(out / "master", "run" + std::to_string(run), r.to_master);
  write(out / "slave", "run" + std::to_string(run), r.to_slave);
  if (for_client) write(out / "client", "run" + std::to_string(run), r.to_client);
}

// The first byte picks the file's suffix, as fuzz_volume.cpp reads it: its index in volume_suffixes().
std::string as(std::string_view suffix, const std::string& file) {
  const auto all = volume_suffixes();
  const auto it = std::find(all.begin(), all.end(), suffix);
  if (it == all.end()) throw std::logic_error("no volume format has the suffix " + std::string(suffix));
  return static_cast<char>(it - all.begin()) + file;
}

void volume_seeds(const fs::path& out) {
  const test::Sample s = test::make_sample(ScalarType::Int16);
  const test::Layout raw{}, gz{.compressed = true}, big{.big_endian = true};
  write(out, "nrrd_raw", as(".nrrd", test::nrrd_header(s, raw) + "\n" + as_string(test::payload(s, raw, true))));
  write(out, "nrrd_gzip", as(".nrrd", test::nrrd_header(s, gz) + "\n" + as_string(test::payload(s, gz, true))));
  write(out, "nrrd_big", as(".nrrd", test::nrrd_header(s, big) + "\n" + as_string(test::payload(s, big, true))));
  write(out, "nhdr_self", as(".nhdr", test::nrrd_header(s, raw, "in.nhdr")));
  const auto zlib = test::payload(s, gz, false);
  write(out, "mha_raw", as(".mha", test::metaimage_header(s, raw, "LOCAL") + as_string(test::payload(s, raw, false))));
  write(out, "mha_zlib", as(".mha", test::metaimage_header(s, gz, "LOCAL", zlib.size()) + as_string(zlib)));
  write(out, "mhd_self", as(".mhd", test::metaimage_header(s, raw, "in.mhd")));
  std::vector<std::byte> nii = test::nifti_header(s, false, {2.0f, -5.0f});
  const auto voxels = test::voxel_bytes(s, false);
  nii.insert(nii.end(), voxels.begin(), voxels.end());
  write(out, "nii", as(".nii", as_string(nii)));
  write(out, "nii_gz", as(".nii.gz", as_string(test::compress(nii, true))));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out = argv[1];
  const proto::SubmitJob client_job = fuzz::client_seed_job();
  record_run(out, 1, client_job.azimuths_deg, client_job.width, client_job.height);
  record_run(out, 2, {90.0}, 5, 3);
  volume_seeds(out / "volume");
  return 0;
}
