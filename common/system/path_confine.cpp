#include "common/system/path_confine.h"

namespace vrc {

std::optional<std::filesystem::path> confined_path(const std::filesystem::path& root, const std::string& path) {
  namespace fs = std::filesystem;
  // The system calls would stop at a NUL and see another path than the check.
  if (path.find('\0') != std::string::npos) return std::nullopt;
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(root, ec), ec);
  if (ec) return std::nullopt;
  const fs::path p = fs::path(path).is_absolute() ? fs::path(path) : base / path;
  const fs::path real = fs::weakly_canonical(p, ec);
  if (ec) return std::nullopt;
  const fs::path rel = real.lexically_relative(base);
  if (rel.empty() || rel == "." || *rel.begin() == "..") return std::nullopt;
  return real;
}

}  // namespace vrc
