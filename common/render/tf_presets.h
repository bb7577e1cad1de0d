// Named transfer-function presets. Their source of truth is configs/presets/*.json;
// the build embeds those files so the binaries need no data folder.
#pragma once

#include <string>
#include <vector>

namespace vrc {

// The preset's JSON text, or nullptr if there is no preset of that name.
const char* preset_json(const std::string& name);
std::vector<std::string> preset_names();

}  // namespace vrc
