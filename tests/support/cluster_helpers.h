// Jobs and reference images for the cluster tests.
#pragma once

#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>

#include "common/render/pixel_format.h"
#include "common/render/render_image.h"
#include "common/render/visible_box.h"
#include "common/volume/synthetic_volumes.h"
#include "proto/convert.h"

namespace vrc::test {

inline proto::SubmitJob orbit_job(const std::string& volume, const std::string& tf_preset, std::uint32_t w,
                                  std::uint32_t h, std::vector<double> azimuths, double elevation = 15.0) {
  proto::SubmitJob j;
  j.volume = volume;
  j.tf_json = to_json(load_transfer_function(tf_preset)).dump();
  j.settings = proto::to_msg(RenderSettings{});
  j.width = w;
  j.height = h;
  j.elevation_deg = elevation;
  j.azimuths_deg = std::move(azimuths);
  // Float colours, so that the tests compare every bit of them; 8-bit RGB has its own.
  j.pixel_format = static_cast<std::uint8_t>(PixelFormat::RgbaF32);
  return j;
}

// vrc render of the same frame in one process: the bytes every cluster frame must equal.
inline std::vector<PixelColor> reference_frame(const BrickedVolume& vol, const proto::SubmitJob& j, std::size_t frame) {
  OrbitSpec o;
  o.up_axis = proto::from_msg(j.up_axis);
  o.azimuth_deg = j.azimuths_deg[frame];
  o.elevation_deg = j.elevation_deg;
  o.distance = j.distance;
  o.fov_deg = j.fov_deg;
  const TransferFunction tf = parse_transfer_function(nlohmann::json::parse(j.tf_json), "tf");
  if (j.fit_visible) o.fit = visible_box(vol.meta, tf, proto::from_msg(j.settings));
  const Camera cam = orbit_camera(vol.meta, o, static_cast<double>(j.width) / j.height);
  const FrameSetup f(vol.meta, tf, proto::from_msg(j.settings), cam, static_cast<int>(j.width),
                     static_cast<int>(j.height));
  return render_image(f, vol.bricks, 2).pixels;
}

inline bool same_colors(const std::vector<char>& wire, const std::vector<PixelColor>& ref) {
  return wire.size() == ref.size() * sizeof(PixelColor) && std::memcmp(wire.data(), ref.data(), wire.size()) == 0;
}

// The 8-bit RGB of a PNG job against the PNG bytes of the reference.
inline bool same_rgb8(const std::vector<char>& wire, const std::vector<PixelColor>& ref) {
  if (wire.size() != ref.size() * 3) return false;
  for (std::size_t i = 0; i < ref.size(); ++i)
    if (static_cast<std::uint8_t>(wire[3 * i]) != to_8bit(ref[i].r) ||
        static_cast<std::uint8_t>(wire[3 * i + 1]) != to_8bit(ref[i].g) ||
        static_cast<std::uint8_t>(wire[3 * i + 2]) != to_8bit(ref[i].b))
      return false;
  return true;
}

inline std::shared_ptr<const BrickedVolume> shared_phantom(std::int64_t n, int brick) {
  return std::make_shared<const BrickedVolume>(make_bricks(shepp_logan_volume(n), brick));
}

}  // namespace vrc::test
