#include "common/config/config_keys.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <vector>

#include "common/config/cluster_config.h"

namespace vrc {

namespace {

// Table -> its keys. [[slaves]] and [[clients]] are arrays of such tables.
const std::map<std::string, std::string>& known_tables() {
  static const std::map<std::string, std::string> tables{
      {"master", "endpoint,data_root,heartbeat_ms,liveness,wait_for_slaves_s,public_key,key_file"},
      {"cluster", "processes,minimum_cooperate_limit,brick_size,pack_pixels"},
      {"limits", "max_image_pixels,max_frames,max_volume_bytes,max_message_bytes,max_jobs_per_client,max_bricks"},
      {"security", "curve"},
      {"slaves", "name,endpoint,public_key,key_file"},
      {"clients", "name,public_key"},
  };
  return tables;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// `prefix`: the table a key is in ("master."), for the message.
std::string unknown(const std::string& path, const std::string& what, const std::string& prefix,
                    const std::string& name, const std::string& known) {
  const std::string near = nearest_key(name, known);
  return path + ": unknown " + what + " '" + prefix + name + "'" +
         (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; known: " + known;
}

void check_table(const toml::table& t, const std::string& path, const std::string& name, const std::string& keys) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    std::istringstream list(keys);
    bool found = false;
    for (std::string known; std::getline(list, known, ',');) found = found || known == key;
    if (!found) throw ConfigError(unknown(path, "key", name + ".", key, keys));
  }
}

}  // namespace

std::string nearest_key(const std::string& name, const std::string& known) {
  std::istringstream list(known);
  std::string best;
  std::size_t best_distance = 0;
  for (std::string k; std::getline(list, k, ',');) {
    const std::size_t d = edit_distance(name, k);
    if (best.empty() || d < best_distance) best = k, best_distance = d;
  }
  // Past a third of the name, it is another word, not a typo.
  return best_distance <= std::max<std::size_t>(2, name.size() / 3) ? best : std::string();
}

void check_known_keys(const toml::table& config, const std::string& path) {
  std::string tables;
  for (const auto& [name, keys] : known_tables()) tables += (tables.empty() ? "" : ",") + name;
  for (const auto& [k, v] : config) {
    const std::string name(k.str());
    const auto it = known_tables().find(name);
    if (it == known_tables().end()) throw ConfigError(unknown(path, "table", "", name, tables));
    if (const toml::table* t = v.as_table()) check_table(*t, path, name, it->second);
    if (const toml::array* a = v.as_array())
      for (const auto& entry : *a)
        if (const toml::table* t = entry.as_table()) check_table(*t, path, name, it->second);
  }
}

}  // namespace vrc
