// Hostile input below the state machines: msgpack that claims more than it
// holds, endpoints a peer announces, the rate of rejection lines, the limits
// in the config, and dataset paths that try to leave the data root.
#include <doctest/doctest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <sstream>

#include "common/config/cluster_config.h"
#include "common/config/endpoint.h"
#include "common/system/path_confine.h"
#include "common/volume/volume_io.h"
#include "net/transport.h"
#include "proto/codec.h"
#include "proto/reject_log.h"
#include "tests/support/volume_files.h"

using namespace vrc;
using namespace vrc::proto;
using namespace vrc::net;
namespace fs = std::filesystem;
using namespace std::string_literals;

namespace {

std::string envelope_around(const std::string& body) {
  return std::string("\x93\x01\x0e", 3) + body;  // [version 1, HelpOffer, body]
}

std::string config_error(const std::string& text) {
  test::TempDir dir;
  const std::string path = dir.file("c.toml");
  test::write_file(path, text);
  try {
    load_cluster_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_CASE("msgpack that claims more elements than it holds is refused before anything is allocated") {
  // 2^24 - 1 elements at each of 30 levels: msgpack itself would size each
  // level's objects (some 400 MB a level) before finding the bytes missing.
  std::string nested;
  for (int i = 0; i < 30; ++i) nested += std::string("\xdd\x00\xff\xff\xff", 5);
  const Decoded d = decode(envelope_around(nested));
  CHECK_FALSE(d.message);
  CHECK(d.error.find("claims 16777215 elements, more than the message holds") != std::string::npos);
  // A map counts twice per entry.
  CHECK(
      decode(envelope_around(std::string("\xdf\x00\x00\x00\x10", 5) + std::string(20, '\x01'))).error.find("claims") !=
      std::string::npos);
  // Deep nesting stops at 32 levels, whatever the length of the message.
  const std::string deep = envelope_around(std::string(40, '\x91') + "\x01");
  CHECK(decode(deep).error.find("nested deeper than 32") != std::string::npos);
  // Large messages whose bulk is bytes decode as before.
  ComputationResult big{
      1, 1, 1, {{0, 1 << 20}}, std::vector<char>(16u << 20, 'c'), 4, std::vector<char>(4u << 20, 'w')};
  const Decoded ok = decode(encode(big));
  REQUIRE(ok.message);
  CHECK(std::get<ComputationResult>(*ok.message).colors.size() == 16u << 20);
  CHECK(decode(encode(big), 1000).error.find("over the limit") != std::string::npos);
}

TEST_CASE("receive() drops a multi-part message alone, refuses one over the socket's limit, and takes the next") {
  zmq::context_t ctx;
  zmq::socket_t router(ctx, zmq::socket_type::router), dealer(ctx, zmq::socket_type::dealer);
  limit_message_size(router, 1000);
  router.bind("inproc://hostile-receive");
  dealer.connect("inproc://hostile-receive");
  const std::string good = encode(HelpOffer{1, 2, 3});
  dealer.send(zmq::buffer(good), zmq::send_flags::sndmore);
  dealer.send(zmq::buffer(good), zmq::send_flags::none);
  dealer.send(zmq::buffer(encode(ErrorMsg{std::string(2000, 'x')})), zmq::send_flags::none);
  dealer.send(zmq::buffer(encode(NotifyWork{4, 5, 6})), zmq::send_flags::none);
  const std::uint64_t before = undecodable_messages();
  zmq::pollitem_t items[] = {{router.handle(), 0, ZMQ_POLLIN, 0}};
  zmq::poll(items, 1, std::chrono::milliseconds(5000));
  const auto r = receive(router, true);
  REQUIRE(r);
  const auto* n = std::get_if<NotifyWork>(&r->message);
  REQUIRE(n);
  CHECK(n->job == 4);
  CHECK(undecodable_messages() == before + 2);
}

TEST_CASE("endpoints a slave announces: tcp with a host and a port, or ipc") {
  for (const char* ok : {"tcp://127.0.0.1:5561", "tcp://slave-1:5561", "tcp://[::1]:5561", "tcp://a.b.example:1",
                         "tcp://h:65535", "ipc:///tmp/vrc-slave"})
    CHECK_MESSAGE(valid_endpoint(ok), ok);
  for (const char* bad :
       {"", "x", "tcp://", "tcp://:5561", "tcp://host", "tcp://host:0", "tcp://host:65536", "tcp://host:55555555",
        "tcp://-host:1", "tcp://ho st:1", "udp://host:1", "inproc://x", "tcp://host:1/x", "ipc://", "ipc://a\nb"})
    CHECK_FALSE_MESSAGE(valid_endpoint(bad), bad);
  CHECK_FALSE(valid_endpoint("tcp://" + std::string(300, 'a') + ":1"));
}

TEST_CASE("rejections are logged at most once a second, each line with the count held back") {
  std::ostringstream out;
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(
      std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::ostream_sink_mt>(out)));
  RejectLog log("slave s1");
  for (int i = 0; i < 1000; ++i)  // half a second
    log.reject(10.0 + i * 0.0005, "a bad thing " + std::to_string(i), Refusal::Invalid);
  log.reject(11.0, "the last thing", Refusal::StaleFrame);
  spdlog::set_default_logger(previous);
  const std::string text = out.str();
  CHECK(log.total() == 1001);
  CHECK(log.count(Refusal::Invalid) == 1000);
  CHECK(log.count(Refusal::StaleFrame) == 1);
  CHECK(std::count(text.begin(), text.end(), '\n') == 2);
  CHECK(text.find("slave s1: rejected a bad thing 0 (invalid; 1 rejected in all, 0 not logged since the last line)") !=
        std::string::npos);
  CHECK(text.find("slave s1: rejected the last thing (stale_frame; 1001 rejected in all, 999 not logged since the last "
                  "line)") != std::string::npos);
}

TEST_CASE("limits come from [limits] and VRC_MAX_*, with safe defaults and checked ranges") {
  const Limits defaults;
  CHECK(defaults.max_image_pixels == 8u << 20);
  CHECK(defaults.max_message_bytes == kDefaultMaxMessageBytes);
  test::TempDir dir;
  const std::string path = dir.file("limits.toml");
  test::write_file(path,
                   "[limits]\nmax_image_pixels = 1000\nmax_frames = 7\nmax_volume_bytes = 5000000000\n"
                   "max_message_bytes = 2000000\nmax_jobs_per_client = 2\n");
  setenv("VRC_MAX_FRAMES", "9", 1);
  const ClusterConfig c = load_cluster_config(path);
  unsetenv("VRC_MAX_FRAMES");
  CHECK(c.limits.max_image_pixels == 1000);
  CHECK(c.limits.max_frames == 9);
  CHECK(c.limits.max_volume_bytes == 5000000000ull);
  CHECK(c.limits.max_message_bytes == 2000000);
  CHECK(c.limits.max_jobs_per_client == 2);
  CHECK(config_error("[limits]\nmax_message_bytes = 0\n").find("limits.max_message_bytes must lie in 1..") !=
        std::string::npos);
  CHECK(config_error("[limits]\nmax_volume_bytes = 99999999999999\n").find("limits.max_volume_bytes") !=
        std::string::npos);
  CHECK(config_error("[limits]\nmax_frames = \"all\"\n").find("must be an integer") != std::string::npos);
  setenv("VRC_MAX_JOBS_PER_CLIENT", "-1", 1);
  CHECK(config_error("").find("VRC_MAX_JOBS_PER_CLIENT must lie in 1..10000, not -1") != std::string::npos);
  unsetenv("VRC_MAX_JOBS_PER_CLIENT");
}

TEST_CASE("dataset paths stay below the data root: no '..', no symlink out, no NUL") {
  test::TempDir dir;
  const fs::path root = fs::path(dir.file("root")), outside = fs::path(dir.file("outside"));
  fs::create_directories(root / "sub");
  fs::create_directories(outside);
  test::write_file((outside / "secret.nrrd").string(), "x");
  test::write_file((root / "sub" / "in.nrrd").string(), "x");
  fs::create_directory_symlink(outside, root / "link-out");
  fs::create_symlink(root / "sub" / "in.nrrd", root / "link-in.nrrd");

  CHECK(confined_path(root, "sub/in.nrrd") == fs::canonical(root / "sub" / "in.nrrd"));
  CHECK(confined_path(root, (root / "sub" / "in.nrrd").string()));
  CHECK(confined_path(root, "sub/../sub/in.nrrd"));
  CHECK(confined_path(root, "link-in.nrrd") == fs::canonical(root / "sub" / "in.nrrd"));
  CHECK(confined_path(root, "not-yet-there.nrrd"));
  CHECK_FALSE(confined_path(root, "../outside/secret.nrrd"));
  CHECK_FALSE(confined_path(root, "sub/../../outside/secret.nrrd"));
  CHECK_FALSE(confined_path(root, (outside / "secret.nrrd").string()));
  CHECK_FALSE(confined_path(root, "link-out/secret.nrrd"));
  CHECK_FALSE(confined_path(root, "link-out"));
  CHECK_FALSE(confined_path(root, "."));
  CHECK_FALSE(confined_path(root, "sub/in.nrrd\0/../../../outside/secret.nrrd"s));
}

TEST_CASE("a header below the root may not name a data file outside it; a volume past the limit is refused") {
  test::TempDir dir;
  const fs::path root = fs::path(dir.file("root"));
  fs::create_directories(root);
  const test::Sample s = test::make_sample(ScalarType::Int16);
  const test::Layout detached{.detached = true};
  const auto raw = test::voxel_bytes(s, false);
  test::write_file(dir.file("outside.raw"), {}, raw);
  test::write_file((root / "inside.raw").string(), {}, raw);
  fs::create_symlink(dir.file("outside.raw"), root / "link.raw");
  LoadLimits confined;
  confined.confine_to = root.string();
  auto error = [&](const std::string& header_name, const std::string& header) {
    const std::string path = (root / header_name).string();
    test::write_file(path, header);
    try {
      load_volume(path, confined);
    } catch (const VolumeError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  };
  CHECK(error("a.nhdr", test::nrrd_header(s, detached, "inside.raw")) == "loaded");
  CHECK(error("b.nhdr", test::nrrd_header(s, detached, "../outside.raw")).find("is outside the data root") !=
        std::string::npos);
  CHECK(error("c.nhdr", test::nrrd_header(s, detached, dir.file("outside.raw"))).find("is outside the data root") !=
        std::string::npos);
  CHECK(error("d.nhdr", test::nrrd_header(s, detached, "link.raw")).find("is outside the data root") !=
        std::string::npos);
  CHECK(error("e.mhd", test::metaimage_header(s, detached, "../outside.raw")).find("is outside the data root") !=
        std::string::npos);
  CHECK(error("f.mhd", test::metaimage_header(s, detached, "inside.raw")) == "loaded");
  // Unconfined (vrc render on the user's own files), the same header loads.
  CHECK(load_volume((root / "b.nhdr").string()).dims == s.dims);

  LoadLimits small;
  small.max_voxel_bytes = 100;  // the sample has 5 x 4 x 3 int16: 120 bytes
  CHECK_THROWS_WITH_AS(load_volume((root / "a.nhdr").string(), small),
                       doctest::Contains("120 bytes of voxels exceeds the limit of 100 bytes"), VolumeError);
}

TEST_CASE("a rate limit lets a burst of lines through a second, holds back the rest, and says how many") {
  RateLimit limit(1.0, 3);
  std::uint64_t held = 99;
  int allowed = 0;
  for (int i = 0; i < 1000; ++i) allowed += limit.allow(5.0 + i * 0.0005, held);  // half a second
  CHECK(allowed == 3);
  CHECK(limit.allow(6.1, held));
  CHECK(held == 997);
  CHECK(printable("a\x1b[2Jb\nc\\") == "a\\x1b[2Jb\\x0ac\\x5c");
  CHECK(printable(std::string(300, 'x'), 10) == "xxxxxxxxxx...");
}
