// The real daemons on loopback: `vrc orbit` (which starts them with --local,
// or talks to ones this test starts) must write frames byte-identical to
// `vrc render` of each frame's camera, whatever the number of slaves and ray
// processes, and must fail clearly, and clean up, when things go wrong.
#include <doctest/doctest.h>

#include <csignal>
#include <cstring>
#include <thread>

#include "tests/support/data_files.h"
#include "tests/support/integration_orbit.h"

using namespace vrc;
using namespace vrc::test;

TEST_CASE("vrc orbit --local equals vrc render for 1, 2, 3, 5 and 8 slaves and 1, 4 and 40 processes") {
  const std::vector<double> azimuths{0.0, 5.0, 10.0};
  for (int slaves : {1, 2, 3, 5, 8}) {
    for (int processes : {1, 4, 40}) {
      CAPTURE(slaves);
      CAPTURE(processes);
      test::ScratchDir out("integration-orbit");
      // Bricks of 16 (27 of them) rather than the 32 of the references: the image must not depend on it.
      const ProcessResult r = run_vrc({"orbit",        phantom_path(),
                                       "--tf",         kTf,
                                       "--size",       kSize,
                                       "--elevation",  fmt::format("{}", kElevation),
                                       "--local",      std::to_string(slaves),
                                       "--processes",  std::to_string(processes),
                                       "--brick-size", "16",
                                       "--frames",     "3",
                                       "--step-deg",   "5",
                                       "--timeout",    "20",
                                       "--out",        out.path().string()});
      REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
      CHECK(r.out.find("Table 1") != std::string::npos);
      check_orbit_output(out.path(), azimuths, slaves);
      for (int k = 1; k <= slaves; ++k)
        CHECK(std::filesystem::exists(out.path() / fmt::format("logs/slave-{}.log", k)));
      CHECK(test::live_children().empty());
    }
  }
}

TEST_CASE("vrc orbit --azimuths repeats a view: the paper's second run, 0, 5, 5 degrees") {
  test::ScratchDir out("integration-azimuths");
  const ProcessResult r =
      run_vrc({"orbit", phantom_path(), "--tf", kTf, "--size", kSize, "--elevation", fmt::format("{}", kElevation),
               "--local", "3", "--azimuths", "0,5,5", "--out", out.path().string()});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  check_orbit_output(out.path(), {0.0, 5.0, 5.0}, 3);
}

TEST_CASE("vrc orbit --preintegrate equals vrc render --preintegrate: the setting reaches the slaves") {
  test::ScratchDir out("integration-preintegrate");
  const std::vector<std::string> pre{"--preintegrate"};
  const ProcessResult r =
      run_vrc({"orbit", phantom_path(), "--tf", kTf, "--size", kSize, "--elevation", fmt::format("{}", kElevation),
               "--local", "2", "--azimuths", "0,20", "--preintegrate", "--out", out.path().string()});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  check_orbit_output(out.path(), {0.0, 20.0}, 2, pre);
  CHECK(reference_png(0.0, pre) != reference_png(0.0));
}

TEST_CASE("vrc orbit --orientation-marker and --fit visible: the client draws the letters vrc render draws") {
  test::ScratchDir out("integration-marker");
  const std::vector<std::string> flags{"--orientation-marker", "--fit", "visible"};
  const ProcessResult r = run_vrc({"orbit", phantom_path(), "--tf", kTf, "--size", kSize, "--elevation",
                                   fmt::format("{}", kElevation), "--local", "2", "--azimuths", "0,100",
                                   "--orientation-marker", "--fit", "visible", "--out", out.path().string()});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  check_orbit_output(out.path(), {0.0, 100.0}, 2, flags);
  CHECK(reference_png(0.0, flags) != reference_png(0.0, {"--fit", "visible"}));
}

TEST_CASE(
    "vrc orbit of the sample CT as a JPEG-LS DICOM series, its transfer function chosen by its Modality, "
    "equals vrc render of the NRRD") {
  test::ScratchDir out("integration-dicom");
  const std::string series = test::data_file("cranium-dicom-jpegls"), nrrd = test::data_file("cranium/cranium.nhdr");
  const ProcessResult r = run_vrc({"orbit", series, "--size", kSize, "--elevation", fmt::format("{}", kElevation),
                                   "--local", "2", "--azimuths", "0,20", "--out", out.path().string()});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  const std::vector<double> azimuths{0.0, 20.0};
  for (std::size_t f = 0; f < azimuths.size(); ++f) {
    const std::string frame = (out.path() / fmt::format("frame_{:04d}.png", f + 1)).string();
    CHECK_MESSAGE(file_bytes(frame) == reference_png(nrrd, frame_flags(azimuths[f], {})), frame);
  }
}

TEST_CASE("vrc orbit refuses a folder holding an earlier job's frames; --overwrite removes them, and only them") {
  test::ScratchDir out("integration-overwrite");
  std::ofstream(out.file("frame_0009.png")) << "an earlier job's";
  std::ofstream(out.file("notes.txt")) << "the user's";
  std::vector<std::string> args{"orbit", phantom_path(), "--tf", kTf,     "--size",           kSize, "--local",
                                "1",     "--azimuths",   "0",    "--out", out.path().string()};
  const ProcessResult refused = run_vrc(args);
  CHECK(refused.exit_code == 1);
  CHECK_MESSAGE(refused.err.find("holds 1 files of an earlier job (frame_0009.png ... frame_0009.png): give "
                                 "--overwrite") != std::string::npos,
                refused.err);
  CHECK(std::filesystem::exists(out.file("frame_0009.png")));
  args.push_back("--overwrite");
  const ProcessResult r = run_vrc(args);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  CHECK_FALSE(std::filesystem::exists(out.file("frame_0009.png")));
  CHECK(std::filesystem::exists(out.file("frame_0001.png")));
  CHECK(std::filesystem::exists(out.file("notes.txt")));
}

TEST_CASE("vrc orbit --exr: float frames equal vrc render's EXR, and the PNGs are still vrc render's bytes") {
  test::ScratchDir out("integration-exr");
  const ProcessResult r =
      run_vrc({"orbit", phantom_path(), "--tf", kTf, "--size", kSize, "--elevation", fmt::format("{}", kElevation),
               "--local", "2", "--azimuths", "0,20", "--exr", "--out", out.path().string()});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  check_orbit_output(out.path(), {0.0, 20.0}, 2);
  const nlohmann::json stats = read_json((out.path() / "stats.json").string());
  for (int f = 0; f < 2; ++f) {
    const std::string exr = (out.path() / fmt::format("frame_{:04d}.exr", f + 1)).string();
    CHECK(stats["frames"][f]["files"].at("exr").get<std::string>() == exr);
    int w = 0, h = 0;
    const std::vector<float> px = read_rgba_float(exr, &w, &h);
    CHECK((w == kWidth && h == kHeight));
    const std::vector<float> ref = reference_floats(f == 0 ? 0.0 : 20.0);
    REQUIRE(px.size() == ref.size());
    CHECK(std::memcmp(px.data(), ref.data(), px.size() * sizeof(float)) == 0);
  }
  // Without --exr there is no float file: the slaves sent 8-bit colours.
  test::ScratchDir png_only("integration-png-only");
  const ProcessResult p = run_vrc({"orbit", phantom_path(), "--tf", kTf, "--size", kSize, "--local", "1", "--frames",
                                   "1", "--out", png_only.path().string()});
  REQUIRE_MESSAGE(p.exit_code == 0, describe(p));
  CHECK(std::filesystem::exists(png_only.path() / "frame_0001.png"));
  CHECK_FALSE(std::filesystem::exists(png_only.path() / "frame_0001.exr"));
}

TEST_CASE("vrc orbit --master with nobody listening fails within a few seconds, naming the endpoint") {
  test::ScratchDir out("integration-timeout");
  const std::string endpoint = fmt::format("tcp://127.0.0.1:{}", test::unused_port());
  const ProcessResult r = run_vrc({"orbit", "phantom.nrrd", "--size", kSize, "--frames", "2", "--master", endpoint,
                                   "--timeout", "2", "--out", out.path().string()},
                                  15);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK(r.seconds < 5);
  CHECK_MESSAGE(r.err.find("vrc: error: no answer from the master at " + endpoint + " within 2 s") != std::string::npos,
                r.err);
}

TEST_CASE("a volume the master cannot load is rejected: exit 1 with the master's reason") {
  test::ScratchDir out("integration-reject");
  const std::string missing = (out.path() / "no-such-volume.nrrd").string();
  const ProcessResult r = run_vrc({"orbit", missing, "--size", kSize, "--frames", "2", "--local", "2", "--timeout",
                                   "20", "--out", out.path().string()});
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(r.err.find("vrc: error: ") != std::string::npos, r.err);
  CHECK_MESSAGE(r.err.find("no-such-volume.nrrd") != std::string::npos, r.err);
  CHECK(test::live_children().empty());
}

TEST_CASE("vrc orbit --master: paths are relative to the master's data root, and may not leave it") {
  const std::filesystem::path data = std::filesystem::path(phantom_path()).parent_path();
  test::ScratchDir run("integration-master");
  const int master_port = test::unused_port(), slave_port = test::unused_port();
  const std::string master_ep = fmt::format("tcp://127.0.0.1:{}", master_port);
  test::Background master({VRC_MASTER_BIN, "--endpoint", master_ep, "--data-root", data.string()},
                          run.file("master.log"));
  test::Background slave({VRC_SLAVE_BIN, "--name", "solo", "--endpoint", fmt::format("tcp://127.0.0.1:{}", slave_port),
                          "--master", master_ep},
                         run.file("slave.log"));
  REQUIRE_MESSAGE(master.wait_for_output("listening", 10), master.output());
  REQUIRE_MESSAGE(slave.wait_for_output("registered", 10), slave.output());

  SUBCASE("a relative path inside the root renders") {
    const ProcessResult r = run_vrc({"orbit", "phantom.nrrd", "--tf", kTf, "--size", kSize, "--elevation",
                                     fmt::format("{}", kElevation), "--frames", "2", "--start-azimuth", "5", "--master",
                                     master_ep, "--timeout", "20", "--out", run.file("out")});
    REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
    check_orbit_output(run.file("out"), {5.0, 10.0}, 1);
  }
  SUBCASE("a path outside the root is refused with the master's reason") {
    const ProcessResult r = run_vrc({"orbit", "../outside.nrrd", "--size", kSize, "--frames", "1", "--master",
                                     master_ep, "--timeout", "20", "--out", run.file("out")});
    CHECK_MESSAGE(r.exit_code == 1, describe(r));
    CHECK_MESSAGE(r.err.find("vrc: error: '../outside.nrrd' is outside the master's data root") != std::string::npos,
                  r.err);
  }
  SUBCASE("a file missing from the root is named with where the master looked") {
    const ProcessResult r = run_vrc({"orbit", "missing.nrrd", "--size", kSize, "--frames", "1", "--master", master_ep,
                                     "--timeout", "20", "--out", run.file("out")});
    CHECK_MESSAGE(r.exit_code == 1, describe(r));
    CHECK_MESSAGE(r.err.find("vrc: error: 'missing.nrrd' is not in the master's data root") != std::string::npos,
                  r.err);
    CHECK_MESSAGE(r.err.find("(looked for ") != std::string::npos, r.err);
  }
}

TEST_CASE("Ctrl-C stops the local cluster and exits 130; a slave that dies is reported with its log") {
  test::ScratchDir out("integration-signals");
  // Many frames, so the job is still running when the test steps in.
  const std::vector<std::string> args{VRC_BIN,   "orbit",     phantom_path(), "--size", kSize,
                                      "--local", "3",         "--frames",     "100000", "--step-deg",
                                      "1",       "--timeout", "20",           "--out",  out.path().string()};
  SUBCASE("SIGINT") {
    test::Background orbit(args, out.file("vrc.log"));
    REQUIRE_MESSAGE(orbit.wait_for_output("frame 2/", 20), orbit.output());
    const ProcessResult r = orbit.signal_and_wait(SIGINT, 10);
    CHECK_MESSAGE(r.exit_code == 130, describe(r));
    CHECK(r.seconds < 5);
    CHECK_MESSAGE(r.err.find("vrc: interrupted, job 1 cancelled, stopping the local cluster") != std::string::npos,
                  r.err);
    // Daemons vrc failed to stop would now be orphans, and so our children.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    CHECK(test::live_children().empty());
  }
  SUBCASE("a slave killed during the job") {
    test::Background orbit(args, out.file("vrc.log"));
    REQUIRE_MESSAGE(orbit.wait_for_output("frame 2/", 20), orbit.output());
    // The daemons are vrc's children: find slave-2 by its command line.
    pid_t victim = -1;
    for (pid_t p : test::live_children(orbit.pid()))
      if (test::cmdline(p).find("--name slave-2") != std::string::npos) victim = p;
    REQUIRE(victim > 0);
    ::kill(victim, SIGKILL);
    const ProcessResult r = orbit.signal_and_wait(0, 10);  // signal 0: just wait for its end
    CHECK_MESSAGE(r.exit_code == 1, describe(r));
    CHECK_MESSAGE(r.err.find("vrc: error: vrc-slave slave-2 was killed by signal 9") != std::string::npos, r.err);
    CHECK(r.err.find((out.path() / "logs" / "slave-2.log").string()) != std::string::npos);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    CHECK(test::live_children().empty());
  }
}
