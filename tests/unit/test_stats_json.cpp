// A frame's statistics as the client makes them from the master's
// FrameDelivery: the master's frame-level JSON with each slave's part added
// in the frame's order, the slave's own counts or a note that they are missing.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "proto/stats_json.h"

using namespace vrc::proto;

TEST_CASE("a frame's statistics: the master's JSON, and its slaves in order, reported or missing") {
  FrameDelivery d{1, 3, 2, 2, 0, {{0, 4, 0}}, R"({"frame": 3, "wall_s": 0.5})", {}};
  SlaveReport reported{7, "s7", 3, 0, 4, false, false, false, 0, true, {}};
  reported.stats.cost = 1234;
  reported.stats.busy_s = 0.25;
  d.slaves = {reported, {9, "s9", 1, 3, 0, true, false, true, 2, false, {}}};
  const auto j = nlohmann::json::parse(frame_stats_json(d));
  CHECK(j["frame"] == 3);
  CHECK(j["wall_s"] == 0.5);
  REQUIRE(j["slaves"].size() == 2);
  const auto& a = j["slaves"][0];
  CHECK(a["id"] == 7);
  CHECK(a["name"] == "s7");
  CHECK(a["position"] == 0);
  CHECK(a["computed"] == 4);
  CHECK(a["cost"] == 1234);
  CHECK(a["busy_s"] == 0.25);
  CHECK_FALSE(a.contains("stats_missing"));
  const auto& b = j["slaves"][1];
  CHECK(b["position"] == 1);
  CHECK(b["assigned_first"] == 3);
  CHECK(b["lost"] == true);
  CHECK(b["dropped"] == true);
  CHECK(b["pixels_refused"] == 2);
  CHECK(b["stats_missing"] == true);
  CHECK_FALSE(b.contains("cost"));
}

TEST_CASE("a frame's statistics that are not a JSON object, or not UTF-8, are kept as text, not thrown on") {
  FrameDelivery d{1, 2, 1, 1, 0, {{0, 1, 0}}, "[1, 2", {}};
  auto j = nlohmann::json::parse(frame_stats_json(d));
  CHECK(j["frame"] == 2);
  CHECK(j["stats_unreadable"] == "[1, 2");
  CHECK(j["slaves"].empty());
  d.stats_json = "\xff\xfe";
  j = nlohmann::json::parse(frame_stats_json(d));
  CHECK(j["stats_unreadable"].get<std::string>() == "\xef\xbf\xbd\xef\xbf\xbd");  // replacement characters
}
