// Statistics as JSON, the same keys wherever they are shown: a slave's frame
// statistics in the master's per-frame stats (stats.json of `vrc orbit`) and
// the master's status report (`vrc status --json`).
#pragma once

#include <nlohmann/json.hpp>

#include "messages.h"

namespace vrc::proto {

nlohmann::json to_json(const SlaveFrameStats& s);
nlohmann::json to_json(const StatusReport& r);

}  // namespace vrc::proto
