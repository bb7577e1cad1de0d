#include "common/render/blend_modes.h"

namespace vrc {

namespace {
constexpr bool rows_in_enum_order() {
  for (std::size_t i = 0; i < kBlendModes.size(); ++i)
    if (static_cast<std::size_t>(kBlendModes[i].blend) != i) return false;
  return true;
}
static_assert(rows_in_enum_order(), "kBlendModes[i].blend must be Blend(i): the wire code is the row");
}  // namespace

std::string_view blend_name(Blend b) { return kBlendModes[static_cast<std::size_t>(b)].name; }

std::optional<Blend> blend_named(std::string_view name) {
  for (const BlendMode& m : kBlendModes)
    if (m.name == name) return m.blend;
  return std::nullopt;
}

std::string blend_name_list() {
  std::string out;
  for (std::size_t i = 0; i < kBlendModes.size(); ++i) {
    if (i) out += i + 1 == kBlendModes.size() ? " or " : ", ";
    out += kBlendModes[i].name;
  }
  return out;
}

std::string blend_help() {
  std::string out;
  for (const BlendMode& m : kBlendModes) out += "\n  " + std::string(m.name) + ": " + std::string(m.help);
  return out;
}

}  // namespace vrc
