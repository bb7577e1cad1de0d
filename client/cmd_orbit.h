#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc orbit`: submit an orbit to a master (--master), or start a master and
// N slaves on loopback first (--local N); write the frames and the report.
void add_orbit_command(CLI::App& app);
}  // namespace vrc::cli
