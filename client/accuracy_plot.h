// The sweep's error against time as an SVG image, written by hand: log-log
// axes, one series per shading setting, Pareto-optimal points filled and
// joined by a line, dominated points hollow, vrc's default ringed.
#pragma once

#include <string>
#include <vector>

#include "accuracy_sweep.h"

namespace vrc::cli {

std::string accuracy_svg(const std::vector<SweepRow>& rows, const std::string& title);

}  // namespace vrc::cli
