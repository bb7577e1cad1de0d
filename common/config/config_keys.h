// The keys a cluster config may hold, so that a misspelt one ("hearbeat_ms")
// is an error naming it and the nearest known key, not a default silently
// kept.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace vrc {

// Throws ConfigError (cluster_config.h) for the first unknown table or key.
void check_known_keys(const toml::table& config, const std::string& path);

// The known name nearest `name` by edit distance among `known` (comma-separated), or "".
std::string nearest_key(const std::string& name, const std::string& known);

}  // namespace vrc
