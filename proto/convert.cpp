#include "convert.h"

#include <cmath>
#include <cstring>

#include "codec.h"
#include "pixel_packing.h"

namespace vrc::proto {

namespace {
void require(bool ok, const char* what) {
  if (!ok) throw ProtocolError(what);
}
// Lengths in mm and colours: finite, and far below where doubles stop being
// integers (msgpack-c 4.1 mis-packs a double of exactly 2^64, and the master
// re-encodes what clients send), and any volume, camera or light.
constexpr double kMaxMagnitude = 1e15;
bool sane(double x) { return std::isfinite(x) && std::abs(x) <= kMaxMagnitude; }
bool finite(const Vec3& v) { return sane(v.x) && sane(v.y) && sane(v.z); }
}  // namespace

Vec3 to_msg(const glm::dvec3& v) { return {v.x, v.y, v.z}; }
glm::dvec3 from_msg(const Vec3& v) { return {v.x, v.y, v.z}; }

CameraMsg to_msg(const Camera& c) {
  return {to_msg(c.eye),
          to_msg(c.center),
          to_msg(c.up),
          c.fov_deg,
          static_cast<std::uint8_t>(c.projection == Projection::Orthographic),
          c.ortho_height};
}

Camera from_msg(const CameraMsg& m) {
  require(finite(m.eye) && finite(m.center) && finite(m.up), "camera vectors must be finite");
  require(m.fov_deg > 0 && m.fov_deg < 180, "camera field of view must lie in (0, 180)");
  require(m.ortho_height > 0 && sane(m.ortho_height), "camera ortho height must be positive");
  require(m.orthographic <= 1, "camera projection is 0 or 1");
  Camera c;
  c.eye = from_msg(m.eye);
  c.center = from_msg(m.center);
  c.up = from_msg(m.up);
  c.fov_deg = m.fov_deg;
  c.projection = m.orthographic ? Projection::Orthographic : Projection::Perspective;
  c.ortho_height = m.ortho_height;
  return c;
}

SettingsMsg to_msg(const RenderSettings& s) {
  SettingsMsg m;
  m.step_mm = s.step_mm;
  m.early_termination = s.early_termination;
  m.skip_empty = s.skip_empty;
  m.shading = s.shading.enabled;
  m.ambient = s.shading.ambient;
  m.diffuse = s.shading.diffuse;
  m.specular = s.shading.specular;
  m.shininess = s.shading.shininess;
  m.light_color = to_msg(s.shading.light_color);
  m.light_at_eye = !s.shading.light_position.has_value();
  if (s.shading.light_position) m.light_position = to_msg(*s.shading.light_position);
  m.blend = s.blend ? 1 + static_cast<std::uint8_t>(*s.blend) : 0;  // blend_modes.h
  m.background = to_msg(s.background);
  m.preintegrate = s.preintegrate;
  return m;
}

RenderSettings from_msg(const SettingsMsg& m) {
  require(sane(m.step_mm) && m.step_mm >= 0, "step must be >= 0");
  require(m.early_termination >= 0 && m.early_termination <= 1, "early termination lies in [0, 1]");
  for (double k : {m.ambient, m.diffuse, m.specular, m.shininess})
    require(std::isfinite(k) && k >= 0 && k <= 1e4, "shading coefficients must be finite and >= 0");
  require(finite(m.light_color) && finite(m.light_position) && finite(m.background), "colours must be finite");
  require(m.blend <= kBlendModes.size(), "blend is 0 (the transfer function's) or a mode of blend_modes.h");
  RenderSettings s;
  s.step_mm = m.step_mm;
  s.early_termination = m.early_termination;
  s.skip_empty = m.skip_empty;
  s.shading.enabled = m.shading;
  s.shading.ambient = m.ambient;
  s.shading.diffuse = m.diffuse;
  s.shading.specular = m.specular;
  s.shading.shininess = m.shininess;
  s.shading.light_color = from_msg(m.light_color);
  if (!m.light_at_eye) s.shading.light_position = from_msg(m.light_position);
  if (m.blend) s.blend = static_cast<Blend>(m.blend - 1);
  s.background = from_msg(m.background);
  s.preintegrate = m.preintegrate;
  return s;
}

namespace {
static_assert(sizeof(BrickRange) == 2 * sizeof(float), "a range is its two floats");
std::vector<char> range_bytes(const std::vector<BrickRange>& r) {
  std::vector<char> out(r.size() * sizeof(BrickRange));
  if (!r.empty()) std::memcpy(out.data(), r.data(), out.size());
  return out;
}
BrickRange range_at(const std::vector<char>& bytes, std::uint32_t i) {
  BrickRange r;
  std::memcpy(&r, bytes.data() + std::size_t{i} * sizeof r, sizeof r);
  return r;
}
}  // namespace

VolumeMetaMsg to_msg(const VolumeMeta& m) {
  VolumeMetaMsg out;
  out.content_hash = m.content_hash;
  out.dims = {m.dims()[0], m.dims()[1], m.dims()[2]};
  out.spacing = to_msg(m.spacing);
  out.origin = to_msg(m.origin);
  out.type = static_cast<std::uint8_t>(m.type);
  out.value_scale = m.value_scale;
  out.value_offset = m.value_offset;
  out.brick_size = m.grid.brick_size;
  out.block_ranges = range_bytes(m.block_ranges);
  out.block_border_ranges = range_bytes(m.block_border_ranges);
  deflate_pixels(out.block_ranges, out.block_border_ranges, out.packing);
  return out;
}

VolumeMeta from_msg(const VolumeMetaMsg& in) {
  require(in.dims.size() == 3, "volume dims must have 3 entries");
  for (auto d : in.dims) require(d >= 1 && d <= (1 << 20), "volume dims out of range");
  require(in.dims[0] * in.dims[1] * in.dims[2] <= (std::int64_t{1} << 34), "volume too large");
  require(finite(in.spacing) && in.spacing.x > 0 && in.spacing.y > 0 && in.spacing.z > 0, "spacing must be > 0");
  require(finite(in.origin) && sane(in.value_scale) && sane(in.value_offset), "volume numbers must be finite");
  require(in.type <= static_cast<std::uint8_t>(ScalarType::Float64), "unknown scalar type");
  require(in.brick_size >= 1 && in.brick_size <= 1024, "brick size out of range");
  VolumeMeta m;
  m.content_hash = in.content_hash;
  m.grid.dims = {in.dims[0], in.dims[1], in.dims[2]};
  m.grid.brick_size = in.brick_size;
  m.spacing = from_msg(in.spacing);
  m.origin = from_msg(in.origin);
  m.type = static_cast<ScalarType>(in.type);
  m.value_scale = in.value_scale;
  m.value_offset = in.value_offset;
  // In 64 bits: the grid's own 32-bit counts would wrap for a huge grid of tiny bricks.
  std::uint64_t bricks = 1, blocks = 1;
  for (int a = 0; a < 3; ++a) {
    bricks *= static_cast<std::uint64_t>(m.grid.bricks(a));
    blocks *= static_cast<std::uint64_t>(m.grid.blocks(a));
  }
  // Each table at most what one message holds by default, deflated or not:
  // a small message cannot claim a grid whose tables would take gigabytes.
  require(bricks < (std::uint64_t{1} << 31) && sizeof(BrickRange) * blocks <= kDefaultMaxMessageBytes,
          "too many bricks or blocks");
  // Inflated to exactly the grid's tables, or refused.
  const std::vector<char>*ranges = &in.block_ranges, *border = &in.block_border_ranges;
  std::vector<char> inflated_ranges, inflated_border;
  if (in.packing != kPlain) {
    inflated_ranges = in.block_ranges;
    inflated_border = in.block_border_ranges;
    std::uint8_t packing = in.packing;
    const std::string error = unpack_pixels(inflated_ranges, inflated_border, packing, sizeof(BrickRange) * blocks,
                                            sizeof(BrickRange) * blocks);
    require(error.empty(), ("block ranges: " + error).c_str());
    ranges = &inflated_ranges;
    border = &inflated_border;
  }
  require(ranges->size() == sizeof(BrickRange) * blocks, "block ranges do not match the grid");
  require(border->size() == ranges->size(), "block border ranges do not match the grid");
  m.block_ranges.resize(m.grid.block_count());
  m.block_border_ranges.resize(m.grid.block_count());
  m.ranges.assign(m.grid.brick_count(), {INFINITY, -INFINITY});
  for (std::uint32_t b = 0; b < m.grid.block_count(); ++b) {
    const BrickRange r = range_at(*ranges, b), wide = range_at(*border, b);
    const float lo = r.min, hi = r.max;
    require(sane(lo) && sane(hi) && lo <= hi, "block range must be finite and ordered");
    m.block_ranges[b] = r;
    require(sane(wide.min) && sane(wide.max) && wide.min <= lo && hi <= wide.max,
            "block border range must be finite and hold the block's range");
    m.block_border_ranges[b] = wide;
    auto& br = m.ranges[m.grid.brick_of_block(b)];
    br.min = std::min(br.min, lo);
    br.max = std::max(br.max, hi);
  }
  return m;
}

VoxelData to_voxel_data(const Brick& b, std::uint64_t dataset) {
  VoxelData d;
  d.dataset = dataset;
  d.brick = b.id;
  d.origin = {b.origin[0], b.origin[1], b.origin[2]};
  d.size = {b.size[0], b.size[1], b.size[2]};
  const auto* bytes = reinterpret_cast<const char*>(b.data.data());
  d.data.assign(bytes, bytes + b.data.size());  // no zero-filling resize first: a frame 1 deals megabytes
  return d;
}

std::shared_ptr<const Brick> from_voxel_data(const VoxelData& d, const VolumeMeta& meta) {
  const BrickGrid& g = meta.grid;
  require(d.brick < g.brick_count(), "brick id out of range");
  require(d.origin.size() == 3 && d.size.size() == 3, "brick origin and size need 3 entries");
  const auto bc = g.coords(d.brick);
  auto b = std::make_shared<Brick>();
  b->id = d.brick;
  b->type = meta.type;
  for (int a = 0; a < 3; ++a) {
    require(d.origin[a] == g.cell_begin(a, bc[a]) - 1, "brick origin does not match its id");
    require(d.size[a] == g.cell_end(a, bc[a]) - g.cell_begin(a, bc[a]) + 3, "brick size does not match its id");
    b->origin[a] = d.origin[a];
    b->size[a] = d.size[a];
  }
  require(d.data.size() == static_cast<std::size_t>(b->size[0] * b->size[1] * b->size[2]) * scalar_size(meta.type),
          "brick byte count does not match its size");
  const auto* bytes = reinterpret_cast<const std::byte*>(d.data.data());
  b->data.assign(bytes, bytes + d.data.size());
  return b;
}

}  // namespace vrc::proto
