// What the integration tests share: the phantom every test renders, `vrc`
// run as a child, and the check that an orbit's output equals `vrc render` of
// each frame (the bytes, every pixel counted once, the stats).
#pragma once

#include <doctest/doctest.h>

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <utility>

#include "client/ownership_image.h"
#include "common/image/image_read.h"
#include "common/volume/synthetic_volumes.h"
#include "tests/support/integration_files.h"
#include "tests/support/integration_process.h"

namespace vrc::test {

inline constexpr int kWidth = 64, kHeight = 48;
inline constexpr double kElevation = 15.0;
inline const std::string kSize = "64x48";
inline const std::string kTf = "ct-bone";

// The phantom every test renders, written once.
inline const std::string& phantom_path() {
  static ScratchDir dir("integration-data");
  static const std::string path = [] {
    const std::string p = dir.file("phantom.nrrd");
    write_attached_nrrd(p, shepp_logan_volume(48));
    return p;
  }();
  return path;
}

inline std::string describe(const ProcessResult& r) {
  return fmt::format("exit {} signal {}{} after {:.2f} s\n--- stdout\n{}--- stderr\n{}", r.exit_code, r.signal,
                     r.timed_out ? " (timed out)" : "", r.seconds, r.out, r.err);
}

inline ProcessResult run_vrc(std::vector<std::string> args, double timeout_s = 60) {
  args.insert(args.begin(), VRC_BIN);
  return run(std::move(args), timeout_s);
}

// `vrc render <volume> <flags> --out <a .png or .exr>`, rendered once per
// volume, flags and extension: the image a cluster frame must equal. A PNG
// comes with its weight image, <path>.weights.png.
inline std::string reference_image(const std::string& volume, const std::vector<std::string>& flags,
                                   const std::string& ext) {
  static ScratchDir dir("integration-ref");
  static std::map<std::vector<std::string>, std::string> cache;
  std::vector<std::string> args{"render", volume};
  args.insert(args.end(), flags.begin(), flags.end());
  args.push_back(ext);
  if (auto it = cache.find(args); it != cache.end()) return it->second;
  const std::string out = dir.file(fmt::format("ref_{}.{}", cache.size(), ext));
  std::vector<std::string> with_out(args.begin(), args.end() - 1);
  with_out.insert(with_out.end(), {"--out", out});
  if (ext == "png") with_out.insert(with_out.end(), {"--weights", out + ".weights.png"});
  const ProcessResult r = run_vrc(with_out);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  return cache[args] = out;
}

// The bytes of its PNG, which a cluster frame_NNNN.png must equal.
inline const std::vector<char>& reference_png(const std::string& volume, const std::vector<std::string>& flags) {
  static std::map<std::string, std::vector<char>> bytes;
  const std::string path = reference_image(volume, flags, "png");
  if (auto it = bytes.find(path); it != bytes.end()) return it->second;
  return bytes[path] = file_bytes(path);
}

// ... of one orbit frame of the phantom, as the tests here render it, with the orbit's extra settings.
inline std::vector<std::string> frame_flags(double azimuth, const std::vector<std::string>& settings) {
  std::vector<std::string> flags{"--tf",        kTf,
                                 "--size",      kSize,
                                 "--azimuth",   fmt::format("{}", azimuth),
                                 "--elevation", fmt::format("{}", kElevation)};
  flags.insert(flags.end(), settings.begin(), settings.end());
  return flags;
}
inline const std::vector<char>& reference_png(double azimuth, const std::vector<std::string>& settings = {}) {
  return reference_png(phantom_path(), frame_flags(azimuth, settings));
}
// ... and the floats of its EXR.
inline std::vector<float> reference_floats(double azimuth) {
  int w = 0, h = 0;
  return read_rgba_float(reference_image(phantom_path(), frame_flags(azimuth, {}), "exr"), &w, &h);
}

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  REQUIRE_MESSAGE(f.good(), path);
  return nlohmann::json::parse(f);
}

// Every frame in stats.json, each frame's pixels counted once, and the PNGs equal to vrc render's.
inline void check_orbit_output(const std::filesystem::path& out, const std::vector<double>& azimuths, int slaves,
                               const std::vector<std::string>& settings = {}) {
  const nlohmann::json stats = read_json((out / "stats.json").string());
  REQUIRE(stats.at("frames").size() == azimuths.size());
  CHECK(stats.at("total_s").get<double>() > 0);
  for (std::size_t f = 0; f < azimuths.size(); ++f) {
    CAPTURE(f);
    const auto& fr = stats["frames"][f];
    CHECK(fr.at("frame").get<std::size_t>() == f + 1);
    CHECK(fr.at("azimuth_deg").get<double>() == azimuths[f]);
    CHECK(fr.contains("camera"));
    REQUIRE(fr.at("slaves").size() == static_cast<std::size_t>(slaves));
    long computed = 0, assigned = 0;
    for (const auto& s : fr["slaves"]) {
      computed += s.at("computed").get<long>();
      assigned += s.at("assigned").get<long>();
      // The thread's CPU clock within its wall clock (a millisecond for the
      // clocks' rounding), and running whenever the slave rendered.
      const double busy = s.at("busy_s").get<double>(), cpu = s.at("busy_cpu_s").get<double>();
      CHECK(cpu <= busy + 1e-3);
      if (s.at("computed_reported").get<long>() > 0) CHECK(cpu > 0);
    }
    CHECK(computed == kWidth * kHeight);
    CHECK(assigned == kWidth * kHeight);
    const std::string frame = (out / fmt::format("frame_{:04d}.png", f + 1)).string();
    CHECK_MESSAGE(file_bytes(frame) == reference_png(azimuths[f], settings), frame);
    // Read back by OpenImageIO: each slave's colour covers as many pixels as it computed.
    int w = 0, h = 0;
    const auto owners = read_rgb8((out / fmt::format("ownership_{:04d}.png", f + 1)).string(), &w, &h);
    REQUIRE((w == kWidth && h == kHeight));
    std::map<std::array<std::uint8_t, 3>, long> per_colour;
    for (std::size_t i = 0; i < owners.size(); i += 3) ++per_colour[{owners[i], owners[i + 1], owners[i + 2]}];
    for (const auto& s : fr["slaves"])
      CHECK(per_colour[cli::owner_color(s.at("position").get<std::uint8_t>())] == s.at("computed").get<long>());
    // Every pixel's cost is the single process's, whoever computed it.
    const std::string weights = (out / fmt::format("weights_{:04d}.png", f + 1)).string();
    CHECK_MESSAGE(
        file_bytes(weights) ==
            file_bytes(reference_image(phantom_path(), frame_flags(azimuths[f], settings), "png") + ".weights.png"),
        weights);
  }
}

struct Subreaper {
  Subreaper() { become_subreaper(); }
};
inline const Subreaper subreaper;

}  // namespace vrc::test
