// The real daemons on loopback with CURVE on (security.curve): a client whose
// key is listed renders frames byte-identical to `vrc render`; a client or a
// slave whose key is not listed gets nothing, and the master logs its key.
#include <doctest/doctest.h>

#include <fstream>
#include <zmq.hpp>

#include "net/curve_security.h"
#include "proto/codec.h"
#include "tests/support/integration_orbit.h"

using namespace vrc;
using namespace vrc::test;

namespace {

// `vrc keygen --out dir/name`; returns the public key it prints.
std::string keygen(const ScratchDir& dir, const std::string& name) {
  const ProcessResult r = run_vrc({"keygen", "--out", dir.file(name)});
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  const std::string key = r.out.substr(0, r.out.find('\n'));
  REQUIRE(key.size() == 40);
  return key;
}

// Key pairs made once with `vrc keygen`: the cluster's, and two that no config lists.
struct Keys {
  ScratchDir dir{"integration-curve-keys"};
  std::string master = keygen(dir, "master"), client = keygen(dir, "client");
  std::string slaves[2] = {keygen(dir, "slave-1"), keygen(dir, "slave-2")};
  std::string stranger = keygen(dir, "stranger"), impostor = keygen(dir, "impostor");
  std::string file(const std::string& name) const { return dir.file(name); }
};
const Keys& keys() {
  static const Keys k;
  return k;
}

// A config listing the master, two slaves and one client by those keys, and
// the daemons started from it (as the README says).
struct CurveCluster {
  ScratchDir dir{"integration-curve"};
  std::string master_ep = fmt::format("tcp://127.0.0.1:{}", unused_port());
  std::string config = dir.file("curve.toml");
  std::vector<std::unique_ptr<Background>> daemons;

  CurveCluster() {
    const Keys& k = keys();
    std::ofstream f(config);
    f << fmt::format(
        "[security]\ncurve = true\n\n[master]\nendpoint = \"{}\"\ndata_root = \"{}\"\n"
        "wait_for_slaves_s = 2\npublic_key = \"{}\"\nkey_file = \"{}\"\n",
        master_ep, std::filesystem::path(phantom_path()).parent_path().string(), k.master, k.file("master.key"));
    for (int s = 1; s <= 2; ++s)
      f << fmt::format(
          "\n[[slaves]]\nname = \"slave-{}\"\nendpoint = \"tcp://127.0.0.1:{}\"\npublic_key = \"{}\"\n"
          "key_file = \"{}\"\n",
          s, unused_port(), k.slaves[s - 1], k.file(fmt::format("slave-{}.key", s)));
    f << fmt::format("\n[[clients]]\nname = \"tester\"\npublic_key = \"{}\"\n", k.client);
    REQUIRE(f.flush());
  }
  Background& start(std::vector<std::string> args, const std::string& log) {
    daemons.push_back(std::make_unique<Background>(std::move(args), dir.file(log)));
    return *daemons.back();
  }
  Background& start_master() { return start({VRC_MASTER_BIN, "--config", config}, "master.log"); }
  Background& start_slave(const std::string& name) {
    return start({VRC_SLAVE_BIN, "--config", config, "--name", name}, name + ".log");
  }
  ProcessResult orbit(const std::string& key, const std::string& out, int frames) {
    return run_vrc({"orbit",
                    "phantom.nrrd",
                    "--tf",
                    kTf,
                    "--size",
                    kSize,
                    "--elevation",
                    fmt::format("{}", kElevation),
                    "--frames",
                    std::to_string(frames),
                    "--start-azimuth",
                    "5",
                    "--master",
                    master_ep,
                    "--key",
                    key,
                    "--master-key",
                    keys().file("master.pub"),
                    "--timeout",
                    "20",
                    "--out",
                    out});
  }
};

}  // namespace

TEST_CASE("CURVE on: a listed client's orbit equals vrc render; the slaves and the client were admitted by key") {
  CurveCluster c;
  Background& master = c.start_master();
  REQUIRE_MESSAGE(master.wait_for_output("CURVE is on", 10), master.output());
  Background& s1 = c.start_slave("slave-1");
  Background& s2 = c.start_slave("slave-2");
  REQUIRE_MESSAGE(s1.wait_for_output("registered", 10), s1.output());
  REQUIRE_MESSAGE(s2.wait_for_output("registered", 10), s2.output());

  const std::string out = c.dir.file("out");
  const ProcessResult r = c.orbit(keys().file("client.key"), out, 2);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  check_orbit_output(out, {5.0, 10.0}, 2);
  const std::string log = master.output();
  CHECK_MESSAGE(log.find("accepted the CURVE key of slave slave-1") != std::string::npos, log);
  CHECK_MESSAGE(log.find("accepted the CURVE key of slave slave-2") != std::string::npos, log);
  CHECK_MESSAGE(log.find("accepted the CURVE key of client tester") != std::string::npos, log);
  CHECK(log.find("refused") == std::string::npos);
  // A finished slave offers help to its neighbour, through the neighbour's CURVE inbox.
  const std::string neighbours = s1.output() + s2.output();
  CHECK_MESSAGE(neighbours.find("accepted the CURVE key of slave slave-") != std::string::npos, neighbours);
}

TEST_CASE("CURVE on: a client with an unknown key gets nothing and is told so at once; the master logs its key") {
  CurveCluster c;
  Background& master = c.start_master();
  Background& s1 = c.start_slave("slave-1");
  REQUIRE_MESSAGE(s1.wait_for_output("registered", 10), s1.output());
  const std::string& stranger = keys().stranger;
  const std::string out = c.dir.file("out");

  const ProcessResult r = c.orbit(keys().file("stranger.key"), out, 2);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(r.seconds < 10, describe(r));  // refused, not timed out (--timeout is 20)
  CHECK_MESSAGE(r.err.find("vrc: error: the master at " + c.master_ep +
                           " refused this client's CURVE key: it is not among the [[clients]]") != std::string::npos,
                r.err);
  CHECK(r.err.find(stranger) != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(std::filesystem::path(out) / "frame_0001.png"));
  CHECK_MESSAGE(master.wait_for_output("refused CURVE key " + stranger + " from 127.0.0.1", 5), master.output());
  CHECK(master.output().find("master: job") == std::string::npos);  // no job reached the master

  SUBCASE("and a client with the wrong --master-key hears nothing and is told to check it") {
    // The master cannot decrypt such a handshake and hangs up without a reason.
    const ProcessResult wrong = run_vrc({"orbit", "phantom.nrrd", "--size", kSize, "--frames", "1", "--master",
                                         c.master_ep, "--key", keys().file("client.key"), "--master-key",
                                         keys().file("slave-1.pub"), "--timeout", "2", "--out", out});
    CHECK_MESSAGE(wrong.exit_code == 1, describe(wrong));
    CHECK_MESSAGE(wrong.err.find("within 2 s: is it running and reachable, and is --master-key its public key") !=
                      std::string::npos,
                  wrong.err);
  }
  SUBCASE("and a client without CURVE is told the master wants it") {
    const ProcessResult plain = run_vrc({"orbit", "phantom.nrrd", "--size", kSize, "--frames", "1", "--master",
                                         c.master_ep, "--timeout", "20", "--out", out});
    CHECK_MESSAGE(plain.exit_code == 1, describe(plain));
    CHECK(plain.seconds < 10);
    CHECK_MESSAGE(plain.err.find("has CURVE on and this client off") != std::string::npos, plain.err);
    CHECK_FALSE(std::filesystem::exists(std::filesystem::path(out) / "frame_0001.png"));
  }
}

TEST_CASE("CURVE on: a slave with an unknown key does not join, even under a listed name") {
  CurveCluster c;
  Background& master = c.start_master();
  // An impostor: its own key pair, and its own config naming it slave-1 with that key.
  const std::string& impostor = keys().impostor;
  std::string text;
  {
    std::ifstream f(c.config);
    text.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  const auto at = text.find(keys().slaves[0]);
  REQUIRE(at != std::string::npos);
  text.replace(at, impostor.size(), impostor);
  text.replace(text.find("slave-1.key"), 11, "impostor.key");
  std::ofstream(c.dir.file("impostor.toml")) << text;
  Background& rogue =
      c.start({VRC_SLAVE_BIN, "--config", c.dir.file("impostor.toml"), "--name", "slave-1"}, "impostor.log");
  REQUIRE_MESSAGE(rogue.wait_for_output("CURVE is on", 10), rogue.output());
  CHECK_MESSAGE(master.wait_for_output("refused CURVE key " + impostor + " from 127.0.0.1", 10), master.output());

  // A listed client's job finds no slave.
  const ProcessResult r = c.orbit(keys().file("client.key"), c.dir.file("out"), 1);
  CHECK_MESSAGE(r.exit_code == 1, describe(r));
  CHECK_MESSAGE(r.err.find("no slave registered with the master within 2 s") != std::string::npos, r.err);
  CHECK(rogue.output().find("registered") == std::string::npos);
  CHECK(master.output().find("master: slave") == std::string::npos);  // neither joined nor came back
}

TEST_CASE("vrc keygen never overwrites a key pair") {
  const ProcessResult again = run_vrc({"keygen", "--out", keys().file("client")});
  CHECK(again.exit_code == 1);
  CHECK_MESSAGE(again.err.find("vrc: error: " + keys().file("client.key") + " exists already") != std::string::npos,
                again.err);
  const std::vector<char> pub = file_bytes(keys().file("client.pub"));
  CHECK(std::string(pub.begin(), pub.end()).find(keys().client) != std::string::npos);
}

TEST_CASE(
    "CURVE on: keys are roles: a listed client's key saying Hello as a slave is refused, and the orbit is untouched") {
  CurveCluster c;
  Background& master = c.start_master();
  REQUIRE_MESSAGE(master.wait_for_output("CURVE is on", 10), master.output());
  Background& s1 = c.start_slave("slave-1");
  REQUIRE_MESSAGE(master.wait_for_output("slave slave-1 (1) joined", 10), (master.output() + s1.output()));
  // The client's own key pair, on a DEALER that claims to be slave-2 (listed, not running).
  zmq::context_t ctx;
  zmq::socket_t impostor(ctx, zmq::socket_type::dealer);
  impostor.set(zmq::sockopt::linger, 2000);
  net::make_curve_client(impostor, net::read_key_pair_file(keys().file("client.key")),
                         net::read_public_key_file(keys().file("master.pub")));
  impostor.connect(c.master_ep);
  const std::string hello = proto::encode(proto::Hello{"slave-2", fmt::format("tcp://127.0.0.1:{}", unused_port()), 4});
  impostor.send(zmq::buffer(hello), zmq::send_flags::none);
  REQUIRE_MESSAGE(master.wait_for_output("wrong_role", 10), master.output());
  CHECK(master.output().find("Hello as slave 'slave-2' from the key of 'client tester'") != std::string::npos);
  CHECK(master.output().find("slave slave-2 (") == std::string::npos);
  const std::string out = c.dir.file("roles");
  const ProcessResult r = c.orbit(keys().file("client.key"), out, 2);
  REQUIRE_MESSAGE(r.exit_code == 0, describe(r));
  for (int f = 0; f < 2; ++f)
    CHECK(file_bytes(fmt::format("{}/frame_{:04d}.png", out, f + 1)) == reference_png(5.0 + 5.0 * f));
}
