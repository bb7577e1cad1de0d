#include "cmd_report.h"

#include <cstdio>
#include <memory>
#include <string>

#include "orbit_page.h"

namespace vrc::cli {

void add_report_command(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "report", "Write report.html for a vrc orbit job's --out folder, from its stats.json and images");
  sub->add_option("out_dir", *dir, "The job's folder (vrc orbit --out)")->required()->check(CLI::ExistingDirectory);
  sub->callback([dir] {
    const auto page = write_orbit_page(*dir);
    std::fprintf(stdout, "wrote %s\n", page.c_str());
  });
}

}  // namespace vrc::cli
