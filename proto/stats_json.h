// Statistics as JSON, the same keys wherever they are shown: a slave's frame
// statistics in a frame's (stats.json of `vrc orbit`, made by the client from
// the master's FrameDelivery) and the master's status report (`vrc status --json`).
#pragma once

#include <nlohmann/json.hpp>

#include "messages.h"

namespace vrc::proto {

nlohmann::json to_json(const SlaveFrameStats& s);
// A slave's entry in a frame's "slaves", at `position` in the frame's order.
nlohmann::json to_json(const SlaveReport& r, std::size_t position);
// The frame's statistics: the master's stats_json with its slaves added. A
// stats_json that is not a JSON object is kept as the text "stats_unreadable".
std::string frame_stats_json(const FrameDelivery& d);
nlohmann::json to_json(const StatusReport& r);

}  // namespace vrc::proto
