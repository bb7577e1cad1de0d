#include "common/system/module_loader.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace vrc {

namespace {
namespace fs = std::filesystem;

std::vector<fs::path> candidates(const ModuleSpec& m) {
  if (const char* v = std::getenv(m.env); v && *v) return {v};
  std::error_code ec;
  const fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  if (ec) return {};
  return {dir.parent_path() / "lib" / "vrc" / m.file};
}
}  // namespace

void* module_symbol(const ModuleSpec& m, const char* symbol) {
  std::string tried;
  for (const fs::path& p : candidates(m)) {
    tried += (tried.empty() ? "" : ", ") + p.string();
    std::error_code ec;
    if (!fs::exists(p, ec)) continue;
    void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    // The module is there but its libraries may not be (the container image
    // leaves them out unless built for them).
    if (!h)
      throw std::runtime_error("cannot open the module " + p.string() + ": " + ::dlerror() + " (" + m.purpose +
                               " needs " + m.library + "'s libraries; on Debian: apt-get install " + m.package + ")");
    if (void* f = ::dlsym(h, symbol)) return f;
    throw std::runtime_error(p.string() + " is not vrc's module for " + m.purpose + " (no " + symbol + ")");
  }
  throw std::runtime_error(std::string(m.purpose) + " needs vrc's " + m.library + " module " + m.file +
                           ", not found (looked at " + (tried.empty() ? "nothing" : tried) + "); set " + m.env +
                           " to its path");
}

}  // namespace vrc
