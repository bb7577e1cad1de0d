// `vrc`: the command-line client.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cmd_bench_accuracy.h"
#include "cmd_keygen.h"
#include "cmd_orbit.h"
#include "cmd_render.h"
#include "cmd_report.h"
#include "cmd_status.h"
#include "common/system/heap_tuning.h"
#include "net/command_line.h"
#include "proto/version.h"

int main(int argc, char** argv) {
  vrc::keep_freed_memory_in_heap();  // an orbit receives and writes megabytes a frame
  CLI::App app{"vrc: distributed volume ray casting of CT and MRI data"};
  app.set_version_flag("--version", vrc::proto::version_text("vrc"));
  app.footer(
      "Exit codes: 0 done; 1 an error, said on stderr in one line (a file that does not load, a job the "
      "master refused or failed, a lost master); 100-114 a command line that did not parse (CLI11's codes): "
      "104 a value not of its form, 105 a value out of its range or refused, 106 a required argument "
      "missing, 107 a flag without one it needs, 108 a flag with one it excludes, 109 an unknown flag or "
      "argument.");
  app.require_subcommand(1);
  vrc::cli::add_render_command(app);
  vrc::cli::add_orbit_command(app);
  vrc::cli::add_keygen_command(app);
  vrc::cli::add_status_command(app);
  vrc::cli::add_report_command(app);
  vrc::cli::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return vrc::net::exit_after_parse_error(app, e, "vrc");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vrc: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
