#include "common/config/curve_config.h"

#include <filesystem>

namespace vrc {

namespace {

std::string optional_string(const toml::node_view<const toml::node>& n, const std::string& path,
                            const std::string& key) {
  if (!n) return {};
  if (!n.is_string()) throw ConfigError(path + ": " + key + " must be a string");
  return *n.value<std::string>();
}

}  // namespace

void read_curve_config(const toml::table& t, const std::string& path, ClusterConfig& c) {
  CurveConfig& curve = c.curve;
  if (const auto on = t["security"]["curve"]) {
    if (!on.is_boolean()) throw ConfigError(path + ": security.curve must be true or false");
    curve.on = *on.value<bool>();
  }
  // Key files sit beside the config wherever it is started from.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto key_file = [&](const toml::node_view<const toml::node>& n, const std::string& key) {
    const std::string f = optional_string(n, path, key);
    return f.empty() || std::filesystem::path(f).is_absolute() ? f : (dir / f).lexically_normal().string();
  };
  auto needed = [&](const std::string& value, const std::string& key) {
    if (curve.on && value.empty())
      throw ConfigError(path + ": security.curve is on, so " + key + " is needed (`vrc keygen` makes key pairs)");
  };
  curve.master_public_key = optional_string(t["master"]["public_key"], path, "master.public_key");
  curve.master_key_file = key_file(t["master"]["key_file"], "master.key_file");
  needed(curve.master_public_key, "master.public_key");

  if (const toml::array* slaves = t["slaves"].as_array())
    for (std::size_t i = 0; i < slaves->size() && i < c.slaves.size(); ++i) {
      const toml::node_view<const toml::node> s{(*slaves)[i]};
      SlaveEntry& e = c.slaves[i];
      const std::string where = "slave '" + e.name + "': ";
      e.public_key = optional_string(s["public_key"], path, where + "public_key");
      e.key_file = key_file(s["key_file"], where + "key_file");
      needed(e.public_key, where + "public_key");
    }

  if (const auto clients = t["clients"]) {
    if (!clients.is_array_of_tables()) throw ConfigError(path + ": [[clients]] must be an array of tables");
    for (const auto& node : *clients.as_array()) {
      const toml::node_view<const toml::node> n{node};
      NamedKey k{optional_string(n["name"], path, "clients.name"),
                 optional_string(n["public_key"], path, "clients.public_key")};
      if (k.name.empty() || k.public_key.empty())
        throw ConfigError(path + ": every [[clients]] entry needs name and public_key strings");
      for (const NamedKey& other : curve.clients)
        if (other.name == k.name) throw ConfigError(path + ": client name '" + k.name + "' appears twice");
      curve.clients.push_back(std::move(k));
    }
  }
}

}  // namespace vrc
