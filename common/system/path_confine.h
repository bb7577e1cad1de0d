// Paths a server resolves for its clients must stay below one folder. The
// test is on canonical paths (symlinks resolved, ".." applied), so neither
// ".." nor a link leads out of it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace vrc {

// The canonical form of `path` (a relative one is taken from `root`), or
// nullopt unless it lies strictly below `root` and holds no NUL byte. The file need not
// exist: what does not exist yet is taken as written.
std::optional<std::filesystem::path> confined_path(const std::filesystem::path& root, const std::string& path);

}  // namespace vrc
