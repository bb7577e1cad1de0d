#include "render_options.h"

#include <fmt/format.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <sstream>

#include "common/render/auto_transfer_function.h"
#include "common/render/visible_box.h"
#include "common/volume/volume_formats.h"

namespace vrc::cli {

glm::dvec3 parse_vec3(const std::string& s, const std::string& what) {
  std::stringstream ss(s);
  glm::dvec3 v;
  char c1 = 0, c2 = 0;
  if (!(ss >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || ss.peek() != EOF || !std::isfinite(v.x) ||
      !std::isfinite(v.y) || !std::isfinite(v.z))
    throw CLI::ValidationError(what, "'" + s + "' is not X,Y,Z");
  return v;
}

namespace {
// A colour's channels lie in 0..1: "255,255,255" is someone's 8-bit white.
glm::dvec3 parse_colour(const std::string& s, const std::string& what) {
  const glm::dvec3 c = parse_vec3(s, what);
  for (int i = 0; i < 3; ++i)
    if (!(c[i] >= 0.0 && c[i] <= 1.0))
      throw CLI::ValidationError(what, "'" + s + "': each of R,G,B must lie within 0 to 1 (1,1,1 is white)");
  return c;
}
}  // namespace

void RenderOptions::add_to(CLI::App& app) {
  add_scene_options(app);
  add_sampling_options(app);
}

void RenderOptions::add_scene_options(CLI::App& app) {
  app.add_option("volume", volume,
                 "Volume: " + volume_suffix_list() +
                     "; DICOM as a folder of one series' slices, a DICOMDIR, or one file of a series; or raw with "
                     "--raw-dims")
      ->required();
  app.add_option("--series", series,
                 "DICOM: the SeriesInstanceUID to read where the folder or DICOMDIR holds several (without it, vrc "
                 "lists them)");
  std::string presets;
  for (const auto& n : preset_names()) presets += (presets.empty() ? "" : ", ") + n;
  app.add_option("--tf", tf,
                 "Transfer function: auto (ct-bone for a CT: DICOM Modality CT, or values down to -500 HU; else "
                 "mri-brain over the volume's 1st-99th "
                 "percentile), a preset (" +
                     presets + ") or a JSON file")
      ->capture_default_str();
  app.add_option("--window", window,
                 "Stretch the transfer function's control points over this width of values (default: its own span)");
  app.add_option("--level", level,
                 "Centre the transfer function's control points on this value (default: its own centre)");
  app.add_option("--size", size, "Image size WxH")->capture_default_str();
  app.add_option("--brick-size", brick_size, "Brick edge in cells")->capture_default_str()->check(CLI::Range(1, 1024));

  app.add_option("--raw-dims", raw_dims, "Raw volume: X,Y,Z voxels");
  app.add_option("--raw-type", raw_type, "Raw volume: int8 uint8 int16 uint16 int32 uint32 float32 float64")
      ->capture_default_str();
  app.add_option("--raw-spacing", raw_spacing, "Raw volume: spacing X,Y,Z in mm")->capture_default_str();
  app.add_flag("--raw-big-endian", raw_big_endian, "Raw volume: big-endian data");
  app.add_option("--raw-skip", raw_skip, "Raw volume: header bytes to skip");

  auto* azimuth = app.add_option("--azimuth", orbit.azimuth_deg,
                                 "Orbit azimuth in degrees (0 looks from the patient's front, 90 from the left)")
                      ->capture_default_str();
  auto* elevation = app.add_option("--elevation", orbit.elevation_deg, "Orbit elevation in degrees, -90 to 90")
                        ->capture_default_str()
                        ->check(CLI::Range(-90.0, 90.0));
  auto* view_opt =
      app.add_option(
             "--view", view,
             "Look from the patient's anterior, posterior, left, right, superior or inferior side (sets --azimuth "
             "and --elevation; head up, or the front up from above and below)")
          ->check(CLI::IsMember({"anterior", "posterior", "left", "right", "superior", "inferior"}))
          ->excludes(azimuth)
          ->excludes(elevation);
  auto* up_axis_opt =
      app.add_option("--up-axis", up_axis, "Orbit up axis: x, y, z, -z ... or X,Y,Z")->capture_default_str();
  auto* distance = app.add_option("--distance", orbit.distance, "Orbit eye distance in mm (0: fit the volume)")
                       ->capture_default_str();
  app.add_flag("--orientation-marker", orientation_marker,
               "Label the frame's edges with the patient directions they face (L/R, A/P, S/I), in the PNG frames");
  auto* fit_opt =
      app.add_option("--fit", fit,
                     "What the orbit frames and turns about: box (the whole volume) or visible (the bricks the "
                     "transfer function does not make transparent)")
          ->capture_default_str()
          ->check(CLI::IsMember({"box", "visible"}));
  app.add_option("--fov", orbit.fov_deg, "Vertical field of view in degrees")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 179.999));
  app.add_flag("--ortho", ortho, "Orthographic projection");
  // The orbit's own placing has no say over an explicit camera: refused beside it, not ignored.
  app.add_option("--eye", eye,
                 "Explicit camera: eye X,Y,Z (with --center and --up); an orbit turns it by each frame's azimuth "
                 "about --up through --center")
      ->excludes(view_opt)
      ->excludes(elevation)
      ->excludes(up_axis_opt)
      ->excludes(distance)
      ->excludes(fit_opt);
  app.add_option("--center", center, "Explicit camera: centre X,Y,Z");
  app.add_option("--up", up, "Explicit camera: up vector X,Y,Z");

  auto& s = settings;
  // Coefficients scale light: a negative one would take it away, and above
  // 100 no picture is left to see.
  app.add_option("--ambient", s.shading.ambient, "Ambient coefficient (0 to 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--diffuse", s.shading.diffuse, "Diffuse coefficient (0 to 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--specular", s.shading.specular, "Specular coefficient (0 to 100)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--shininess", s.shading.shininess, "Specular exponent")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e4));
  app.add_option("--light-pos", light_pos, "Light position X,Y,Z in mm (default: at the eye)");
  app.add_option("--light-color", light_color, "Light colour R,G,B, each 0 to 1 (default 1,1,1)");
  app.add_option("--background", background,
                 "Background colour R,G,B, each 0 to 1 (default 0,0,0), or 'transparent': PNGs with alpha (not "
                 "premultiplied), EXRs premultiplied, over black");
}

void RenderOptions::add_sampling_options(CLI::App& app) {
  auto& s = settings;
  app.add_option("--step", s.step_mm, "Sample step in mm (0: half the smallest spacing)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--ert", s.early_termination, "Early ray termination opacity (1: off)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("!--no-skip", s.skip_empty, "Do not skip empty space (blocks the transfer function makes transparent)");
  app.add_flag("--preintegrate", s.preintegrate,
               "Pre-integrated classification: classify each step's whole segment (for steep transfer functions; "
               "composite only)");
  app.add_option("--shading", shading, "Blinn-Phong shading: on or off")
      ->capture_default_str()
      ->check(CLI::IsMember({"on", "off"}));
  std::vector<std::string> blends;
  for (const BlendMode& m : kBlendModes) blends.emplace_back(m.name);
  app.add_option("--blend", blend,
                 "How a ray's samples become its pixel (default: the transfer function's):" + blend_help())
      ->check(CLI::IsMember(blends));
}

void RenderOptions::finish() {
  char x = 0;
  std::stringstream ss(size);
  if (!(ss >> width >> x >> height) || (x != 'x' && x != 'X') || ss.peek() != EOF || width < 1 || height < 1 ||
      width > 65536 || height > 65536 || static_cast<std::int64_t>(width) * height > (std::int64_t{1} << 31))
    throw CLI::ValidationError("--size", "'" + size + "' is not WxH with 1 <= W, H <= 65536 (and W*H < 2^31)");
  try {
    orbit.up_axis = parse_axis(up_axis);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--up-axis", e.what());
  }
  orbit.projection = ortho ? Projection::Orthographic : Projection::Perspective;
  if (!view.empty()) patient_view(view, orbit.azimuth_deg, orbit.elevation_deg);
  const int explicit_parts = !eye.empty() + !center.empty() + !up.empty();
  if (explicit_parts != 0 && explicit_parts != 3)
    throw CLI::ValidationError("--eye", "an explicit camera needs all of --eye, --center and --up");
  if (explicit_parts == 3) {
    const auto e = parse_vec3(eye, "--eye"), c = parse_vec3(center, "--center"), u = parse_vec3(up, "--up");
    if (e == c) throw CLI::ValidationError("--eye", "eye and centre must differ");
    if (glm::length(glm::cross(c - e, u)) == 0.0)
      throw CLI::ValidationError("--up", "the up vector must not be parallel to the view direction");
  }
  settings.shading.enabled = shading == "on";
  if (!blend.empty()) settings.blend = blend_named(blend);
  if (!light_pos.empty()) settings.shading.light_position = parse_vec3(light_pos, "--light-pos");
  if (!light_color.empty()) settings.shading.light_color = parse_colour(light_color, "--light-color");
  if (transparent()) {
    settings.background = {0.0, 0.0, 0.0};  // the colour then is premultiplied by the alpha
    if (orientation_marker)
      throw CLI::ValidationError("--orientation-marker",
                                 "the marker is drawn on opaque PNGs only, not with "
                                 "--background transparent");
  } else if (!background.empty()) {
    settings.background = parse_colour(background, "--background");
  }
}

Volume RenderOptions::load_voxels() const {
  if (!raw_dims.empty()) {
    RawSpec spec;
    const auto d = parse_vec3(raw_dims, "--raw-dims");
    spec.dims = {static_cast<std::int64_t>(d.x), static_cast<std::int64_t>(d.y), static_cast<std::int64_t>(d.z)};
    if (!parse_scalar_name(raw_type, spec.type))
      throw CLI::ValidationError("--raw-type", "'" + raw_type + "' is not a scalar type");
    spec.spacing = parse_vec3(raw_spacing, "--raw-spacing");
    spec.big_endian = raw_big_endian;
    spec.header_bytes = raw_skip;
    return load_raw(volume, spec);
  }
  LoadLimits limits;
  limits.series = series;
  return load_volume(volume, limits);
}

BrickedVolume RenderOptions::load() const { return make_bricks(load_voxels(), brick_size); }

TransferFunction RenderOptions::load_tf(const IntensityStats* volume, std::string* chosen) const {
  TransferFunction t;
  if (auto_tf()) {
    if (!volume) throw std::logic_error("--tf auto needs the volume's values");
    AutoTransferFunction a = auto_transfer_function(*volume);
    if (chosen) *chosen = fmt::format("transfer function {} (--tf picks another)", a.why);
    t = std::move(a.tf);
  } else {
    t = load_transfer_function(tf);
  }
  if (window || level) {
    try {
      t = windowed(t, window.value_or(t.domain_hi() - t.domain_lo()),
                   level.value_or((t.domain_lo() + t.domain_hi()) / 2));
    } catch (const TransferFunctionError& e) {
      throw CLI::ValidationError("--window", e.what());
    }
  }
  if (const Blend b = settings.blend.value_or(t.blend); settings.preintegrate && is_projection(b))
    throw CLI::ValidationError("--preintegrate",
                               "pre-integration applies to composite blending only, and this render "
                               "blends by " +
                                   std::string(blend_name(b)));
  return t;
}

std::optional<Camera> RenderOptions::explicit_camera() const {
  if (eye.empty()) return std::nullopt;
  Camera c;
  c.eye = parse_vec3(eye, "--eye");
  c.center = parse_vec3(center, "--center");
  c.up = parse_vec3(up, "--up");
  return c;
}

Camera RenderOptions::camera(const VolumeMeta& meta, double azimuth_deg, const TransferFunction& tf) const {
  if (const std::optional<Camera> c = explicit_camera())
    return turned(vrc::explicit_camera(meta, c->eye, c->center, c->up, orbit.fov_deg, orbit.projection), azimuth_deg);
  OrbitSpec o = orbit;
  o.azimuth_deg = azimuth_deg;
  if (fit_visible()) o.fit = visible_box(meta, tf, settings);
  return orbit_camera(meta, o, static_cast<double>(width) / height);
}

}  // namespace vrc::cli
