// The near miss a misspelt flag is offered.
#include <doctest/doctest.h>

#include "net/command_line.h"

using vrc::net::nearest;

TEST_CASE("the nearest flag: a letter wrong, missing, extra or two swapped; nothing for a different word") {
  const std::vector<std::string> flags{"--azimuth", "--azimuths", "--elevation", "--out", "--overwrite", "-o"};
  CHECK(nearest("--elevaton", flags) == "--elevation");   // missing
  CHECK(nearest("--elevatoin", flags) == "--elevation");  // swapped
  CHECK(nearest("--aziumths", flags) == "--azimuths");
  CHECK(nearest("--azimuth", flags) == std::nullopt);  // not a slip: the flag itself
  CHECK(nearest("--ot", flags) == "--out");
  CHECK(nearest("--overwirte", flags) == "--overwrite");
  CHECK(nearest("--colour", flags) == std::nullopt);
  CHECK(nearest("--zzzzzz", flags) == std::nullopt);
  // Short words allow one edit only.
  CHECK(nearest("orbt", {"orbit", "render"}) == "orbit");
  CHECK(nearest("ab", {"orbit", "render"}) == std::nullopt);
}
