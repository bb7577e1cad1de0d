// isolated_call: a child that crashes leaves its parent standing, with the
// child's last note and how it died; what it sends or throws comes back.
#include <doctest/doctest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "common/system/isolated_call.h"

using namespace vrc;

namespace {
std::span<const std::byte> bytes(const std::string& s) { return std::as_bytes(std::span(s)); }
}  // namespace

TEST_CASE("isolated_call: data in order, a thrown message, and a child that aborts") {
  std::string got;
  const auto collect = [&](std::span<const std::byte> b) {
    got.append(reinterpret_cast<const char*>(b.data()), b.size());
  };
  ChildOutcome ok = isolated_call(
      [](ChildWriter& w) {
        w.note("first");
        w.data(bytes("ab"));
        w.data(bytes(std::string(100000, 'c')));
      },
      collect);
  CHECK(got == "ab" + std::string(100000, 'c'));
  CHECK(ok.error.empty());
  CHECK(ok.death.empty());
  CHECK(ok.last_note == "first");

  const ChildOutcome threw = isolated_call([](ChildWriter&) { throw std::runtime_error("no such series"); }, collect);
  CHECK(threw.error == "no such series");
  CHECK(threw.death.empty());

  const ChildOutcome died = isolated_call(
      [](ChildWriter& w) {
        w.note("reading slice 7");
        std::abort();
      },
      collect);
  CHECK(died.last_note == "reading slice 7");
  CHECK(died.death == "killed by signal 6 (Aborted)");
}

TEST_CASE("isolated_call: a receiver that throws kills the child, which would otherwise run on") {
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(isolated_call(
                        [](ChildWriter& w) {
                          w.data(bytes("x"));
                          ::sleep(30);
                        },
                        [](std::span<const std::byte>) { throw std::runtime_error("too big"); }),
                    "too big");
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));
}
