#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc report OUT_DIR`: report.html for a job's folder, from its stats.json
// and images (orbit_page.h), so that any job's folder gets one.
void add_report_command(CLI::App& app);
}  // namespace vrc::cli
