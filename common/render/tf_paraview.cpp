#include "common/render/tf_paraview.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common/render/transfer_function.h"

namespace vrc {

namespace {
const nlohmann::json* first_preset(const nlohmann::json& j) {
  if (j.is_object()) return j.contains("RGBPoints") ? &j : nullptr;
  if (j.is_array() && !j.empty() && j[0].is_object() && j[0].contains("RGBPoints")) return &j[0];
  return nullptr;
}

double number(const nlohmann::json& v, const std::string& source, const char* what) {
  if (!v.is_number()) throw TransferFunctionError(fmt::format("{}: ParaView's {} holds a non-number", source, what));
  return v.get<double>();
}
}  // namespace

bool is_paraview_tf(const nlohmann::json& j) { return first_preset(j) != nullptr; }

nlohmann::json paraview_to_vrc(const nlohmann::json& j, const std::string& source) {
  const nlohmann::json* p = first_preset(j);
  if (!p) throw TransferFunctionError(source + ": not a ParaView colour map (no \"RGBPoints\")");
  const nlohmann::json& rgb = (*p)["RGBPoints"];
  if (!rgb.is_array() || rgb.empty() || rgb.size() % 4 != 0)
    throw TransferFunctionError(source + ": ParaView's \"RGBPoints\" must hold value, r, g, b for each point");
  if (!p->contains("Points"))
    throw TransferFunctionError(source +
                                ": this ParaView colour map has no opacity (\"Points\"): export it from a "
                                "volume's colour map editor, or write vrc's own format");
  const nlohmann::json& opacity = (*p)["Points"];
  if (!opacity.is_array() || opacity.empty() || opacity.size() % 4 != 0)
    throw TransferFunctionError(source +
                                ": ParaView's \"Points\" must hold value, alpha, midpoint, sharpness for each point");
  nlohmann::json out{{"name", p->value("Name", std::string("paraview"))}, {"blend", "composite"}};
  nlohmann::json color = nlohmann::json::array(), alpha = nlohmann::json::array();
  for (std::size_t i = 0; i < rgb.size(); i += 4)
    color.push_back({number(rgb[i], source, "RGBPoints"), number(rgb[i + 1], source, "RGBPoints"),
                     number(rgb[i + 2], source, "RGBPoints"), number(rgb[i + 3], source, "RGBPoints")});
  for (std::size_t i = 0; i < opacity.size(); i += 4) {
    const double mid = number(opacity[i + 2], source, "Points"), sharp = number(opacity[i + 3], source, "Points");
    if (mid != 0.5 || sharp != 0.0)
      throw TransferFunctionError(
          fmt::format("{}: opacity point {} has midpoint {} and sharpness {}; vrc joins points "
                      "linearly (ParaView's 0.5 and 0)",
                      source, i / 4, mid, sharp));
    alpha.push_back({number(opacity[i], source, "Points"), number(opacity[i + 1], source, "Points")});
  }
  out["color"] = std::move(color);
  out["opacity"] = std::move(alpha);
  return out;
}

}  // namespace vrc
