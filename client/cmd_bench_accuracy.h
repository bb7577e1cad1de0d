#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc bench accuracy`: error against render time over a sweep of sampling
// settings, measured against a converged double-precision reference.
void add_bench_command(CLI::App& app);
}  // namespace vrc::cli
