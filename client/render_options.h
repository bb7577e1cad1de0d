// The command-line options that describe a render (volume, transfer function,
// settings, image size, camera), shared by `vrc render` and `vrc orbit`.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "common/render/camera.h"
#include "common/render/pixel_format.h"
#include "common/render/render_settings.h"
#include "common/render/transfer_function.h"
#include "common/volume/bricks.h"
#include "common/volume/volume_io.h"

namespace vrc::cli {

struct RenderOptions {
  std::string volume;
  std::string series;  // DICOM: SeriesInstanceUID, where the input holds several
  std::string tf = "auto";
  std::string size = "512x512";
  int width = 512, height = 512;
  int brick_size = 32;
  // raw volumes
  std::string raw_dims, raw_type = "uint8", raw_spacing = "1,1,1";
  bool raw_big_endian = false;
  std::size_t raw_skip = 0;
  // camera
  OrbitSpec orbit;
  std::string up_axis = "z";
  std::string view;                     // --view: a patient_view() name
  std::string fit = "box";              // --fit: box or visible
  bool orientation_marker = false;      // --orientation-marker
  std::optional<double> window, level;  // --window, --level: windowed()
  std::string eye, center, up;
  bool ortho = false;
  // settings
  RenderSettings settings;
  std::string shading = "on", blend, light_pos, light_color, background;

  // --background transparent: rendered over black, written with alpha.
  bool transparent() const { return background == "transparent"; }
  // A PNG's pixels: 8-bit RGB, or RGBA over a transparent background.
  PixelFormat png_format() const { return transparent() ? PixelFormat::Rgba8 : PixelFormat::Rgb8; }

  // Every option: the scene's and the sampling's.
  void add_to(CLI::App& app);
  // Volume, transfer function, size, bricks, camera, shading coefficients, light, background.
  void add_scene_options(CLI::App& app);
  // Step, early termination, skipping, pre-integration, shading on/off, blend.
  void add_sampling_options(CLI::App& app);
  // Parses the string options; throws CLI::ValidationError with a clear message.
  void finish();
  Volume load_voxels() const;
  BrickedVolume load() const;
  // --tf with --window and --level. "auto" (the default) picks one for the
  // volume (auto_transfer_function) and says which in `chosen`, for the
  // caller to print once the render is under way; `volume` is needed then,
  // and only then.
  TransferFunction load_tf(const IntensityStats* volume, std::string* chosen = nullptr) const;
  bool auto_tf() const { return tf == "auto"; }
  // --eye, --center and --up as a camera's (its other fields as they come), if given.
  std::optional<Camera> explicit_camera() const;
  // The camera for an orbit frame at the given azimuth (an explicit camera turned by it about --up through --center).
  // With --fit visible, `tf` is the transfer function whose visible part it frames.
  Camera camera(const VolumeMeta& meta, double azimuth_deg, const TransferFunction& tf) const;
  bool fit_visible() const { return fit == "visible"; }
};

glm::dvec3 parse_vec3(const std::string& s, const std::string& what);

}  // namespace vrc::cli
