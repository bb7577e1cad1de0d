// vrc's optional modules: shared objects that hold a heavy library
// (OpenImageIO for EXR, FFmpeg for video), opened only when a command needs
// them, so that the programs start without those libraries and run where
// they are not installed. A module is found at $ENV, else in lib/vrc beside
// the program's folder, where both the build and the install put it
// (build/client/vrc, build/tests/* and build/lib/vrc; bin/vrc and lib/vrc).
#pragma once

#include <string>

namespace vrc {

struct ModuleSpec {
  const char* file;     // "libvrc_exr.so"
  const char* env;      // "VRC_EXR_MODULE": its path, if set
  const char* purpose;  // "EXR output": what needs it, for the messages
  const char* library;  // "OpenImageIO": what it holds
  const char* package;  // the Debian packages of that library's runtime
};

// The address of `symbol` in the module. Throws std::runtime_error naming
// where it looked, or what the module lacks.
void* module_symbol(const ModuleSpec& m, const char* symbol);

}  // namespace vrc
