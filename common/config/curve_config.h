// The CurveZMQ part of the cluster config: [security], master.public_key and
// key_file, the slaves' public_key and key_file, [[clients]].
#pragma once

#include <toml++/toml.h>

#include <string>

#include "common/config/cluster_config.h"

namespace vrc {

// After the slaves are read: adds their keys. Throws ConfigError naming the file and key.
void read_curve_config(const toml::table& t, const std::string& path, ClusterConfig& c);

}  // namespace vrc
