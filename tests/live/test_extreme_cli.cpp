// The `vrc` binary at the extremes: bad geometry and values in a file, and a
// step too fine, give one clear line and exit code 1; `--stats` reports what
// a frame left out, the same numbers as the renderer in this process; a 1x1
// orbit on three real daemons equals `vrc render` of each frame.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/image/image_read.h"
#include "common/render/render_stats.h"
#include "tests/support/extreme_helpers.h"
#include "tests/support/integration_files.h"
#include "tests/support/integration_process.h"

using namespace vrc;

namespace {
test::ProcessResult run_vrc(std::vector<std::string> args) {
  args.insert(args.begin(), VRC_BIN);
  return test::run(std::move(args), 60);
}

void check_one_line_error(const test::ProcessResult& r, const std::string& text) {
  CAPTURE(r.err);
  CHECK(r.exit_code == 1);
  CHECK(r.err.rfind("vrc: error: ", 0) == 0);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(r.err.find(text) != std::string::npos);
}

Volume with_values(ScalarType t, std::vector<double> values) {
  std::size_t i = 0;
  return function_volume({static_cast<std::int64_t>(values.size()), 1, 1}, {1, 1, 1}, t,
                         [&](auto, auto, auto) { return values[i++]; });
}
}  // namespace

TEST_CASE("bad spacing, values float32 cannot hold, and a step too fine: one line, exit code 1") {
  test::ScratchDir dir("extreme-cli");
  const std::string raw = dir.file("cube.raw");
  std::ofstream(raw, std::ios::binary) << std::string(64, '\x10');
  for (const auto& [spacing, text] : {std::pair{"1,-1,1", "spacing must be positive and finite, axis 1 has -1"},
                                      {"1,1,0", "spacing must be positive and finite, axis 2 has 0"}}) {
    check_one_line_error(run_vrc({"render", raw, "--raw-dims", "4,4,4", "--raw-type", "uint8", "--raw-spacing", spacing,
                                  "--out", dir.file("x.png")}),
                         text);
  }
  const std::string f64 = dir.file("huge.nrrd"), f32 = dir.file("span.nrrd");
  test::write_attached_nrrd(f64, with_values(ScalarType::Float64, {1.0, 1e300, 2.0}));
  test::write_attached_nrrd(f32, with_values(ScalarType::Float32, {-3e38, 0.0, 3e38}));
  const std::string nan = dir.file("nan.nrrd");
  test::write_attached_nrrd(nan, with_values(ScalarType::Float32, {1.0, 2.0, std::nan("")}));
  check_one_line_error(run_vrc({"render", nan, "--out", dir.file("x.png")}), "non-finite voxel value nan at index 2");
  check_one_line_error(run_vrc({"render", f64, "--out", dir.file("x.png")}),
                       "voxel value 1e+300 is beyond float32's range");
  check_one_line_error(run_vrc({"render", f32, "--out", dir.file("x.png")}),
                       "voxel values span -3e+38 .. 3e+38, more than float32 holds");
  check_one_line_error(run_vrc({"render", raw, "--raw-dims", "4,4,4", "--raw-type", "uint8", "--step", "1e-12", "--out",
                                dir.file("x.png")}),
                       "step 1e-12 mm is too small for this volume");
  CHECK(!std::filesystem::exists(dir.file("x.png")));
}

TEST_CASE("vrc render --stats: samples skipped and saved, bricks read and unread, as the renderer counts them") {
  test::ScratchDir dir("extreme-stats");
  // Low values in x < 16 that the transfer function hides, high ones beyond.
  Volume v = function_volume({33, 20, 20}, {1, 1, 1}, ScalarType::Int16,
                             [](auto i, auto, auto) { return i <= 16 ? 100.0 : 900.0; });
  const std::string path = dir.file("halves.nrrd"), tf_path = dir.file("tf.json"), stats = dir.file("stats.json");
  test::write_attached_nrrd(path, v);
  const auto tf = parse_transfer_function(
      nlohmann::json::parse(R"({"color": [[0, 1, 1, 1]], "opacity": [[500, 0], [510, 0.4]]})"), "tf");
  std::ofstream(tf_path) << to_json(tf).dump();
  const test::ProcessResult r = run_vrc(
      {"render",  path,         "--tf",      tf_path,    "--size", "40x30", "--brick-size", "8",
       "--eye",   "-30,-40,35", "--center",  "16,10,10", "--up",   "0,0,1", "--out",        dir.file("frame.png"),
       "--stats", stats,        "--threads", "2"});
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const nlohmann::json got = nlohmann::json::parse(std::ifstream(stats));

  const BrickedVolume vol = make_bricks(std::move(v), 8);
  Camera cam;
  cam.eye = {-30, -40, 35};
  cam.center = {16, 10, 10};
  cam.up = {0, 0, 1};
  const FrameSetup f(vol.meta, tf, RenderSettings{}, cam, 40, 30);
  RenderCounters c;
  const Image img = test::render_checked(f, vol.bricks, 2, &c);
  const nlohmann::json want = frame_stats(f, c, img.cost);
  for (const char* key : {"samples_total", "samples_skipped", "samples_saved_by_termination", "block_visits_skipped",
                          "bricks_read", "bricks_unread"}) {
    CAPTURE(key);
    CHECK(got.at(key) == want.at(key));
  }
  CHECK(got["cost"]["total"] == want["cost"]["total"]);
  CHECK(got["volume"]["bricks_transparent"] == want["volume"]["bricks_transparent"]);
  // Bricks x = 0 and 1 of 4 see only hidden values; opacity 0.4 per mm stops rays early.
  CHECK(got["volume"]["bricks_transparent"] == vol.meta.grid.brick_count() / 2);
  CHECK(got["bricks_unread"].get<std::uint32_t>() >= vol.meta.grid.brick_count() / 2);
  CHECK(got["samples_saved_by_termination"].get<std::uint64_t>() > 0);
  CHECK(got["samples_skipped"].get<std::uint64_t>() > 0);
}

TEST_CASE("a 1x1 orbit on three real daemons: two of them get no pixel, every frame equals vrc render") {
  test::ScratchDir dir("extreme-tiny-orbit");
  const std::string path = dir.file("phantom.nrrd");
  test::write_attached_nrrd(path, shepp_logan_volume(24));
  const test::ProcessResult r =
      run_vrc({"orbit", path, "--tf", "ct-skin-bone", "--size", "1x1", "--elevation", "15", "--local", "3", "--frames",
               "2", "--step-deg", "30", "--timeout", "20", "--out", dir.file("orbit")});
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir.file("orbit/stats.json")));
  REQUIRE(stats.at("frames").size() == 2);
  for (int f = 0; f < 2; ++f) {
    CAPTURE(f);
    int computed = 0, busy = 0;
    for (const auto& s : stats["frames"][f]["slaves"]) {
      computed += s.at("computed").get<int>();
      busy += s.at("computed").get<int>() > 0;
    }
    CHECK(computed == 1);
    CHECK(busy == 1);
    const std::string ref = dir.file(fmt::format("ref_{}.png", f));
    const test::ProcessResult rr = run_vrc({"render", path, "--tf", "ct-skin-bone", "--size", "1x1", "--elevation",
                                            "15", "--azimuth", std::to_string(30 * f), "--out", ref});
    REQUIRE_MESSAGE(rr.exit_code == 0, rr.err);
    CHECK(test::file_bytes(dir.file(fmt::format("orbit/frame_{:04d}.png", f + 1))) == test::file_bytes(ref));
  }
}

TEST_CASE("vrc render takes vrc orbit's frame flags: --azimuths, --frames with --start-azimuth, the same frames") {
  test::ScratchDir dir("render-orbit-flags");
  const std::string path = dir.file("phantom.nrrd");
  test::write_attached_nrrd(path, shepp_logan_volume(24));
  const std::vector<std::string> scene{"--tf", "ct-skin-bone", "--size", "24x16", "--elevation", "15"};
  const auto render = [&](std::vector<std::string> flags, const std::string& out) {
    std::vector<std::string> args{"render", path};
    args.insert(args.end(), scene.begin(), scene.end());
    args.insert(args.end(), flags.begin(), flags.end());
    args.insert(args.end(), {"--out", out});
    const test::ProcessResult r = run_vrc(args);
    REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  };
  render({"--azimuths", "30,40,-5"}, dir.file("list"));
  render({"--frames", "2", "--start-azimuth", "30", "--step-deg", "10"}, dir.file("stepped"));
  render({"--azimuth", "-5"}, dir.file("one.png"));
  const auto frame = [&](const std::string& folder, int f) {
    return test::file_bytes(dir.file(fmt::format("{}/frame_{:04d}.png", folder, f)));
  };
  CHECK(frame("list", 1) == frame("stepped", 1));
  CHECK(frame("list", 2) == frame("stepped", 2));
  CHECK(frame("list", 1) != frame("list", 2));
  CHECK(frame("list", 3) == test::file_bytes(dir.file("one.png")));
  CHECK_FALSE(std::filesystem::exists(dir.file("stepped/frame_0003.png")));
  const nlohmann::json stats = nlohmann::json::parse(std::ifstream(dir.file("list/stats.json")));
  CHECK(stats.at("frames").size() == 3);
}

TEST_CASE("--background transparent: the cluster's RGBA PNGs equal vrc render's, clear where no ray hit") {
  test::ScratchDir dir("transparent");
  const std::string path = dir.file("phantom.nrrd");
  test::write_attached_nrrd(path, shepp_logan_volume(24));
  const std::vector<std::string> scene{"--tf",        "ct-skin-bone", "--size",       "40x30",
                                       "--elevation", "15",           "--background", "transparent"};
  std::vector<std::string> orbit{"orbit", path,        "--local", "2",     "--azimuths",
                                 "0,30",  "--timeout", "20",      "--out", dir.file("orbit")};
  orbit.insert(orbit.end(), scene.begin(), scene.end());
  const test::ProcessResult o = run_vrc(orbit);
  REQUIRE_MESSAGE(o.exit_code == 0, o.err);
  std::vector<std::string> render{"render", path, "--azimuths", "0,30", "--out", dir.file("render")};
  render.insert(render.end(), scene.begin(), scene.end());
  const test::ProcessResult r = run_vrc(render);
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  for (int f = 1; f <= 2; ++f) {
    CAPTURE(f);
    const std::string name = fmt::format("frame_{:04d}.png", f);
    CHECK(test::file_bytes(dir.file("orbit/" + name)) == test::file_bytes(dir.file("render/" + name)));
    int w = 0, h = 0;
    const std::vector<float> px = read_rgba_float(dir.file("render/" + name), &w, &h);
    REQUIRE(px.size() == 40u * 30u * 4u);
    CHECK(px[3] == 0.0f);  // a corner: no ray hits the phantom there
    CHECK(*std::max_element(px.begin(), px.end()) > 0.5f);
  }
  const test::ProcessResult marker =
      run_vrc({"render", path, "--background", "transparent", "--orientation-marker", "--out", dir.file("m.png")});
  CHECK(marker.exit_code != 0);
  CHECK(marker.err.find("--orientation-marker: the marker is drawn on opaque PNGs only") != std::string::npos);
}

TEST_CASE("vrc orbit takes an explicit camera, turned by each azimuth: its frames equal vrc render's") {
  test::ScratchDir dir("explicit-orbit");
  const std::string path = dir.file("phantom.nrrd");
  test::write_attached_nrrd(path, shepp_logan_volume(24));
  const std::vector<std::string> scene{"--tf",      "ct-skin-bone", "--size",   "32x24", "--eye",
                                       "12,-60,30", "--center",     "12,12,12", "--up",  "0,0,1"};
  std::vector<std::string> orbit{"orbit", path,        "--local", "2",     "--azimuths",
                                 "0,40",  "--timeout", "20",      "--out", dir.file("orbit")};
  orbit.insert(orbit.end(), scene.begin(), scene.end());
  const test::ProcessResult o = run_vrc(orbit);
  REQUIRE_MESSAGE(o.exit_code == 0, o.err);
  // The phases, each a line of its own when stderr is not a terminal.
  CHECK(o.err.find(": the master loads and checks " + path) != std::string::npos);
  CHECK(o.err.find("job 1 started on 2 slaves; ") != std::string::npos);
  CHECK(o.err.find(" dealt to them for frame 1") != std::string::npos);
  std::vector<std::string> one{"render", path, "--out", dir.file("one.png")},
      turned{"render", path, "--azimuth", "40", "--out", dir.file("turned.png")};
  one.insert(one.end(), scene.begin(), scene.end());
  turned.insert(turned.end(), scene.begin(), scene.end());
  REQUIRE(run_vrc(one).exit_code == 0);
  REQUIRE(run_vrc(turned).exit_code == 0);
  CHECK(test::file_bytes(dir.file("orbit/frame_0001.png")) == test::file_bytes(dir.file("one.png")));
  CHECK(test::file_bytes(dir.file("orbit/frame_0002.png")) == test::file_bytes(dir.file("turned.png")));
  CHECK(test::file_bytes(dir.file("one.png")) != test::file_bytes(dir.file("turned.png")));
  // The orbit's own placing has no say over an explicit camera: refused, not ignored.
  std::vector<std::string> placed{"render", path, "--elevation", "10", "--out", dir.file("x.png")};
  placed.insert(placed.end(), scene.begin(), scene.end());
  const test::ProcessResult p = run_vrc(placed);
  CHECK(p.exit_code != 0);
  CHECK(p.err.find("--elevation excludes --eye") != std::string::npos);
}
