// A converged image to measure the fast path against (`vrc bench accuracy`,
// the accuracy tests). It is a separate small integrator, not a mode of the
// ray caster: it shares with it only the camera rays and the ray-box test
// (begin_ray(): where the ray enters, its direction, the number and length of
// its steps) and otherwise computes the same model afresh in double, from the
// volume's voxels and the transfer function itself — trilinear values,
// interpolated central-difference gradients with the volume's edge voxels
// repeated, the transfer function's curves read directly (no classification
// or specular table), Blinn–Phong, front-to-back compositing over the
// background — with no early termination and no skipping. Over each step the
// value is taken as linear between the step's ends and the transfer function
// is integrated exactly along it (reference_render.cpp), so the reference
// converges also where the transfer function changes within one HU. The
// caller picks the step (the bench: 1/16 of the smallest spacing).
// Composite blending only.
#pragma once

#include "common/render/frame_setup.h"
#include "common/render/render_image.h"
#include "common/volume/volume.h"

namespace vrc {

// `volume` is the volume `frame.meta` was bricked from. The image's cost
// holds the values each ray interpolated. threads <= 0: all cores.
Image reference_render(const FrameSetup& frame, const Volume& volume, int threads);

}  // namespace vrc
