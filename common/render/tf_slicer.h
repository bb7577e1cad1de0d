// Transfer functions from 3D Slicer's volume property files (.vp, as its
// Volume Rendering module saves them and ships its presets): lines of
// interpolation, shade, ambient, diffuse, specular and specular power, then
// the scalar opacity ("count v a v a ..."), the gradient opacity and the
// colour ("count v r g b ...").
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

namespace vrc {

// The file's transfer function in vrc's own format (transfer_function.h).
// The shading lines are not a transfer function's: vrc's --ambient, --diffuse,
// --specular and --shininess set those. A gradient opacity other than the
// constant 1 (what Slicer's presets hold) is refused, as vrc has none, and so
// is nearest-neighbour interpolation; a TransferFunctionError names `source`.
nlohmann::json slicer_vp_to_vrc(const std::string& text, const std::string& source);

}  // namespace vrc
