// Who a CURVE server admits: the ZAP decision on its own, then the daemons'
// setup on real sockets in one process (the ZAP thread, a listed and an
// unlisted client, the client's view of a refusal).
#include <doctest/doctest.h>

#include <chrono>
#include <optional>

#include "net/curve_security.h"
#include "net/handshake_monitor.h"
#include "net/transport.h"
#include "net/zap_policy.h"
#include "tests/support/integration_files.h"

using namespace vrc;
using net::ZapDecision;

namespace {

std::vector<std::string> request(const std::string& mechanism, std::vector<std::string> credentials) {
  std::vector<std::string> r{"1.0", "req-7", "vrc", "10.0.0.9", "", mechanism};
  r.insert(r.end(), credentials.begin(), credentials.end());
  return r;
}

std::string key_bytes(const std::string& z85) { return net::decode_key(z85, "test key"); }

}  // namespace

TEST_CASE("ZAP: only a listed CURVE key is admitted, under its listed name") {
  const auto listed = net::generate_key_pair(), other = net::generate_key_pair();
  net::AllowedKeys allowed;
  allowed.add(listed.public_key, "slave slave-1");
  CHECK(allowed.size() == 1);

  const ZapDecision ok = net::decide_zap(request("CURVE", {key_bytes(listed.public_key)}), allowed);
  CHECK(ok.accepted);
  CHECK(ok.name == "slave slave-1");
  CHECK(ok.key == listed.public_key);
  CHECK(ok.address == "10.0.0.9");
  // RFC 27: version, the request id echoed, status, text, user id, metadata.
  CHECK(ok.reply == std::vector<std::string>{"1.0", "req-7", "200", "OK", "slave slave-1", ""});

  const ZapDecision no = net::decide_zap(request("CURVE", {key_bytes(other.public_key)}), allowed);
  CHECK_FALSE(no.accepted);
  CHECK(no.key == other.public_key);
  CHECK(no.reply ==
        std::vector<std::string>{"1.0", "req-7", "400", "public key not listed in the cluster config", "", ""});
}

TEST_CASE("ZAP: other mechanisms, bad credentials and malformed requests are refused") {
  const auto listed = net::generate_key_pair();
  net::AllowedKeys allowed;
  allowed.add(listed.public_key, "client alice");
  auto status = [&](const std::vector<std::string>& r) {
    const ZapDecision d = net::decide_zap(r, allowed);
    CHECK_FALSE(d.accepted);
    REQUIRE(d.reply.size() == 6);
    CHECK(d.reply[4].empty());  // no user id
    return d.reply[2] + " " + d.reply[3];
  };
  CHECK(status(request("NULL", {})) == "400 only CURVE connections are accepted");
  CHECK(status(request("PLAIN", {"alice", "secret"})) == "400 only CURVE connections are accepted");
  CHECK(status(request("CURVE", {})) == "400 malformed CURVE credentials");
  CHECK(status(request("CURVE", {key_bytes(listed.public_key).substr(1)})) == "400 malformed CURVE credentials");
  CHECK(status(request("CURVE", {key_bytes(listed.public_key), "extra"})) == "400 malformed CURVE credentials");
  auto v2 = request("CURVE", {key_bytes(listed.public_key)});
  v2[0] = "2.0";
  CHECK(status(v2) == "500 unsupported ZAP version");
  CHECK(status({"1.0", "id"}) == "500 malformed ZAP request");
  CHECK(net::decide_zap({}, allowed).reply[1].empty());
}

TEST_CASE("ZAP: a key listed twice or not a key is a config error") {
  const auto k = net::generate_key_pair();
  net::AllowedKeys allowed;
  allowed.add(k.public_key, "slave a");
  CHECK_THROWS_WITH_AS(allowed.add(k.public_key, "slave b"),
                       "the public key of slave b is listed for slave a too: give each its own", net::KeyError);
  CHECK_THROWS_AS(allowed.add("not a key", "client c"), net::KeyError);
}

TEST_CASE("handshake failures are told as what to do about them") {
  CHECK(net::describe_handshake_failure(ZMQ_EVENT_HANDSHAKE_FAILED_AUTH, 400)
            .value()
            .find("refused this client's "
                  "CURVE key") == 0);
  CHECK(net::describe_handshake_failure(ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL, ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
            .value()
            .find("has CURVE on and this client off") == 0);
  CHECK(net::describe_handshake_failure(ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL, ZMQ_PROTOCOL_ERROR_ZMTP_CRYPTOGRAPHIC) ==
        "broke off the handshake (ZMTP protocol error 0x11000001)");
  CHECK_FALSE(net::describe_handshake_failure(ZMQ_EVENT_HANDSHAKE_SUCCEEDED, 0));
  CHECK_FALSE(net::describe_handshake_failure(ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL, 0));
  CHECK_FALSE(net::describe_handshake_failure(ZMQ_EVENT_CONNECTED, 0));
}

namespace {

// A master's config with CURVE on: its key pair on disk, one listed slave and one listed client.
struct CurveCluster {
  test::ScratchDir dir{"curve-zap"};
  net::CurveKeyPair master = net::generate_key_pair(), slave = net::generate_key_pair(),
                    client = net::generate_key_pair();
  ClusterConfig cfg;
  CurveCluster() {
    net::write_key_files(dir.file("master"), master);
    cfg.curve.on = true;
    cfg.curve.master_public_key = master.public_key;
    cfg.curve.master_key_file = dir.file("master.key");
    cfg.slaves.push_back({"slave-1", "tcp://127.0.0.1:1", slave.public_key, ""});
    cfg.curve.clients.push_back({"alice", client.public_key});
  }
};

// Waits (as a hang guard only) for `s` to be readable.
bool readable(zmq::socket_t& s, std::chrono::milliseconds wait) {
  zmq::pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0}};
  return zmq::poll(items, 1, wait) > 0;
}

}  // namespace

TEST_CASE("a CURVE master admits a listed client and refuses an unlisted one, which is told why") {
  CurveCluster c;
  zmq::context_t server_ctx;
  net::DaemonSecurity security = net::DaemonSecurity::for_master(server_ctx, c.cfg, "");
  CHECK(security.on());
  CHECK(security.describe().find("admitting only the 2 public keys") != std::string::npos);
  zmq::socket_t router(server_ctx, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  security.serve(router);
  router.bind("tcp://127.0.0.1:*");
  const std::string endpoint = router.get(zmq::sockopt::last_endpoint);

  zmq::context_t client_ctx;
  // A DEALER speaking CURVE as `own` to the master, or plain (no key).
  auto dealer = [&](const net::CurveKeyPair* own) {
    zmq::socket_t d(client_ctx, zmq::socket_type::dealer);
    d.set(zmq::sockopt::linger, 0);
    if (own) net::make_curve_client(d, *own, c.master.public_key);
    return d;
  };
  // What the client's monitor says after the dealer sent a message; the server must get nothing.
  auto refusal = [&](zmq::socket_t d) {
    net::HandshakeMonitor monitor(client_ctx, d);
    d.connect(endpoint);
    d.send(zmq::str_buffer("let me in"), zmq::send_flags::none);
    // The monitor also tells of connection attempts: read until the failure comes.
    std::optional<std::string> why;
    for (int i = 0; i < 20 && !why && readable(monitor.socket(), std::chrono::seconds(1)); ++i)
      why = monitor.take_failure();
    REQUIRE(why);
    CHECK_FALSE(readable(router, std::chrono::milliseconds(300)));
    return *why;
  };

  SUBCASE("the listed client's message arrives, under the routing id it chose") {
    zmq::socket_t d = dealer(&c.client);
    d.set(zmq::sockopt::routing_id, "alice-1");
    d.connect(endpoint);
    d.send(zmq::str_buffer("hello"), zmq::send_flags::none);
    REQUIRE(readable(router, std::chrono::seconds(20)));
    zmq::message_t id, body;
    REQUIRE(router.recv(id));
    REQUIRE(router.recv(body));
    CHECK(id.to_string() == "alice-1");
    CHECK(body.to_string() == "hello");
    CHECK(std::string(body.gets("User-Id")) == "client alice");
  }
  SUBCASE("an unlisted key: the client's monitor reports the refusal and the server receives nothing") {
    const net::CurveKeyPair stranger = net::generate_key_pair();
    const std::string why = refusal(dealer(&stranger));
    CHECK_MESSAGE(why.find("refused this client's CURVE key") == 0, why);
  }
  SUBCASE("a client without CURVE: the monitor names the mismatch") {
    const std::string why = refusal(dealer(nullptr));
    CHECK_MESSAGE(why.find("has CURVE on and this client off") == 0, why);
  }
}

TEST_CASE("a daemon's own key pair must be the one the config lists for it") {
  CurveCluster c;
  zmq::context_t ctx;
  // slave-1 is listed with a key whose pair is not on disk: the master's file is given instead.
  CHECK_THROWS_WITH_AS(
      net::DaemonSecurity::for_slave(ctx, c.cfg, "slave-1", c.dir.file("master.key")),
      doctest::Contains(("but the config lists " + c.slave.public_key + " for slave 'slave-1'").c_str()),
      net::KeyError);
  CHECK_THROWS_WITH_AS(net::DaemonSecurity::for_slave(ctx, c.cfg, "slave-9", ""),
                       doctest::Contains("slave 'slave-9' must be listed in the config"), net::KeyError);
  c.cfg.curve.master_key_file.clear();
  CHECK_THROWS_WITH_AS(
      net::DaemonSecurity::for_master(ctx, c.cfg, ""),
      doctest::Contains("the master has no key file: set master.key_file in the config or give --key-file"),
      net::KeyError);
  c.cfg.curve.on = false;
  const net::DaemonSecurity off = net::DaemonSecurity::for_master(ctx, c.cfg, "");
  CHECK_FALSE(off.on());
  CHECK(off.describe().find("keep the cluster on a private network") != std::string::npos);
}

TEST_CASE("bind addresses: IPs bind as given, host names bind everywhere") {
  CHECK(net::bind_address("tcp://127.0.0.1:5555") == "tcp://127.0.0.1:5555");
  CHECK(net::bind_address("tcp://master:5555") == "tcp://*:5555");
  CHECK(net::bind_address("ipc:///tmp/x") == "ipc:///tmp/x");
}
