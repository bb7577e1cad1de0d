// --orientation-marker: the patient direction each edge of the frame faces,
// as radiologists label images (L/R, A/P, S/I), drawn into the 8-bit frame.
// vrc render and vrc orbit's client draw it with this code on the same
// bytes, so the cluster's frames stay byte-identical to a single process's.
#pragma once

#include <cstdint>
#include <span>

#include "common/render/camera.h"

namespace vrc {

// Letters of the patient directions (LPS) nearest to the image's left,
// right, top and bottom: +x L, -x R, +y P, -y A, +z S, -z I.
struct EdgeLetters {
  char left, right, top, bottom;
};
EdgeLetters edge_letters(const Camera& cam);

// Draws the four letters at the middles of the edges of `rgb` (width x
// height, 3 bytes a pixel): white with a black outline, 5x7 glyphs scaled
// with the image; nothing if the image is too small to hold them.
void draw_orientation_marker(std::span<std::uint8_t> rgb, int width, int height, const Camera& cam);

}  // namespace vrc
