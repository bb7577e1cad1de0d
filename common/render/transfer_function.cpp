#include "common/render/transfer_function.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/render/tf_paraview.h"
#include "common/render/tf_presets.h"
#include "common/render/tf_slicer.h"

namespace vrc {

namespace {

template <class Point, class Get>
auto piecewise_linear(const std::vector<Point>& pts, double v, Get get) {
  if (v <= pts.front().value) return get(pts.front());
  if (v >= pts.back().value) return get(pts.back());
  const auto hi = std::upper_bound(pts.begin(), pts.end(), v, [](double x, const Point& p) { return x < p.value; });
  const auto lo = hi - 1;
  const double span = hi->value - lo->value;
  const double t = span > 0.0 ? (v - lo->value) / span : 1.0;
  return get(*lo) + t * (get(*hi) - get(*lo));
}

double finite_number(const nlohmann::json& j, const std::string& source, const char* what) {
  if (!j.is_number()) throw TransferFunctionError(source + ": " + what + " must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw TransferFunctionError(source + ": " + what + " must be finite");
  return v;
}

template <class Point>
void check_sorted(const std::vector<Point>& pts, const std::string& source, const char* curve) {
  if (pts.empty()) throw TransferFunctionError(source + ": \"" + curve + "\" needs at least one point");
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].value < pts[i - 1].value)
      throw TransferFunctionError(source + ": \"" + curve + "\" values must not decrease (point " + std::to_string(i) +
                                  ")");
}

}  // namespace

glm::dvec3 TransferFunction::color_at(double v) const {
  return piecewise_linear(color, v, [](const ColorPoint& p) { return p.rgb; });
}

double TransferFunction::opacity_at(double v) const {
  return piecewise_linear(opacity, v, [](const OpacityPoint& p) { return p.alpha; });
}

double TransferFunction::domain_lo() const { return std::min(color.front().value, opacity.front().value); }
double TransferFunction::domain_hi() const { return std::max(color.back().value, opacity.back().value); }

TransferFunction parse_transfer_function(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw TransferFunctionError(source + ": a transfer function is a JSON object");
  TransferFunction tf;
  tf.name = j.value("name", std::filesystem::path(source).stem().string());
  const std::string blend = j.value("blend", "composite");
  const std::optional<Blend> b = blend_named(blend);
  if (!b) throw TransferFunctionError(source + ": \"blend\" must be " + blend_name_list() + ", not \"" + blend + "\"");
  tf.blend = *b;
  if (j.contains("unit_length")) {
    tf.unit_length = finite_number(j["unit_length"], source, "\"unit_length\"");
    if (tf.unit_length <= 0.0) throw TransferFunctionError(source + ": \"unit_length\" must be > 0");
  }
  if (!j.contains("color") || !j["color"].is_array())
    throw TransferFunctionError(source + ": missing \"color\": [[value, r, g, b], ...]");
  if (!j.contains("opacity") || !j["opacity"].is_array())
    throw TransferFunctionError(source + ": missing \"opacity\": [[value, alpha], ...]");
  for (const auto& p : j["color"]) {
    if (!p.is_array() || p.size() != 4)
      throw TransferFunctionError(source + ": each \"color\" point is [value, r, g, b]");
    ColorPoint c{
        finite_number(p[0], source, "a colour point's value"),
        {finite_number(p[1], source, "r"), finite_number(p[2], source, "g"), finite_number(p[3], source, "b")}};
    for (int k = 0; k < 3; ++k)
      if (c.rgb[k] < 0.0 || c.rgb[k] > 1.0) throw TransferFunctionError(source + ": colours must lie in [0, 1]");
    tf.color.push_back(c);
  }
  for (const auto& p : j["opacity"]) {
    if (!p.is_array() || p.size() != 2)
      throw TransferFunctionError(source + ": each \"opacity\" point is [value, alpha]");
    OpacityPoint o{finite_number(p[0], source, "an opacity point's value"), finite_number(p[1], source, "alpha")};
    if (o.alpha < 0.0 || o.alpha > 1.0) throw TransferFunctionError(source + ": opacities must lie in [0, 1]");
    tf.opacity.push_back(o);
  }
  check_sorted(tf.color, source, "color");
  check_sorted(tf.opacity, source, "opacity");
  return tf;
}

nlohmann::json to_json(const TransferFunction& tf) {
  nlohmann::json j;
  j["name"] = tf.name;
  j["blend"] = blend_name(tf.blend);
  j["unit_length"] = tf.unit_length;
  j["color"] = nlohmann::json::array();
  for (const auto& c : tf.color) j["color"].push_back({c.value, c.rgb.r, c.rgb.g, c.rgb.b});
  j["opacity"] = nlohmann::json::array();
  for (const auto& o : tf.opacity) j["opacity"].push_back({o.value, o.alpha});
  return j;
}

TransferFunction load_transfer_function(const std::string& preset_or_path) {
  if (const char* text = preset_json(preset_or_path))
    return parse_transfer_function(nlohmann::json::parse(text), preset_or_path);
  std::ifstream in(preset_or_path);
  if (!in) {
    std::string names;
    for (const auto& n : preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw TransferFunctionError(preset_or_path + ": no such transfer-function file or preset (presets: " + names + ")");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (std::filesystem::path(preset_or_path).extension() == ".vp")
    return parse_transfer_function(slicer_vp_to_vrc(ss.str(), preset_or_path), preset_or_path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw TransferFunctionError(preset_or_path + ": not valid JSON (" + e.what() + ")");
  }
  if (is_paraview_tf(j)) return parse_transfer_function(paraview_to_vrc(j, preset_or_path), preset_or_path);
  return parse_transfer_function(j, preset_or_path);
}

}  // namespace vrc

namespace vrc {

TransferFunction windowed(const TransferFunction& tf, double width, double level) {
  if (!(width > 0) || !std::isfinite(width) || !std::isfinite(level))
    throw TransferFunctionError(
        fmt::format("a window needs a positive, finite width and a finite level, not {} and {}", width, level));
  const double lo = tf.domain_lo(), span = tf.domain_hi() - lo;
  const auto to = [&](double v) { return span > 0 ? level - width / 2 + (v - lo) * (width / span) : level; };
  TransferFunction out = tf;
  for (ColorPoint& p : out.color) p.value = to(p.value);
  for (OpacityPoint& p : out.opacity) p.value = to(p.value);
  return out;
}

}  // namespace vrc
