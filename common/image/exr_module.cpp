// The loadable module that writes EXR files through OpenImageIO. OpenImageIO
// brings some 260 libraries that take the loader 0.4 s and 130 MB to map and
// relocate, so vrc opens this module only when it writes an EXR (exr_write.cpp).
#include <OpenImageIO/imageio.h>

#include <string>

extern "C" {

// RGBA floats, rows top to bottom. Returns nullptr, or what went wrong
// (valid until the next call).
__attribute__((visibility("default"))) const char* vrc_write_exr(const char* path, int width, int height,
                                                                 const float* rgba) {
  static thread_local std::string error;
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    error = "cannot write this image format (" + OIIO::geterror() + ")";
    return error.c_str();
  }
  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::FLOAT);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, rgba) || !out->close()) {
    error = out->geterror();
    return error.c_str();
  }
  return nullptr;
}
}
