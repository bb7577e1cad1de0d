// Ctrl-C and SIGTERM for `vrc orbit`: the handler only records the signal;
// the command's loop (which never blocks for long) notices it, stops what it
// started and exits with 128 + the signal number.
#pragma once

#include <stdexcept>
#include <string>

namespace vrc::cli {

struct Interrupted : std::runtime_error {
  explicit Interrupted(int sig) : std::runtime_error("interrupted by signal " + std::to_string(sig)), signal(sig) {}
  int signal;
};

// Installs the recording handler for SIGINT and SIGTERM.
void install_interrupt_handlers();
// The signal that arrived, or 0.
int interrupt_signal();
// Throws Interrupted if a signal arrived.
void throw_if_interrupted();

}  // namespace vrc::cli
