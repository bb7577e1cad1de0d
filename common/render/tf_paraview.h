// Transfer functions exported from ParaView (its colour map JSON, "Save as
// preset"): a list of presets, each with "RGBPoints" (value, r, g, b, ...)
// and "Points" (the opacity: value, alpha, midpoint, sharpness, ...).
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace vrc {

// True if `j` has the shape of ParaView's export (an object with
// "RGBPoints", or a list whose first element has one).
bool is_paraview_tf(const nlohmann::json& j);

// The first preset as vrc's own format (transfer_function.h). Control
// points are joined linearly: a midpoint other than 0.5 or a sharpness other
// than 0 (ParaView's defaults, which are linear) is refused, naming the
// point, rather than drawn differently. A TransferFunctionError names `source`.
nlohmann::json paraview_to_vrc(const nlohmann::json& j, const std::string& source);

}  // namespace vrc
