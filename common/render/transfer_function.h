// Piecewise-linear colour and opacity over the physical scalar value (HU for
// CT). Opacity is per unit_length millimetres; the renderer corrects it for
// its step (alpha = 1 - (1 - alpha_tf)^(step / unit_length)).
#pragma once

#include <glm/vec3.hpp>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/render/blend_modes.h"

namespace vrc {

struct ColorPoint {
  double value;
  glm::dvec3 rgb;
};
struct OpacityPoint {
  double value;
  double alpha;
};

struct TransferFunctionError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TransferFunction {
  std::string name;
  Blend blend = Blend::Composite;
  double unit_length = 1.0;           // mm over which `alpha` is the opacity
  std::vector<ColorPoint> color;      // sorted by value, at least one
  std::vector<OpacityPoint> opacity;  // sorted by value, at least one

  glm::dvec3 color_at(double v) const;
  double opacity_at(double v) const;
  // Smallest and largest control-point value over both curves.
  double domain_lo() const;
  double domain_hi() const;
};

// The transfer function moved and scaled, as radiologists set a window:
// its control points' span [domain_lo, domain_hi] becomes
// [level - width / 2, level + width / 2] (a single point moves to the
// level); the opacities themselves stay. width > 0 and both finite, else
// TransferFunctionError.
TransferFunction windowed(const TransferFunction& tf, double width, double level);

// Parses our JSON format (README, "Transfer functions"); `source` names the
// file or preset in error messages.
TransferFunction parse_transfer_function(const nlohmann::json& j, const std::string& source);
nlohmann::json to_json(const TransferFunction& tf);
// A preset name (see preset_names()) or a path to a JSON file.
TransferFunction load_transfer_function(const std::string& preset_or_path);
std::vector<std::string> preset_names();

}  // namespace vrc
