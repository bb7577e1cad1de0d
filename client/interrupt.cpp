#include "interrupt.h"

#include <csignal>

namespace vrc::cli {

namespace {
volatile std::sig_atomic_t g_signal = 0;
void record(int sig) { g_signal = sig; }
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = record;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking call returns EINTR and the loop looks at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int interrupt_signal() { return g_signal; }

void throw_if_interrupted() {
  if (g_signal) throw Interrupted(g_signal);
}

}  // namespace vrc::cli
