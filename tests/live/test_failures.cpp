// Failures with the real daemons on loopback: slaves killed (SIGKILL),
// stopped (SIGSTOP), restarted, joining without a config entry and leaving;
// a master killed and restarted; clients that vanish or are interrupted; a
// job that loses every slave. Each case watches the daemons' logs and the
// client's stats.json rather than sleeping fixed times, and every frame that
// comes must be byte-identical to `vrc render` of its camera.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <memory>
#include <sstream>
#include <thread>

#include "tests/support/integration_orbit.h"

using namespace vrc;
using test::describe;
using test::ProcessResult;

namespace {

using Clock = std::chrono::steady_clock;

// The config's heartbeat, short so that a loss is noticed in 1.5 s.
constexpr int kHeartbeatMs = 500, kLiveness = 3;
constexpr int kPixels = 64 * 64;
// Small frames, made slow by a fine step without early termination, so that
// a failure lands in the middle of one.
const std::vector<std::string> kFrameFlags{"--tf", "ct-bone", "--size", "64x64", "--elevation",
                                           "15",   "--step",  "0.004",  "--ert", "1"};
// The orbit cycles through three views, so three references serve every test.
constexpr double kViews[] = {0, 10, 20};

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string azimuth_list(int frames) {
  std::string s;
  for (int f = 0; f < frames; ++f) s += (f ? "," : "") + fmt::format("{}", kViews[f % 3]);
  return s;
}

const std::vector<char>& reference(int frame) {
  std::vector<std::string> flags = kFrameFlags;
  flags.insert(flags.end(), {"--azimuth", fmt::format("{}", kViews[(frame - 1) % 3])});
  return test::reference_png(test::phantom_path(), flags);
}

// Lines of `text` that contain every one of `parts`.
int count_lines(const std::string& text, std::initializer_list<std::string> parts) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line);)
    n += std::all_of(parts.begin(), parts.end(),
                     [&](const std::string& p) { return line.find(p) != std::string::npos; });
  return n;
}

// A master and slaves on free loopback ports, from a config written for the
// test; each daemon's output in its own log (a restarted daemon starts a new one).
class TestCluster {
 public:
  TestCluster(const std::string& tag, const std::vector<std::string>& slaves) : dir_(tag) {
    master_port_ = test::unused_port();
    std::string cfg = fmt::format(
        "[master]\nendpoint = \"{}\"\ndata_root = \"{}\"\nheartbeat_ms = {}\nliveness = {}\nwait_for_slaves_s = 10.0\n"
        "[cluster]\nbrick_size = 8\n",
        master_endpoint(), std::filesystem::path(test::phantom_path()).parent_path().string(), kHeartbeatMs, kLiveness);
    for (const auto& s : slaves)
      cfg += fmt::format("[[slaves]]\nname = \"{}\"\nendpoint = \"tcp://127.0.0.1:{}\"\n", s, test::unused_port());
    std::ofstream(config()) << cfg;
    start_master();
    for (const auto& s : slaves) start_slave(s);
    for (const auto& s : slaves) REQUIRE_MESSAGE(wait_master({"slave " + s + " (", "joined"}, 1, 10), master_log());
  }

  std::string master_endpoint() const { return fmt::format("tcp://127.0.0.1:{}", master_port_); }
  std::string config() const { return dir_.file("cluster.toml"); }
  std::string file(const std::string& name) const { return dir_.file(name); }

  void start_master() {
    start("master", {VRC_MASTER_BIN, "--config", config()});
    REQUIRE_MESSAGE(daemons_["master"]->wait_for_output("listening", 10), master_log());
  }
  // A slave listed in the config.
  void start_slave(const std::string& name) { start(name, {VRC_SLAVE_BIN, "--config", config(), "--name", name}); }
  // A workstation as configs/vrc-slave.service starts one: no config, its name
  // and endpoint from the environment, the master on the command line.
  void start_workstation(const std::string& name) {
    start(name, {VRC_SLAVE_BIN, "--master", master_endpoint()},
          {"VRC_SLAVE_NAME=" + name, fmt::format("VRC_SLAVE_ENDPOINT=tcp://127.0.0.1:{}", test::unused_port())});
  }
  void signal(const std::string& name, int sig) { ::kill(daemons_.at(name)->pid(), sig); }
  // SIGKILL, and wait for the end.
  void kill(const std::string& name) { daemons_.at(name)->signal_and_wait(SIGKILL, 10); }
  // SIGTERM, and wait for the end.
  ProcessResult stop(const std::string& name) { return daemons_.at(name)->signal_and_wait(SIGTERM, 10); }

  std::string master_log() const { return daemons_.at("master")->output(); }
  int master_lines(std::initializer_list<std::string> parts) const { return count_lines(master_log(), parts); }
  // Waits until the master's log has `count` lines with every one of `parts`.
  bool wait_master(std::initializer_list<std::string> parts, int count, double timeout_s) const {
    const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
    while (Clock::now() < end) {
      if (master_lines(parts) >= count) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));  // a kill "mid-frame" follows at once
    }
    return false;
  }
  int frames_delivered() const { return master_lines({"master: job", "delivered"}); }
  bool wait_frames(int count, double timeout_s) const {
    return wait_master({"master: job", "delivered"}, count, timeout_s);
  }

  // `vrc orbit` of `frames` frames against this master, in the background.
  std::unique_ptr<test::Background> orbit(int frames, const std::string& out) const {
    std::vector<std::string> args{VRC_BIN, "orbit", "phantom.nrrd"};
    args.insert(args.end(), kFrameFlags.begin(), kFrameFlags.end());
    args.insert(args.end(), {"--azimuths", azimuth_list(frames), "--master", master_endpoint(), "--timeout", "30",
                             "--out", file(out)});
    return std::make_unique<test::Background>(args, file(out + ".log"));
  }
  // ... and waits until frame 2 is delivered: the job is under way.
  std::unique_ptr<test::Background> orbit_under_way(int frames, const std::string& out) const {
    auto o = orbit(frames, out);
    REQUIRE_MESSAGE(wait_frames(2, 30), master_log());
    return o;
  }
  ProcessResult status(bool json) const {
    std::vector<std::string> args{"status", "--master", master_endpoint(), "--timeout", "5"};
    if (json) args.push_back("--json");
    return test::run_vrc(args, 15);
  }

 private:
  void start(const std::string& name, std::vector<std::string> args, std::vector<std::string> env = {}) {
    const int n = ++starts_[name];
    daemons_[name].reset();  // one that is still running is killed first
    daemons_[name] =
        std::make_unique<test::Background>(std::move(args), file(fmt::format("{}-{}.log", name, n)), std::move(env));
  }

  test::ScratchDir dir_;
  int master_port_ = 0;
  std::map<std::string, std::unique_ptr<test::Background>> daemons_;
  std::map<std::string, int> starts_;
};

// The orbit's output, as far as stats.json goes (all of a job that completed,
// the frames received of one stopped early): every frame written and
// byte-identical to vrc render, each pixel counted once.
std::vector<nlohmann::json> check_frames(const std::string& out) {
  const nlohmann::json report = test::read_json(out + "/stats.json");
  const std::vector<nlohmann::json> list(report.at("frames").begin(), report.at("frames").end());
  for (std::size_t f = 1; f <= list.size(); ++f) {
    CAPTURE(f);
    CHECK(list[f - 1].at("frame") == f);
    const std::string png = fmt::format("{}/frame_{:04d}.png", out, f);
    CHECK_MESSAGE(test::file_bytes(png) == reference(static_cast<int>(f)), png);
    long computed = 0;
    for (const auto& s : list[f - 1].at("slaves")) computed += s.at("computed").get<long>();
    CHECK(computed == kPixels);
  }
  return list;
}

bool has_slave(const nlohmann::json& frame, const std::string& name) {
  for (const auto& s : frame.at("slaves"))
    if (s.at("name") == name) return true;
  return false;
}
const nlohmann::json& slave_in(const nlohmann::json& frame, const std::string& name) {
  for (const auto& s : frame.at("slaves"))
    if (s.at("name") == name) return s;
  FAIL("slave " << name << " is not in frame " << frame.at("frame"));
  throw std::logic_error("unreachable");
}
// The first frame in which `name` was lost.
const nlohmann::json* frame_losing(const std::vector<nlohmann::json>& frames, const std::string& name) {
  for (const auto& f : frames)
    if (has_slave(f, name) && slave_in(f, name).at("lost") == true) return &f;
  return nullptr;
}

double median_wall(const std::vector<nlohmann::json>& frames, const nlohmann::json* except) {
  std::vector<double> w;
  for (const auto& f : frames)
    if (&f != except && f.at("frame") != 1) w.push_back(f.at("wall_s").get<double>());
  std::sort(w.begin(), w.end());
  return w.empty() ? 0 : w[w.size() / 2];
}

ProcessResult wait_end(test::Background& p, double timeout_s = 60) { return p.signal_and_wait(0, timeout_s); }

}  // namespace

TEST_CASE("a slave killed with SIGKILL mid-frame: its pixels are re-issued, the job completes; restarted, it rejoins") {
  TestCluster c("fail-kill", {"slave-1", "slave-2", "slave-3"});
  constexpr int kFrames = 8;
  auto orbit = c.orbit_under_way(kFrames, "out");
  const auto killed = Clock::now();
  c.kill("slave-2");
  REQUIRE_MESSAGE(c.wait_master({"slave slave-2 (", "lost: nothing heard"}, 1, 10), c.master_log());
  const double noticed_s = seconds_since(killed);
  const ProcessResult r = wait_end(*orbit);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));

  const auto frames = check_frames(c.file("out"));
  REQUIRE(frames.size() == kFrames);
  const nlohmann::json* lost = frame_losing(frames, "slave-2");
  REQUIRE(lost);
  const int at = (*lost)["frame"];
  CHECK((*lost)["pixels_reissued"].get<int>() > 0);
  CHECK((*lost)["reissues"].get<int>() >= 1);
  // Dropped from the order from the next frame on.
  REQUIRE(at < kFrames);
  for (std::size_t f = static_cast<std::size_t>(at); f < frames.size(); ++f)
    CHECK_FALSE(has_slave(frames[f], "slave-2"));
  // Bricks the survivors lacked came from the master (none, when they held copies already).
  std::uint64_t from_master = 0;
  for (std::size_t f = static_cast<std::size_t>(at) - 1; f < frames.size(); ++f)
    for (const auto& s : frames[f]["slaves"]) from_master += s.value("bricks_from_master", 0);
  MESSAGE(
      fmt::format("SIGKILL: loss noticed after {:.2f} s; frame {} re-issued {} pixels and took {:.2f} s (median "
                  "frame {:.2f} s); {} bricks from the master from then on",
                  noticed_s, at, (*lost)["pixels_reissued"].get<int>(), (*lost)["wall_s"].get<double>(),
                  median_wall(frames, lost), from_master));

  // Restarted, it registers again, and the next job has it in every frame.
  c.start_slave("slave-2");
  REQUIRE_MESSAGE(c.wait_master({"slave slave-2 (", "joined"}, 2, 10), c.master_log());
  auto next = c.orbit(3, "next");
  const ProcessResult r2 = wait_end(*next);
  REQUIRE_MESSAGE(r2.exit_code == 0, describe(r2));
  const auto again = check_frames(c.file("next"));
  CHECK(again.size() == 3);
  for (const auto& f : again) CHECK(slave_in(f, "slave-2")["computed"].get<int>() > 0);
}

TEST_CASE("a slave stopped with SIGSTOP for seconds: its work is taken over; resumed, its late pixels are stale") {
  TestCluster c("fail-stop", {"slave-1", "slave-2", "slave-3"});
  auto orbit = c.orbit_under_way(1000, "out");
  const auto stopped = Clock::now();
  c.signal("slave-2", SIGSTOP);
  REQUIRE_MESSAGE(c.wait_master({"slave slave-2 (", "lost: nothing heard"}, 1, 10), c.master_log());
  // Frames go on without it for a while (two frames, and three seconds at
  // least); it resumes as one starts, so that it computes more of its old
  // frame before the master sets it up for the next.
  REQUIRE(c.wait_frames(c.frames_delivered() + 2, 30));
  const int before = c.frames_delivered();
  std::this_thread::sleep_until(stopped + std::chrono::seconds(3));
  REQUIRE(c.wait_frames(before + 1, 30));
  const double paused_s = seconds_since(stopped);
  c.signal("slave-2", SIGCONT);
  // Whether the slave has finished pixels it has not sent yet when it stops
  // depends on where the signal lands (just after a heartbeat carried them,
  // it has none), so here late pixels are counted, not required: the
  // simulated pause in test_cluster_failures.cpp proves they are dropped as
  // stale. What must hold here is that it comes back and no frame is hurt.
  REQUIRE_MESSAGE(c.wait_master({"slave slave-2 (", "is back"}, 1, 30), c.master_log());
  // The frame after the one under way has it again; once the client has that, it stops the job.
  // Delivered frames may trail the one under way by two: the one before it
  // can still wait for its statistics (frames go out in order), so counting
  // delivered frames, that frame is the third from now. (Counting two failed
  // now and then under load: the job stopped before slave-2 was back in a frame.)
  REQUIRE(orbit->wait_for_output(fmt::format("frame {}/1000", c.frames_delivered() + 3), 30));
  const ProcessResult r = orbit->signal_and_wait(SIGINT, 10);
  REQUIRE_MESSAGE(r.exit_code == 130, describe(r));

  const auto frames = check_frames(c.file("out"));
  const nlohmann::json* lost = frame_losing(frames, "slave-2");
  REQUIRE(lost);
  CHECK((*lost)["pixels_reissued"].get<int>() > 0);
  std::uint64_t stale = 0;
  for (const auto& f : frames) stale += f["stale_pixels_dropped"].get<std::uint64_t>();
  CHECK(slave_in(frames.back(), "slave-2")["computed"].get<int>() > 0);  // back in the order
  MESSAGE(
      fmt::format("SIGSTOP for {:.1f} s: frame {} re-issued {} pixels in {:.2f} s (median frame {:.2f} s); {} "
                  "stale pixels dropped after SIGCONT",
                  paused_s, (*lost)["frame"].get<int>(), (*lost)["pixels_reissued"].get<int>(),
                  (*lost)["wall_s"].get<double>(), median_wall(frames, lost), stale));
}

TEST_CASE(
    "a master killed mid-job: the client fails at once, naming the frames written; restarted, the slaves find it") {
  TestCluster c("fail-master", {"slave-1", "slave-2"});
  auto orbit = c.orbit_under_way(1000, "out");
  c.kill("master");
  const ProcessResult r = wait_end(*orbit, 20);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK(r.seconds < kHeartbeatMs * kLiveness / 1000.0 + 2.0);
  CHECK_MESSAGE(r.err.find("the master at " + c.master_endpoint() + " stopped answering") != std::string::npos, r.err);
  // What it says it wrote is what stats.json holds (a frame the master sent as it died may not have come).
  const std::size_t written = check_frames(c.file("out")).size();
  CHECK(written >= 1);
  const std::string list = written == 1 ? "1" : fmt::format("1-{}", written);
  CHECK_MESSAGE(r.err.find("frames written: " + list + " in ") != std::string::npos, r.err);
  CHECK(test::read_json(c.file("out/stats.json")).at("error").get<std::string>().find("stopped answering") !=
        std::string::npos);

  const auto restarted = Clock::now();
  c.start_master();
  REQUIRE_MESSAGE(c.wait_master({"slave slave-1 (", "joined"}, 1, 20), c.master_log());
  REQUIRE_MESSAGE(c.wait_master({"slave slave-2 (", "joined"}, 1, 20), c.master_log());
  MESSAGE(fmt::format("restarted master: both slaves registered again after {:.2f} s", seconds_since(restarted)));
  auto again = c.orbit(3, "again");
  const ProcessResult r2 = wait_end(*again);
  REQUIRE_MESSAGE(r2.exit_code == 0, describe(r2));
  const auto frames = check_frames(c.file("again"));
  REQUIRE(frames.size() == 3);
  CHECK(frames.back()["slaves"].size() == 2);
}

TEST_CASE("a client that leaves mid-job cancels it and frees the cluster for the next") {
  TestCluster c("fail-client", {"slave-1", "slave-2"});
  auto orbit = c.orbit_under_way(1000, "out");
  SUBCASE("killed: the master cancels the job when the client's heartbeats stop") {
    const auto killed = Clock::now();
    orbit->signal_and_wait(SIGKILL, 10);
    REQUIRE_MESSAGE(c.wait_master({"job 1 failed", "its client was silent"}, 1, 10), c.master_log());
    MESSAGE(fmt::format("killed client: job cancelled after {:.2f} s", seconds_since(killed)));
  }
  SUBCASE("interrupted: Ctrl-C cancels the job at once") {
    const ProcessResult r = orbit->signal_and_wait(SIGINT, 10);
    CHECK_MESSAGE(r.exit_code == 130, describe(r));
    CHECK_MESSAGE(r.err.find("vrc: interrupted, job 1 cancelled; frames written: 1") != std::string::npos, r.err);
    REQUIRE_MESSAGE(c.wait_master({"job 1 failed", "its client cancelled it"}, 1, 5), c.master_log());
  }
  // The slaves are free: the next job's frames come as usual.
  const int before = c.frames_delivered();
  auto next = c.orbit(2, "next");
  const ProcessResult r = wait_end(*next);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  CHECK(check_frames(c.file("next")).size() == 2);
  CHECK(c.frames_delivered() == before + 2);  // nothing more of job 1 was rendered
}

TEST_CASE("a workstation joins a running master without a config entry, leaves, and vrc status shows it all") {
  TestCluster c("fail-join", {"slave-1", "slave-2"});
  auto orbit = c.orbit_under_way(1000, "out");
  c.start_workstation("workstation");
  REQUIRE_MESSAGE(c.wait_master({"slave workstation (3) joined"}, 1, 10), c.master_log());
  REQUIRE(c.wait_frames(c.frames_delivered() + 3, 30));  // the frame under way, then two with it

  const ProcessResult st = c.status(true);
  REQUIRE_MESSAGE(st.exit_code == 0, describe(st));
  const nlohmann::json status = nlohmann::json::parse(st.out);
  CHECK(status.at("job").at("id") == 1);
  CHECK(status.at("heartbeat_ms") == kHeartbeatMs);
  REQUIRE(status.at("slaves").size() == 3);
  CHECK(status["slaves"][2]["name"] == "workstation");  // after the configured ones
  for (const auto& s : status["slaves"]) {
    CAPTURE(s.dump());
    CHECK(s.at("alive") == true);
    CHECK(s.at("silent_s").get<double>() < kHeartbeatMs * kLiveness / 1000.0);
    CHECK(s.at("bricks_held").get<int>() > 0);
    CHECK(s.at("last_frame").at("job") == 1);
    CHECK(s.at("last_frame").at("computed").get<int>() > 0);
    // Real daemons measure their memory: the bricks held, and the process's peak above them.
    CHECK(s.at("last_frame").at("held_bytes").get<std::uint64_t>() > 0);
    CHECK(s.at("last_frame").at("peak_rss_bytes").get<std::uint64_t>() >
          s.at("last_frame").at("held_bytes").get<std::uint64_t>());
  }

  // Stopped (as systemd stops the unit), it says goodbye and drops out at once.
  const ProcessResult bye = c.stop("workstation");
  CHECK_MESSAGE(bye.exit_code == 0, describe(bye));
  REQUIRE_MESSAGE(c.wait_master({"slave workstation (3) lost: it said goodbye"}, 1, 5), c.master_log());
  // Once the client has two more frames (without it), it stops the job; stats.json has every frame it received.
  REQUIRE(orbit->wait_for_output(fmt::format("frame {}/1000", c.frames_delivered() + 2), 30));
  const ProcessResult r = orbit->signal_and_wait(SIGINT, 10);
  REQUIRE_MESSAGE(r.exit_code == 130, describe(r));
  const auto frames = check_frames(c.file("out"));
  CHECK_FALSE(has_slave(frames[1], "workstation"));
  int with = 0;
  for (const auto& f : frames)
    if (has_slave(f, "workstation") && slave_in(f, "workstation")["computed"].get<int>() > 0) ++with;
  CHECK(with >= 2);
  CHECK_FALSE(has_slave(frames.back(), "workstation"));

  const ProcessResult table = c.status(false);
  REQUIRE_MESSAGE(table.exit_code == 0, describe(table));
  CHECK_MESSAGE(table.out.find("master " + c.master_endpoint() + ": idle") != std::string::npos, table.out);
  CHECK_MESSAGE(table.out.find("held MB peak MB") != std::string::npos, table.out);
  CHECK(count_lines(table.out, {"slave-1", "alive", fmt::format("job 1 frame {}", c.frames_delivered())}) == 1);
  CHECK(count_lines(table.out, {"workstation", "lost"}) == 1);
}

TEST_CASE("a job that loses every slave fails with a message saying which frames were delivered") {
  TestCluster c("fail-all", {"slave-1", "slave-2"});
  auto orbit = c.orbit_under_way(1000, "out");
  c.kill("slave-1");
  c.kill("slave-2");
  const ProcessResult r = wait_end(*orbit, 20);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  const int delivered = c.frames_delivered();
  CHECK(delivered >= 2);
  CHECK_MESSAGE(
      r.err.find("job 1 failed: every slave of the job was lost; the last: slave slave-") != std::string::npos, r.err);
  CHECK_MESSAGE(r.err.find(fmt::format("(the master delivered {} of 1000 frames); frames written: 1-{} in ", delivered,
                                       delivered)) != std::string::npos,
                r.err);
  CHECK(check_frames(c.file("out")).size() == static_cast<std::size_t>(delivered));
}

TEST_CASE("vrc status names a master that does not answer") {
  const std::string endpoint = fmt::format("tcp://127.0.0.1:{}", test::unused_port());
  const ProcessResult r = test::run_vrc({"status", "--master", endpoint, "--timeout", "1"}, 10);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(r.err.find("vrc: error: no answer from the master at " + endpoint + " within 1 s") != std::string::npos,
                r.err);
}

TEST_CASE("a master nobody listens for is reported within seconds, not after the job's time-out") {
  const std::string endpoint = fmt::format("tcp://127.0.0.1:{}", test::unused_port());
  const auto t0 = Clock::now();
  const ProcessResult r = test::run_vrc({"orbit", test::phantom_path(), "--master", endpoint, "--frames", "2",
                                         "--timeout", "60", "--out", test::ScratchDir("unreachable").file("out")},
                                        30);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(
      r.err.find("cannot reach the master at " + endpoint + ": no connection within 5 s") != std::string::npos, r.err);
  CHECK(seconds_since(t0) < 15);
  const ProcessResult bad = test::run_vrc({"orbit", test::phantom_path(), "--master", "127.0.0.1:5555", "--out", "x"});
  CHECK(bad.err.find("'127.0.0.1:5555' is not an endpoint: give tcp://HOST:PORT") != std::string::npos);
}

TEST_CASE("time queued behind another job does not count against --timeout, and the client says where it stands") {
  TestCluster c("queued", {"slave-1"});
  auto first = c.orbit_under_way(1000, "first");
  std::vector<std::string> args{VRC_BIN, "orbit", "phantom.nrrd"};
  args.insert(args.end(), kFrameFlags.begin(), kFrameFlags.end());
  args.insert(args.end(), {"--azimuths", azimuth_list(2), "--master", c.master_endpoint(), "--timeout", "2", "--out",
                           c.file("second")});
  test::Background second(args, c.file("second.log"));
  REQUIRE_MESSAGE(second.wait_for_output("queued: 1 job ahead of it", 20), second.output());
  // Queued for longer than its --timeout: it must not give up.
  std::this_thread::sleep_for(std::chrono::seconds(3));
  first->signal_and_wait(SIGINT, 20);  // the first job is cancelled; the second starts
  const ProcessResult r = wait_end(second, 60);
  CHECK_MESSAGE(r.exit_code == 0, describe(r));
  CHECK_MESSAGE(r.err.find("job 2 started") != std::string::npos, r.err);
  CHECK(c.master_lines({"master: job 2 done"}) == 1);
  // The master's one line for the job: its frames, time, balance and bytes.
  CHECK_MESSAGE(c.master_lines({"master: job 2 done: 2 frames in ", "frame 1 ", "later ones", "load imbalance",
                                "from the master, results"}) == 1,
                c.master_log());
}

TEST_CASE("a second slave under a live slave's name is refused, says so in both logs, and exits non-zero") {
  TestCluster c("duplicate", {"slave-1"});
  test::Background dup({VRC_SLAVE_BIN, "--master", c.master_endpoint(), "--name", "slave-1", "--endpoint",
                        fmt::format("tcp://127.0.0.1:{}", test::unused_port())},
                       c.file("duplicate.log"));
  const ProcessResult r = dup.signal_and_wait(0, 60);
  CHECK_MESSAGE(r.exit_code == 3, describe(r));
  CHECK_MESSAGE(dup.output().find("stopping: the master keeps refusing it: the name 'slave-1' is taken by a live "
                                  "slave") != std::string::npos,
                dup.output());
  CHECK(c.master_lines({"Hello as live slave 'slave-1' from another connection"}) >= 1);
  CHECK(c.master_lines({"slave slave-1 (", "joined"}) == 1);  // the first one kept its place
}

TEST_CASE("a slave started with --name-from-host joins under this machine's host name") {
  TestCluster c("from-host", {"slave-1"});
  char host[256] = {};
  REQUIRE(::gethostname(host, sizeof host - 1) == 0);
  test::Background s({VRC_SLAVE_BIN, "--master", c.master_endpoint(), "--name-from-host", "--endpoint",
                      fmt::format("tcp://127.0.0.1:{}", test::unused_port())},
                     c.file("from-host.log"));
  CHECK_MESSAGE(c.wait_master({fmt::format("slave {} (", host), "joined"}, 1, 10), c.master_log());
  s.signal_and_wait(SIGTERM, 10);
}
