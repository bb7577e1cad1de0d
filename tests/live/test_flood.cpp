// Thousands of random and mutated frames to the master's ROUTER and to a
// slave's (tests/support/hostile_frames.h): the daemons keep serving (an orbit
// afterwards is byte-identical to vrc render), count what they refused, and
// log it rate-limited.
#include <doctest/doctest.h>

#include <csignal>
#include <cstdio>
#include <zmq.hpp>

#include "proto/codec.h"
#include "tests/support/hostile_frames.h"
#include "tests/support/integration_orbit.h"

using namespace vrc;
using namespace vrc::test;

TEST_CASE("a flood of hostile frames: the daemons log it rate-limited and keep serving") {
  const std::filesystem::path data = std::filesystem::path(phantom_path()).parent_path();
  test::ScratchDir run("integration-flood");
  const std::string master_ep = fmt::format("tcp://127.0.0.1:{}", test::unused_port());
  const std::vector<std::string> slave_eps{fmt::format("tcp://127.0.0.1:{}", test::unused_port()),
                                           fmt::format("tcp://127.0.0.1:{}", test::unused_port())};
  constexpr std::size_t kMaxMessage = 2 << 20;
  {
    std::ofstream cfg(run.file("cluster.toml"));
    cfg << fmt::format(
        "[master]\nendpoint = \"{}\"\ndata_root = \"{}\"\nheartbeat_ms = 200\nliveness = 3\n\n"
        "[limits]\nmax_message_bytes = {}\n",
        master_ep, data.string(), kMaxMessage);
    for (int k = 0; k < 2; ++k)
      cfg << fmt::format("\n[[slaves]]\nname = \"flood-{}\"\nendpoint = \"{}\"\n", k + 1, slave_eps[k]);
  }
  test::Background master({VRC_MASTER_BIN, "--config", run.file("cluster.toml")}, run.file("master.log"));
  test::Background slave1({VRC_SLAVE_BIN, "--config", run.file("cluster.toml"), "--name", "flood-1"},
                          run.file("slave-1.log"));
  test::Background slave2({VRC_SLAVE_BIN, "--config", run.file("cluster.toml"), "--name", "flood-2"},
                          run.file("slave-2.log"));
  REQUIRE_MESSAGE(master.wait_for_output("listening", 10), master.output());
  REQUIRE_MESSAGE(slave1.wait_for_output("registered", 10), slave1.output());
  REQUIRE_MESSAGE(slave2.wait_for_output("registered", 10), slave2.output());

  const std::vector<std::string> frames = test::hostile_frames(3000, 11);
  std::size_t undecodable_sent = 0;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (i % 97 == 0 || !proto::decode(frames[i]).message) ++undecodable_sent;
  // The flood's connections stay open until the daemons have stopped: a
  // daemon drops what it has not yet read from a connection that closes
  // (the master counted 1473 to 2698 of its 2698 undecodable frames when
  // they closed at once), and an oversized message closes its own.
  zmq::context_t ctx;
  std::vector<zmq::socket_t> socks;
  auto flood = [&](const std::string& endpoint) {
    // From several connections, some of which send multi-part messages.
    const std::size_t first = socks.size();
    for (int i = 0; i < 5; ++i) {
      socks.emplace_back(ctx, zmq::socket_type::dealer);
      socks.back().set(zmq::sockopt::linger, 0);
      socks.back().connect(endpoint);
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
      zmq::socket_t& s = socks[first + i % 4];
      if (i % 97 == 0) s.send(zmq::buffer(frames[i]), zmq::send_flags::sndmore);
      s.send(zmq::buffer(frames[i]), zmq::send_flags::none);
    }
    socks[first + 4].send(zmq::buffer(std::string(kMaxMessage + 1, '\x93')), zmq::send_flags::none);
  };
  flood(master_ep);
  flood(slave_eps[0]);

  const std::vector<double> azimuths{0.0, 5.0, 10.0};
  const ProcessResult r =
      run_vrc({"orbit", "phantom.nrrd", "--tf", kTf, "--size", kSize, "--elevation", fmt::format("{}", kElevation),
               "--frames", "3", "--step-deg", "5", "--master", master_ep, "--timeout", "30", "--out", run.file("out")},
              120);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  for (std::size_t f = 0; f < azimuths.size(); ++f) {
    const std::string frame = run.file(fmt::format("out/frame_{:04d}.png", f + 1));
    CHECK_MESSAGE(test::file_bytes(frame) == reference_png(azimuths[f]), frame);
  }
  CHECK_FALSE(master.poll_ended());
  CHECK_FALSE(slave1.poll_ended());
  CHECK_FALSE(slave2.poll_ended());
  CHECK(master.signal_and_wait(SIGTERM, 10).exit_code == 0);
  CHECK(slave1.signal_and_wait(SIGTERM, 10).exit_code == 0);
  CHECK(slave2.signal_and_wait(SIGTERM, 10).exit_code == 0);
  socks.clear();
  ctx.close();
  // Each daemon counts what it refused; its log has a line a second at most
  // per kind of refusal: far fewer lines than refusals.
  for (const auto* daemon : {&master, &slave1}) {
    const std::string log = daemon->output();
    CAPTURE(log.substr(0, 4000));
    std::size_t lines = 0;
    for (std::size_t at = log.find(": rejected "); at != std::string::npos; at = log.find(": rejected ", at + 1))
      ++lines;
    const auto tail = log.find("stopping; refused ");
    REQUIRE(tail != std::string::npos);
    unsigned long undecodable = 0, unchecked = 0;
    REQUIRE(std::sscanf(log.c_str() + tail, "stopping; refused %lu undecodable messages and %lu", &undecodable,
                        &unchecked) == 2);
    // Every frame that does not decode, and every one sent in two parts, is
    // counted: those alone are known here (what decodes is checked against
    // the daemon's state, and frames that register a slave make more of the
    // rest acceptable, as "zz" did once the message encoding changed).
    CHECK(undecodable >= undecodable_sent);
    CHECK(undecodable + unchecked > undecodable_sent);
    CHECK(lines > 0);
    CHECK(lines * 10 < undecodable + unchecked);
  }
}
