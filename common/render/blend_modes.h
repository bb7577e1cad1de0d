// The blend modes: how a ray's samples become its pixel. One row each; the
// parser, the help, the statistics and the wire read this table, and the ray
// loop has one mode a row (ray_caster.cpp, Mode). A new mode is a row here,
// its mode in the ray loop, and a test.
//
// Every mode but composite is a projection: the pixel is the colour and
// opacity the transfer function gives one value of the ray (its largest,
// smallest or mean sample), over the background. Projections are unshaded,
// and skip no block their value could come from (MIP a block whose largest
// value is no larger than the ray's so far, MinIP one whose smallest is no
// smaller; the average none).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vrc {

// In the table's order: SettingsMsg::blend is 1 + this (0: the transfer
// function's), so rows are only ever appended.
enum class Blend : std::uint8_t { Composite, Mip, MinIp, Average };

struct BlendMode {
  Blend blend;
  std::string_view name;  // --blend, the transfer function's "blend", stats.json
  std::string_view help;
};

inline constexpr std::array<BlendMode, 4> kBlendModes{{
    {Blend::Composite, "composite", "front to back through the transfer function's opacity"},
    {Blend::Mip, "mip", "maximum intensity: the largest value on the ray"},
    {Blend::MinIp, "minip", "minimum intensity: the smallest value on the ray"},
    {Blend::Average, "average", "average intensity: the mean of the ray's samples"},
}};

std::string_view blend_name(Blend b);
std::optional<Blend> blend_named(std::string_view name);
// "composite, mip, minip or average"
std::string blend_name_list();
// One line a mode, "name: help", for --help.
std::string blend_help();
inline bool is_projection(Blend b) { return b != Blend::Composite; }

}  // namespace vrc
