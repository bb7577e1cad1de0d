#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/config/cluster_config.h"

using namespace vrc;

namespace {
std::string write_temp(const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("vrc_cfg_" + std::to_string(std::rand()) + ".toml");
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST_CASE("the shipped local config lists a master and three slaves in order") {
  const char* src = std::getenv("VRC_SOURCE_DIR");
  REQUIRE(src);
  const ClusterConfig c = load_cluster_config(std::string(src) + "/configs/local.toml");
  CHECK(c.master_endpoint == "tcp://127.0.0.1:5555");
  REQUIRE(c.slaves.size() == 3);
  CHECK(c.slaves[0].name == "slave-1");
  CHECK(c.slaves[2].endpoint == "tcp://127.0.0.1:5563");
  CHECK(c.processes == 40);
  CHECK(c.minimum_cooperate_limit == 10);
}

TEST_CASE("environment variables override the file") {
  const std::string p = write_temp("[cluster]\nprocesses = 8\n");
  setenv("VRC_PROCESSES", "12", 1);
  setenv("VRC_MASTER_ENDPOINT", "tcp://master:6000", 1);
  const ClusterConfig c = load_cluster_config(p);
  unsetenv("VRC_PROCESSES");
  unsetenv("VRC_MASTER_ENDPOINT");
  CHECK(c.processes == 12);
  CHECK(c.master_endpoint == "tcp://master:6000");
}

TEST_CASE("bad configs name the file and the key") {
  auto err = [](const std::string& text) {
    try {
      load_cluster_config(write_temp(text));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err("[cluster]\nprocesses = 0\n").find("cluster.processes") != std::string::npos);
  CHECK(err("[cluster]\nprocesses = \"many\"\n").find("must be an integer") != std::string::npos);
  CHECK(err("[[slaves]]\nname = \"a\"\n").find("name and endpoint") != std::string::npos);
  CHECK(err("[[slaves]]\nname=\"a\"\nendpoint=\"tcp://h:1\"\n[[slaves]]\nname=\"a\"\nendpoint=\"tcp://h:2\"\n")
            .find("twice") != std::string::npos);
  CHECK(err("this is not toml").find("line") != std::string::npos);
  CHECK(
      err("[cluster]\npack_pixels = \"zip\"\n").find("cluster.pack_pixels must be \"plain\", \"lz4\" or \"deflate\"") !=
      std::string::npos);
  CHECK(err("[cluster]\npack_pixels = true\n").find("cluster.pack_pixels must be") != std::string::npos);
  // The key it replaced says what to write instead.
  CHECK(err("[cluster]\ndeflate_pixels = true\n")
            .find("cluster.deflate_pixels is now cluster.pack_pixels = \"deflate\"") != std::string::npos);
  // Misspelt keys and tables are errors that name the nearest known one.
  CHECK(err("[master]\nhearbeat_ms = 500\n").find("unknown key 'master.hearbeat_ms' (did you mean 'heartbeat_ms'?)") !=
        std::string::npos);
  CHECK(err("[limit]\nmax_frames = 5\n").find("unknown table 'limit' (did you mean 'limits'?)") != std::string::npos);
  CHECK(err("[[slaves]]\nname=\"a\"\nendpoint=\"tcp://h:1\"\nport=5\n").find("unknown key 'slaves.port'") !=
        std::string::npos);
  CHECK(err("[cluster]\nzzzzzzzz = 1\n").find("did you mean") == std::string::npos);
  // Endpoints and names are checked as the config is read, not when a connect fails.
  CHECK(err("[[slaves]]\nname=\"a\"\nendpoint=\"tcp://h:70000\"\n").find("slave a's endpoint 'tcp://h:70000'") !=
        std::string::npos);
  CHECK(err("[[slaves]]\nname=\"a b\"\nendpoint=\"tcp://h:1\"\n").find("slave name 'a b' must be") !=
        std::string::npos);
  CHECK(err("[master]\nendpoint=\"127.0.0.1:5555\"\n").find("master.endpoint '127.0.0.1:5555' is not tcp://") !=
        std::string::npos);
  setenv("VRC_BRICK_SIZE", "abc", 1);
  CHECK(err("").find("VRC_BRICK_SIZE") != std::string::npos);
  unsetenv("VRC_BRICK_SIZE");
}

TEST_CASE("cluster.pack_pixels: LZ4 unless the config names another") {
  CHECK(load_cluster_config("").pack_pixels == PixelPacking::Lz4);
  for (const auto& [name, packing] : {std::pair{"plain", PixelPacking::Plain}, std::pair{"lz4", PixelPacking::Lz4},
                                      std::pair{"deflate", PixelPacking::Deflate}})
    CHECK(load_cluster_config(write_temp(std::string("[cluster]\npack_pixels = \"") + name + "\"\n")).pack_pixels ==
          packing);
}
