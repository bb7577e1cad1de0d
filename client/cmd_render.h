#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc render`: one frame, or an orbit with --orbit-frames, in this process.
void add_render_command(CLI::App& app);
}  // namespace vrc::cli
