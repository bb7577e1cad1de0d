#include "common/image/exr_write.h"

#include <mutex>
#include <stdexcept>

#include "common/system/module_loader.h"

namespace vrc {

namespace {

using WriteExr = const char* (*)(const char*, int, int, const float*);
constexpr ModuleSpec kExrModule{"libvrc_exr.so", "VRC_EXR_MODULE", "EXR output", "OpenImageIO", "libopenimageio2.4"};

WriteExr load_module() { return reinterpret_cast<WriteExr>(module_symbol(kExrModule, "vrc_write_exr")); }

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
