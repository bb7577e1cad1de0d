#include "common/render/tf_slicer.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/render/transfer_function.h"

namespace vrc {

namespace {
// One line: "count x1 x2 ...", `count` numbers after it, in groups of `group`.
std::vector<double> counted_line(const std::string& line, std::size_t group, const std::string& source,
                                 const char* what) {
  std::istringstream in(line);
  double count = 0;
  std::vector<double> v;
  if (!(in >> count) || count < 0 || std::floor(count) != count)
    throw TransferFunctionError(fmt::format("{}: the {} line must start with its count of numbers", source, what));
  for (double x; in >> x;) v.push_back(x);
  if (v.size() != static_cast<std::size_t>(count) || v.empty() || v.size() % group != 0)
    throw TransferFunctionError(fmt::format("{}: the {} line says {} numbers and holds {} (groups of {})", source, what,
                                            count, v.size(), group));
  return v;
}
}  // namespace

nlohmann::json slicer_vp_to_vrc(const std::string& text, const std::string& source) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  if (lines.size() < 9)
    throw TransferFunctionError(
        fmt::format("{}: a Slicer volume property has 9 lines, this one {}", source, lines.size()));
  std::istringstream first(lines[0]);
  int interpolation = -1;
  if (!(first >> interpolation) || (interpolation != 0 && interpolation != 1))
    throw TransferFunctionError(source + ": the first line (the interpolation) must be 0 or 1");
  if (interpolation == 0)
    throw TransferFunctionError(source + ": nearest-neighbour interpolation (first line 0); vrc interpolates linearly");
  const std::vector<double> opacity = counted_line(lines[6], 2, source, "scalar opacity");
  const std::vector<double> gradient = counted_line(lines[7], 2, source, "gradient opacity");
  for (std::size_t i = 1; i < gradient.size(); i += 2)
    if (gradient[i] != 1.0)
      throw TransferFunctionError(source + ": a gradient opacity other than 1 everywhere; vrc has none");
  const std::vector<double> color = counted_line(lines[8], 4, source, "colour");
  nlohmann::json out{{"name", std::filesystem::path(source).stem().string()}, {"blend", "composite"}};
  nlohmann::json c = nlohmann::json::array(), o = nlohmann::json::array();
  for (std::size_t i = 0; i < color.size(); i += 4) c.push_back({color[i], color[i + 1], color[i + 2], color[i + 3]});
  for (std::size_t i = 0; i < opacity.size(); i += 2) o.push_back({opacity[i], opacity[i + 1]});
  out["color"] = std::move(c);
  out["opacity"] = std::move(o);
  return out;
}

}  // namespace vrc
