// CURVE key files (`vrc keygen`'s NAME.key and NAME.pub) and the config's
// security keys: what is read back, and every way a key can be wrong.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "common/config/cluster_config.h"
#include "net/curve_keys.h"
#include "tests/support/integration_files.h"

using namespace vrc;
using net::KeyError;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

void write_text(const std::string& path, const std::string& text, mode_t mode = 0600) {
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
}

}  // namespace

TEST_CASE("vrc keygen's files: a secret key pair (mode 0600) and its public half, read back as written") {
  test::ScratchDir dir("curve-keys");
  const net::CurveKeyPair pair = net::generate_key_pair();
  CHECK(pair.public_key.size() == 40);
  CHECK(pair.secret_key.size() == 40);
  CHECK(pair.public_key != pair.secret_key);
  const std::string base = dir.file("node");
  net::write_key_files(base, pair);

  struct stat st {};
  REQUIRE(::stat((base + ".key").c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0600);
  const net::CurveKeyPair back = net::read_key_pair_file(base + ".key");
  CHECK(back.public_key == pair.public_key);
  CHECK(back.secret_key == pair.secret_key);
  CHECK(net::read_public_key_file(base + ".pub") == pair.public_key);
  CHECK(net::read_public_key_file(base + ".key") == pair.public_key);
  // The public file carries no secret.
  std::ifstream pub(base + ".pub");
  const std::string pub_text((std::istreambuf_iterator<char>(pub)), std::istreambuf_iterator<char>());
  CHECK(pub_text.find(pair.secret_key) == std::string::npos);

  SUBCASE("it never overwrites a key") {
    const std::string e = error_of([&] { net::write_key_files(base, net::generate_key_pair()); });
    CHECK_MESSAGE(e.find("node.key exists already") != std::string::npos, e);
    CHECK(net::read_key_pair_file(base + ".key").secret_key == pair.secret_key);
  }
  SUBCASE("a secret key file others may read is refused, as ssh does") {
    ::chmod((base + ".key").c_str(), 0640);
    const std::string e = error_of([&] { net::read_key_pair_file(base + ".key"); });
    CHECK_MESSAGE(e.find("mode 640): chmod 600 it") != std::string::npos, e);
  }
  SUBCASE("two halves that do not belong together are refused") {
    const net::CurveKeyPair other = net::generate_key_pair();
    write_text(dir.file("mixed.key"),
               "public_key = \"" + pair.public_key + "\"\nsecret_key = \"" + other.secret_key + "\"\n");
    const std::string e = error_of([&] { net::read_key_pair_file(dir.file("mixed.key")); });
    CHECK_MESSAGE(e.find("public_key is not the public half of secret_key") != std::string::npos, e);
  }
}

TEST_CASE("bad key files get one line naming the file and what is wrong") {
  test::ScratchDir dir("curve-bad-keys");
  const net::CurveKeyPair pair = net::generate_key_pair();
  auto err = [&](const std::string& text) {
    write_text(dir.file("k.key"), text);
    return error_of([&] { net::read_key_pair_file(dir.file("k.key")); });
  };
  CHECK(error_of([&] { net::read_key_pair_file(dir.file("none.key")); }).find("none.key: cannot read") !=
        std::string::npos);
  CHECK(error_of([&] { net::read_public_key_file(dir.file("none.pub")); }).find("none.pub: no such key file") !=
        std::string::npos);
  CHECK(err("this is = not toml =").find("k.key: not a vrc key file") != std::string::npos);
  CHECK(err("public_key = \"" + pair.public_key + "\"\n").find("k.key: secret_key is missing") != std::string::npos);
  // One character short, and one character outside the Z85 alphabet.
  CHECK(err("public_key = \"" + pair.public_key.substr(1) + "\"\nsecret_key = \"" + pair.secret_key + "\"\n")
            .find("k.key: public_key: not a CURVE key (40 characters of Z85 text") != std::string::npos);
  CHECK(err("public_key = \"" + pair.public_key + "\"\nsecret_key = \"~" + pair.secret_key.substr(1) + "\"\n")
            .find("k.key: secret_key: not a CURVE key") != std::string::npos);
}

TEST_CASE("Z85 keys decode to 32 bytes and encode back") {
  const net::CurveKeyPair pair = net::generate_key_pair();
  const std::string bytes = net::decode_key(pair.public_key, "k");
  CHECK(bytes.size() == 32);
  CHECK(net::encode_key(bytes) == pair.public_key);
  CHECK_THROWS_AS(net::decode_key("", "k"), KeyError);
}

TEST_CASE("the example server key pair of zmq_curve(7) reads back as a pair") {
  test::ScratchDir dir("curve-known");
  write_text(dir.file("server.key"),
             "public_key = \"rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf7\"\n"
             "secret_key = \"JTKVSB%%)wK0E.X)V>+}o?pNmC{O&4W4b!Ni{Lh6\"\n");
  CHECK(net::read_key_pair_file(dir.file("server.key")).public_key == "rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf7");
}

TEST_CASE("the config's security keys: curve on needs every key, key files sit beside the config") {
  test::ScratchDir dir("curve-config");
  const std::string path = dir.file("c.toml");
  const std::string cluster =
      "[master]\npublic_key = \"M\"\nkey_file = \"keys/master.key\"\n"
      "[[slaves]]\nname = \"s1\"\nendpoint = \"tcp://127.0.0.1:1\"\npublic_key = \"S1\"\nkey_file = \"/abs/s1.key\"\n"
      "[[clients]]\nname = \"alice\"\npublic_key = \"A\"\n";
  auto load = [&](const std::string& text) {
    write_text(path, text, 0644);
    return load_cluster_config(path);
  };
  auto err = [&](const std::string& text) { return error_of([&] { load(text); }); };

  const ClusterConfig off = load(cluster);
  CHECK_FALSE(off.curve.on);
  const ClusterConfig c = load("[security]\ncurve = true\n" + cluster);
  CHECK(c.curve.on);
  CHECK(c.curve.master_public_key == "M");
  CHECK(c.curve.master_key_file == (dir.path() / "keys/master.key").string());
  REQUIRE(c.slaves.size() == 1);
  CHECK(c.slaves[0].public_key == "S1");
  CHECK(c.slaves[0].key_file == "/abs/s1.key");
  REQUIRE(c.curve.clients.size() == 1);
  CHECK(c.curve.clients[0].name == "alice");
  CHECK(c.curve.clients[0].public_key == "A");

  CHECK(err("[security]\ncurve = 1\n").find("security.curve must be true or false") != std::string::npos);
  CHECK(err("[security]\ncurve = true\n").find("so master.public_key is needed") != std::string::npos);
  CHECK(err("[security]\ncurve = true\n[master]\npublic_key = \"M\"\n[[slaves]]\nname = \"s1\"\nendpoint = "
            "\"tcp://h:1\"\n")
            .find("slave 's1': public_key is needed") != std::string::npos);
  CHECK(err("[[clients]]\nname = \"a\"\n").find("every [[clients]] entry needs name and public_key") !=
        std::string::npos);
  CHECK(err("[[clients]]\nname = \"a\"\npublic_key = \"A\"\n[[clients]]\nname = \"a\"\npublic_key = \"B\"\n")
            .find("client name 'a' appears twice") != std::string::npos);
  CHECK(err("[master]\npublic_key = 5\n").find("master.public_key must be a string") != std::string::npos);
}

TEST_CASE("the shipped CURVE example config loads, with every key listed") {
  const char* src = std::getenv("VRC_SOURCE_DIR");
  REQUIRE(src);
  const ClusterConfig c = load_cluster_config(std::string(src) + "/configs/curve-example.toml");
  CHECK(c.curve.on);
  CHECK(net::decode_key(c.curve.master_public_key, "master").size() == 32);
  REQUIRE(c.slaves.size() == 3);
  for (const SlaveEntry& s : c.slaves) {
    CHECK(net::decode_key(s.public_key, s.name).size() == 32);
    CHECK_FALSE(s.key_file.empty());
  }
  REQUIRE_FALSE(c.curve.clients.empty());
  CHECK(net::decode_key(c.curve.clients[0].public_key, "client").size() == 32);
}
