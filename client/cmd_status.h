#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc status --master tcp://HOST:PORT`: the master's slaves in neighbour
// order, their liveness, bricks held and what each did in its last frame.
void add_status_command(CLI::App& app);
}  // namespace vrc::cli
