// report.html from a job's statistics (client/orbit_page.h): what the page
// holds; tests/live/test_report_browser.cpp shows it in a browser.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "client/orbit_page.h"
#include "client/orbit_report.h"
#include "common/render/blend_modes.h"
#include "tests/support/volume_files.h"

using namespace vrc;

namespace {
nlohmann::json two_frames() {
  nlohmann::json frames = nlohmann::json::array();
  for (int f = 1; f <= 2; ++f)
    frames.push_back({{"frame", f},
                      {"azimuth_deg", 5.0 * (f - 1)},
                      {"wall_s", 0.25 * f},
                      {"weights_max", 300 + f},
                      {"files",
                       {{"frame", fmt::format("out/frame_{:04d}.png", f)},
                        {"ownership", fmt::format("out/ownership_{:04d}.png", f)},
                        {"weights", fmt::format("out/weights_{:04d}.png", f)}}},
                      {"slaves",
                       {{{"name", "ws-<1>"}, {"assigned", 60}, {"computed", 70}, {"busy_s", 0.2}, {"idle_s", 0.05}},
                        {{"name", "ws-2"}, {"assigned", 40}, {"computed", 30}, {"busy_s", 0.1}, {"idle_s", 0.15}}}}});
  return {{"job", 7},     {"master", "tcp://m:5555"}, {"volume", "ct.nhdr"}, {"width", 10},
          {"height", 10}, {"frames", frames},         {"total_s", 1.5}};
}
}  // namespace

TEST_CASE("report.html: the player's frames and legends, the plots, Table 1 and the balance, all from stats.json") {
  const std::string page = cli::orbit_page(two_frames());
  // The player shows the folder's own files, by their names beside the page.
  CHECK(page.find("\"image\":\"frame_0002.png\"") != std::string::npos);
  CHECK(page.find("\"ownership\":\"ownership_0001.png\"") != std::string::npos);
  CHECK(page.find("\"weights_max\":302") != std::string::npos);
  CHECK(page.find("out/frame_0001.png") == std::string::npos);
  // A slave's name is the peer's text: escaped in the page's markup, and in
  // the script only as JSON data, which the player sets as text.
  const auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t at = 0; (at = page.find(s, at)) != std::string::npos; ++at) ++n;
    return n;
  };
  CHECK(count("ws-<1>") == 2);  // a frame's legend each
  CHECK(count("\"name\":\"ws-<1>\"") == 2);
  CHECK(page.find("ws-&lt;1&gt;") != std::string::npos);
  // Five plots, Table 1 and the balance (frame 2: busiest 0.2 over the mean 0.15).
  CHECK(count("<svg") == 5);
  CHECK(page.find("Table 1. Pixels assigned by the master and computed by each slave") != std::string::npos);
  CHECK(page.find("median 1.333, worst 1.333") != std::string::npos);
  CHECK(page.find("http") == std::string::npos);  // nothing from the network
  CHECK(page.find("The job failed") == std::string::npos);
  nlohmann::json failed = two_frames();
  failed["error"] = "job 7 failed: every slave was lost";
  CHECK(cli::orbit_page(failed).find("The job failed: job 7 failed: every slave was lost") != std::string::npos);
}

TEST_CASE("vrc report's page: written beside stats.json; a folder without one is refused, naming it") {
  test::TempDir dir;
  CHECK_THROWS_WITH(cli::write_orbit_page(dir.path()),
                    doctest::Contains("stats.json: cannot open (is this the --out folder of a vrc orbit job?)"));
  std::ofstream(dir.file("stats.json")) << two_frames().dump();
  CHECK(cli::write_orbit_page(dir.path()) == dir.path() / "report.html");
  CHECK(std::filesystem::file_size(dir.path() / "report.html") > 1000);
  std::ofstream(dir.file("stats.json")) << "{";
  CHECK_THROWS_WITH(cli::write_orbit_page(dir.path()), doctest::Contains("not the JSON of a job"));
}

TEST_CASE("the job's settings as submitted go into stats.json and the page: the transfer function by name, or auto") {
  proto::SubmitJob job;
  job.volume = "ct.nhdr";
  job.width = 64;
  job.height = 48;
  job.azimuths_deg = {0, 10};
  job.settings.blend = 1 + static_cast<std::uint8_t>(vrc::Blend::MinIp);
  job.settings.shading = false;
  nlohmann::json s = cli::settings_of(job);
  CHECK(s["transfer_function"] == "auto (the master picks it from the volume)");
  CHECK(s["blend"] == "minip");
  CHECK(s["shading"] == "off");
  CHECK(s["frames"] == 2);
  CHECK(s["size"] == nlohmann::json::array({64, 48}));
  CHECK(s["camera"]["fit"] == "box");
  job.tf_json = R"({"name": "ct-bone", "color": [[0, 1, 1, 1]], "opacity": [[0, 1]]})";
  s = cli::settings_of(job);
  CHECK(s["transfer_function"] == "ct-bone");
  nlohmann::json stats = two_frames();
  stats["settings"] = s;
  CHECK(cli::orbit_page(stats).find("&quot;transfer_function&quot;: &quot;ct-bone&quot;") != std::string::npos);
}
