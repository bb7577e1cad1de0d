#include "common/image/exr_write.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace vrc {

namespace {

namespace fs = std::filesystem;
using WriteExr = const char* (*)(const char*, int, int, const float*);
constexpr const char* kModule = "libvrc_exr.so";

// Where the module is: $VRC_EXR_MODULE, else lib/vrc beside the program's
// folder, where both the install and the build put it (bin/vrc and
// lib/vrc; build/client/vrc, build/tests/* and build/lib/vrc).
std::vector<fs::path> module_candidates() {
  if (const char* v = std::getenv("VRC_EXR_MODULE"); v && *v) return {v};
  std::error_code ec;
  const fs::path dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  if (ec) return {};
  return {dir.parent_path() / "lib" / "vrc" / kModule};
}

WriteExr load_module() {
  std::string tried;
  for (const fs::path& p : module_candidates()) {
    tried += (tried.empty() ? "" : ", ") + p.string();
    std::error_code ec;
    if (!fs::exists(p, ec)) continue;
    void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    // The module is there but its libraries may not be (the container image
    // leaves OpenImageIO out unless built with VRC_EXR=1).
    if (!h)
      throw std::runtime_error(
          "cannot open the EXR module " + p.string() + ": " + ::dlerror() +
          " (EXR output needs OpenImageIO's library; on Debian: apt-get install libopenimageio2.4)");
    if (auto f = reinterpret_cast<WriteExr>(::dlsym(h, "vrc_write_exr"))) return f;
    throw std::runtime_error(p.string() + " is not vrc's EXR module (no vrc_write_exr)");
  }
  throw std::runtime_error(std::string("EXR output needs vrc's OpenImageIO module ") + kModule +
                           ", not found (looked at " + (tried.empty() ? "nothing" : tried) +
                           "); set VRC_EXR_MODULE to its path");
}

WriteExr module_writer() {
  static std::once_flag once;
  static WriteExr write = nullptr;
  static std::string load_error;
  std::call_once(once, [] {
    try {
      write = load_module();
    } catch (const std::exception& e) {
      load_error = e.what();
    }
  });
  if (!write) throw std::runtime_error(load_error);
  return write;
}

}  // namespace

void require_exr_module() { module_writer(); }

void write_exr(const std::string& path, const Image& img) {
  WriteExr write = nullptr;
  try {
    write = module_writer();
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  static_assert(sizeof(PixelColor) == 4 * sizeof(float));
  if (const char* err = write(path.c_str(), img.width, img.height, reinterpret_cast<const float*>(img.pixels.data())))
    throw std::runtime_error(path + ": " + err);
}

}  // namespace vrc
