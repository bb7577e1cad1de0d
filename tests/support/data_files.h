// The real data sets scripts/prepare-data lays out under $VRC_DATA_DIR, for
// tests. An absent file fails the test that wants it: CI prepares them.
#pragma once

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace vrc::test {

inline std::string data_file(const std::string& relative) {
  const char* dir = std::getenv("VRC_DATA_DIR");
  REQUIRE_MESSAGE(dir != nullptr, "VRC_DATA_DIR is not set; run the tests through ctest");
  const auto path = (std::filesystem::path(dir) / relative).string();
  REQUIRE_MESSAGE(std::filesystem::exists(path), path, " is missing: run scripts/prepare-data");
  return path;
}

}  // namespace vrc::test
