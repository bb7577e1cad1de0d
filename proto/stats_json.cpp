#include "stats_json.h"

namespace vrc::proto {

nlohmann::json to_json(const SlaveFrameStats& s) {
  return {{"assigned_reported", s.assigned},
          {"computed_reported", s.computed},
          {"cost", s.cost},
          {"busy_s", s.busy_s},
          {"idle_s", s.idle_s},
          {"busy_cpu_s", s.busy_cpu_s},
          {"help_offers_sent", s.help_offers_sent},
          {"help_offers_accepted", s.help_offers_accepted},
          {"help_offers_refused", s.help_offers_refused},
          {"pixels_given", s.pixels_given},
          {"pixels_received", s.pixels_received},
          {"notify_work_sent", s.notify_work_sent},
          {"voxel_requests_sent", s.voxel_requests_sent},
          {"voxel_requests_forwarded", s.voxel_requests_forwarded},
          {"voxel_requests_served", s.voxel_requests_served},
          {"bricks_moved_out", s.bricks_moved_out},
          {"bricks_copied_out", s.bricks_copied_out},
          {"bricks_from_master", s.bricks_from_master},
          {"bytes_received", s.bytes_received},
          {"bytes_from_master", s.bytes_from_master},
          {"bricks_held", s.bricks_held},
          {"held_bytes", s.held_bytes},
          {"peak_rss_bytes", s.peak_rss_bytes},
          {"bricks_read", s.bricks_read},
          {"dealt_bricks_awaited", s.dealt_bricks_awaited},
          {"samples", s.samples},
          {"samples_skipped", s.samples_skipped},
          {"samples_saved_by_termination", s.samples_terminated},
          {"block_visits_skipped", s.blocks_skipped},
          {"messages_sent", s.messages_sent},
          {"messages_received", s.messages_received}};
}

nlohmann::json to_json(const SlaveReport& r, std::size_t position) {
  nlohmann::json j{{"id", r.id},
                   {"name", r.name},
                   {"position", position},
                   {"assigned", r.assigned},
                   {"assigned_first", r.assigned_first},
                   {"computed", r.computed},
                   {"lost", r.lost},
                   {"stalled", r.stalled},
                   {"dropped", r.dropped},
                   {"pixels_refused", r.pixels_refused}};
  if (r.reported) j.update(to_json(r.stats));
  else j["stats_missing"] = true;
  return j;
}

std::string frame_stats_json(const FrameDelivery& d) {
  nlohmann::json j = nlohmann::json::parse(d.stats_json, nullptr, false);
  if (j.is_discarded() || !j.is_object()) j = nlohmann::json{{"frame", d.frame}, {"stats_unreadable", d.stats_json}};
  nlohmann::json& slaves = j["slaves"] = nlohmann::json::array();
  for (std::size_t i = 0; i < d.slaves.size(); ++i) slaves.push_back(to_json(d.slaves[i], i));
  // A master's text need not be UTF-8: shown with replacement characters rather than thrown on.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

nlohmann::json to_json(const StatusReport& r) {
  nlohmann::json slaves = nlohmann::json::array();
  for (const SlaveStatus& s : r.slaves) {
    nlohmann::json j{{"id", s.id},       {"name", s.name},         {"endpoint", s.endpoint},
                     {"alive", s.alive}, {"silent_s", s.silent_s}, {"bricks_held", s.bricks_held}};
    if (s.last_frame > 0) {
      nlohmann::json last{{"job", s.last_job},
                          {"frame", s.last_frame},
                          {"lost", s.lost_in_last_frame},
                          {"assigned", s.assigned},
                          {"computed", s.computed}};
      if (s.stats_reported) last.update(to_json(s.last));
      j["last_frame"] = std::move(last);
    }
    slaves.push_back(std::move(j));
  }
  nlohmann::json j{{"heartbeat_ms", r.heartbeat_ms},
                   {"liveness", r.liveness},
                   {"jobs_queued", r.jobs_queued},
                   {"rejected", r.rejected},
                   {"slaves", std::move(slaves)}};
  if (r.job) j["job"] = {{"id", r.job}, {"frame", r.frame}, {"frames", r.frames}};
  return j;
}

}  // namespace vrc::proto
