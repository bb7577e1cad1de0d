#include "accuracy_sweep.h"

#include <algorithm>
#include <cstdio>

namespace vrc::cli {

SweepPoint default_point() {
  const RenderSettings d;
  SweepPoint p;
  p.step_voxels = 0.5;  // effective_step() of a step of 0: half the smallest spacing
  p.early_termination = d.early_termination;
  p.skip_empty = d.skip_empty;
  p.preintegrate = d.preintegrate;
  p.shading = d.shading.enabled;
  return p;
}

std::vector<SweepPoint> sweep_points(const SweepSpec& spec) {
  std::vector<SweepPoint> out;
  auto add = [&](const SweepPoint& p) {
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  };
  const SweepPoint d = default_point();
  for (bool shading : {true, false}) {
    SweepPoint p = d;
    p.shading = shading;
    for (double step : spec.steps_voxels)
      for (bool pre : {false, true}) {
        SweepPoint q = p;
        q.step_voxels = step;
        q.preintegrate = pre;
        add(q);
      }
    for (double ert : spec.early_terminations) {
      SweepPoint q = p;
      q.early_termination = ert;
      add(q);
    }
    SweepPoint q = p;
    q.skip_empty = false;
    add(q);
  }
  return out;
}

RenderSettings settings_of(const SweepPoint& p, const RenderSettings& base, double voxel_mm) {
  RenderSettings s = base;
  s.step_mm = p.step_voxels * voxel_mm;
  s.early_termination = p.early_termination;
  s.skip_empty = p.skip_empty;
  s.preintegrate = p.preintegrate;
  s.shading.enabled = p.shading;
  return s;
}

std::string point_label(const SweepPoint& p) {
  const SweepPoint d = default_point();
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g v", p.step_voxels);
  std::string s = buf;
  if (p.preintegrate) s += " pre";
  if (p.early_termination != d.early_termination) {
    std::snprintf(buf, sizeof buf, " ert %g", p.early_termination);
    s += buf;
  }
  if (!p.skip_empty) s += " no skip";
  return s;
}

void mark_pareto(std::vector<SweepRow>& rows) {
  for (auto& r : rows) {
    r.pareto = std::none_of(rows.begin(), rows.end(), [&](const SweepRow& o) {
      if (o.point.shading != r.point.shading) return false;
      const double t = o.cpu_s, e = o.error.linear.rmse;
      return t <= r.cpu_s && e <= r.error.linear.rmse && (t < r.cpu_s || e < r.error.linear.rmse);
    });
  }
}

}  // namespace vrc::cli
