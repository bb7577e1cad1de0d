#include "common/render/render_stats.h"

#include <algorithm>

namespace vrc {

nlohmann::json cost_summary(const std::vector<std::uint32_t>& cost) {
  if (cost.empty()) return {{"min", 0}, {"max", 0}, {"mean", 0.0}, {"total", 0}};
  std::uint64_t total = 0;
  for (auto c : cost) total += c;
  const auto [lo, hi] = std::minmax_element(cost.begin(), cost.end());
  return {{"min", *lo}, {"max", *hi}, {"mean", static_cast<double>(total) / cost.size()}, {"total", total}};
}

nlohmann::json frame_stats(const FrameSetup& frame, const RenderCounters& c, const std::vector<std::uint32_t>& cost) {
  const auto& d = frame.meta.dims();
  return {{"camera", to_json(frame.camera)},
          {"settings", to_json(frame.settings, frame.meta, frame.tf)},
          {"image", {{"width", frame.width}, {"height", frame.height}}},
          {"volume",
           {{"dims", {d[0], d[1], d[2]}},
            {"spacing", {frame.meta.spacing.x, frame.meta.spacing.y, frame.meta.spacing.z}},
            {"type", scalar_name(frame.meta.type)},
            {"bricks", frame.meta.grid.brick_count()},
            {"bricks_transparent", frame.transparent_bricks()},
            {"blocks", frame.meta.grid.block_count()},
            {"blocks_transparent", std::count(frame.skippable.begin(), frame.skippable.end(), 1)},
            {"content_hash", frame.meta.content_hash}}},
          {"samples_total", c.samples},
          {"samples_skipped", c.samples_skipped},
          {"samples_saved_by_termination", c.samples_terminated},
          {"block_visits_skipped", c.blocks_skipped},
          {"bricks_read", c.bricks_read},
          {"bricks_unread", frame.meta.grid.brick_count() - c.bricks_read},
          {"cost", cost_summary(cost)}};
}

}  // namespace vrc
