// --key and --master-key, for the commands that talk to a master with
// security.curve on (`vrc orbit --master`, `vrc status`).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "master_session.h"

namespace vrc::cli {

struct CurveFlags {
  std::string key_file, master_key_file;
  // Adds both options; they need each other, and --key needs `master` (if given).
  void add_to(CLI::App& app, CLI::Option* master);
  // The keys, read from their files, or nullopt without --key; throws if a file is bad.
  std::optional<ClientCurve> load() const;
};

}  // namespace vrc::cli
