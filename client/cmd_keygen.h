#pragma once

#include <CLI/CLI.hpp>

namespace vrc::cli {
// `vrc keygen --out NAME`: a CURVE key pair in NAME.key (secret) and NAME.pub.
void add_keygen_command(CLI::App& app);
}  // namespace vrc::cli
