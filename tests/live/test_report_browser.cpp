// report.html in a real browser: Debian's Chromium, headless, loads the page
// of a real orbit from disk, with no console error, and its screenshot shows
// the player (the frame and both slaves' ownership colours) and the plots.
// Skipped, with the reason printed, where Chromium is not installed or
// cannot start.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "client/ownership_image.h"
#include "common/image/image_read.h"
#include "tests/support/data_files.h"
#include "tests/support/integration_process.h"
#include "tests/support/volume_files.h"

using namespace vrc;

namespace {
std::string file_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
std::size_t pixels_of(const std::vector<std::uint8_t>& rgb, std::array<std::uint8_t, 3> c) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) n += rgb[i] == c[0] && rgb[i + 1] == c[1] && rgb[i + 2] == c[2];
  return n;
}
}  // namespace

TEST_CASE("report.html of a real orbit, in headless Chromium: no console error; the player and the plots are drawn") {
  const char* chromium = "/usr/bin/chromium";
  if (!std::filesystem::exists(chromium)) {
    MESSAGE("skipped: no ", chromium, " (Debian's chromium package; scripts/install-deps installs it)");
    return;
  }
  test::TempDir dir;
  const std::string out = dir.file("orbit");
  const auto orbit = test::run({VRC_BIN, "orbit", test::data_file("cranium/cranium.nhdr"), "--local", "2", "--frames",
                                "3", "--size", "128x128", "--out", out},
                               120);
  REQUIRE_MESSAGE(orbit.exit_code == 0, orbit.err);
  const std::string page = out + "/report.html";
  REQUIRE(std::filesystem::exists(page));
  // vrc report makes the same page from the folder.
  const std::string written = file_text(page);
  std::filesystem::remove(page);
  const auto again = test::run({VRC_BIN, "report", out}, 30);
  REQUIRE_MESSAGE(again.exit_code == 0, again.err);
  CHECK(file_text(page) == written);

  const std::string shot = dir.file("shot.png");
  const auto browser = test::run(
      {chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1400,1100",
       "--enable-logging=stderr", "--v=0", "--screenshot=" + shot, "file://" + page},
      60);
  if (browser.exit_code != 0 || !std::filesystem::exists(shot)) {
    MESSAGE("skipped: Chromium could not start here (exit ", browser.exit_code, "): ", browser.err.substr(0, 400));
    return;
  }
  // Console messages come on stderr as INFO:CONSOLE lines; the page logs none of its own.
  std::istringstream lines(browser.err);
  for (std::string line; std::getline(lines, line);) CHECK_MESSAGE(line.find(":CONSOLE") == std::string::npos, line);
  int w = 0, h = 0;
  const std::vector<std::uint8_t> rgb = read_rgb8(shot, &w, &h);
  CHECK(w == 1400);
  CHECK(h == 1100);
  // The frame (its black background), each slave's colour in the ownership
  // image and the legend, and the bricks plot's line, drawn.
  CHECK(pixels_of(rgb, {0, 0, 0}) > 2000);
  CHECK(pixels_of(rgb, cli::owner_color(0)) > 500);
  CHECK(pixels_of(rgb, cli::owner_color(1)) > 500);
  CHECK(pixels_of(rgb, {0x94, 0x67, 0xbd}) > 20);
}
