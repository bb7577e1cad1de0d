#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>
#include <spdlog/spdlog.h>

int main(int argc, char** argv) {
  // The state machines log every event a person would want to see; in tests
  // only warnings and errors are worth the noise.
  spdlog::set_level(spdlog::level::warn);
  return doctest::Context(argc, argv).run();
}
