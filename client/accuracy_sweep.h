// What `vrc bench accuracy` renders and how it ranks the results: the
// settings of the sweep, and the Pareto front of error against time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/render/render_settings.h"
#include "image_error.h"

namespace vrc::cli {

// One setting of the sweep. Steps are in voxels: multiples of the smallest spacing.
struct SweepPoint {
  double step_voxels = 0.5;
  double early_termination = 0.99;
  bool skip_empty = true;
  bool preintegrate = false;
  bool shading = true;

  bool operator==(const SweepPoint&) const = default;
};

struct SweepSpec {
  std::vector<double> steps_voxels{4, 2, 1, 0.5, 0.25};
  std::vector<double> early_terminations{0.9, 0.95, 0.98, 0.99, 1.0};
};

// The point vrc render and the cluster use when given no settings.
SweepPoint default_point();

// For shading on and off: every step with pre-integration off and on; every
// early-termination threshold and skipping off at the default step; each
// point once. The other settings are the defaults'.
std::vector<SweepPoint> sweep_points(const SweepSpec& spec);

// The render settings of a point: `base` (shading coefficients, light,
// background) with the point's sampling; voxel_mm is the smallest spacing.
RenderSettings settings_of(const SweepPoint& p, const RenderSettings& base, double voxel_mm);

// "0.5 v", "1 v pre", "0.5 v ert 0.9", "0.5 v no skip": a point's settings
// where they differ from the default's, for tables and plots.
std::string point_label(const SweepPoint& p);

struct SweepRow {
  SweepPoint point;
  double step_mm = 0.0;
  ImageError error;
  double time_s = 0.0;          // wall time, median over the timed runs
  std::vector<double> times_s;  // the timed runs
  // CPU time of the process, median: what ranks the rows, since other
  // processes' load on a shared machine inflates wall time and not this.
  double cpu_s = 0.0;
  std::vector<double> cpu_times_s;
  double setup_s = 0.0;       // frame setup (tables) before the first run
  std::uint64_t samples = 0;  // per frame
  bool is_default = false;
  bool pareto = false;
};

// Marks the rows no other row with the same shading beats in both CPU time
// and float RMSE (ties in both count as optimal for each).
void mark_pareto(std::vector<SweepRow>& rows);

}  // namespace vrc::cli
