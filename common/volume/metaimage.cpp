// MetaImage (ITK): .mhd header with the data in ElementDataFile, or .mha with
// ElementDataFile = LOCAL and the data right after the header.
#include <fmt/format.h>

#include <filesystem>

#include "common/volume/text_header.h"
#include "common/volume/volume_checks.h"
#include "common/volume/volume_file.h"
#include "common/volume/volume_io.h"

namespace vrc {

namespace {
bool parse_bool(const std::string& path, std::string_view field, std::string_view value) {
  const std::string v = lower(value);
  if (v == "true" || v == "1") return true;
  if (v == "false" || v == "0") return false;
  fail(path, fmt::format("malformed '{}': {} is not True or False", field, quote(value)));
}

// ElementDataFile is the last field; the data, if LOCAL, starts on the next line.
HeaderFields read_fields(const std::string& path, HeaderLines& lines) {
  HeaderFields fields(path);
  for (;;) {
    const auto line = lines.next();
    if (!line) fail(path, "missing required field 'ElementDataFile'");
    if (trim(*line).empty()) continue;
    const auto eq = line->find('=');
    const auto key = trim(line->substr(0, eq));
    if (eq == std::string_view::npos || key.empty()) lines.fail_malformed(*line, "'Key = Value'");
    fields.add(std::string(key), trim(line->substr(eq + 1)));
    if (key == "ElementDataFile") return fields;
  }
}

// TransformMatrix lists each index axis's direction in turn (ITK's
// MetaImageIO: values 0-2 are the first axis's), in LPS, ITK's patient space.
// AnatomicalOrientation only names what the matrix says, and ITK ignores it
// when reading; so does vrc.
void read_directions(const std::string& path, const HeaderFields& fields, Volume& v) {
  const auto matrix = fields.get({"TransformMatrix", "Rotation", "Orientation"});
  if (!matrix) return;
  const auto values = split(*matrix, " \t");
  if (values.size() != 9)
    fail(path, fmt::format("malformed 'TransformMatrix': expected 9 values, got {}", values.size()));
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      v.directions[a][b] = parse_real(path, "TransformMatrix", values[static_cast<std::size_t>(3 * a + b)]);
}

VoxelSource locate_data(const std::string& path, const HeaderFields& fields, const HeaderLines& lines) {
  VoxelSource src;
  const auto file = fields.require("ElementDataFile");
  if (file == "LOCAL") {
    src.path = path;
    src.offset = lines.offset();
  } else if (file.starts_with("LIST") || file.find('%') != std::string_view::npos) {
    fail(path, "multi-file data (ElementDataFile list or pattern) not supported");
  } else {
    src.path = (std::filesystem::path(path).parent_path() / std::string(file)).string();
  }
  if (const auto binary = fields.get({"BinaryData"}); binary && !parse_bool(path, "BinaryData", *binary)) {
    fail(path, "ASCII data (BinaryData = False) not supported");
  }
  if (const auto msb = fields.get({"BinaryDataByteOrderMSB", "ElementByteOrderMSB"})) {
    src.big_endian = parse_bool(path, "BinaryDataByteOrderMSB", *msb);
  }
  if (const auto compressed = fields.get({"CompressedData"}))
    src.compressed = parse_bool(path, "CompressedData", *compressed);
  if (const auto size = fields.get({"CompressedDataSize"}); size && src.compressed) {
    const std::int64_t n = parse_integer(path, "CompressedDataSize", *size);
    if (n <= 0) fail(path, fmt::format("bad 'CompressedDataSize' {} (must be positive)", n));
    src.compressed_bytes = static_cast<std::uint64_t>(n);
  }
  if (const auto header_size = fields.get({"HeaderSize"})) {
    const std::int64_t n = parse_integer(path, "HeaderSize", *header_size);
    if (n < -1) fail(path, fmt::format("bad 'HeaderSize' {} (must be >= 0, or -1 for data at the end)", n));
    if (n != 0 && src.compressed) fail(path, "HeaderSize with CompressedData not supported");
    src.at_end = n == -1;
    src.skip = src.at_end ? 0 : static_cast<std::uint64_t>(n);
  }
  return src;
}
}  // namespace

Volume load_metaimage(const std::string& path, const LoadLimits& limits) {
  HeaderLines lines(path);
  const HeaderFields fields = read_fields(path, lines);

  check_dimension(path, parse_integer(path, "NDims", fields.require("NDims")));
  Volume v;
  v.dims = parse_integers3(path, "DimSize", fields.require("DimSize"));
  v.type = parse_type(path, fields.require("ElementType"));
  if (const auto channels = fields.get({"ElementNumberOfChannels"})) {
    const std::int64_t n = parse_integer(path, "ElementNumberOfChannels", *channels);
    if (n != 1) fail(path, fmt::format("ElementNumberOfChannels is {}; only one channel per voxel is supported", n));
  }
  if (const auto spacing = fields.get({"ElementSpacing", "ElementSize"})) {
    v.spacing = parse_reals3(path, "ElementSpacing", *spacing);
  }
  if (const auto origin = fields.get({"Offset", "Origin", "Position"}))
    v.origin = parse_reals3(path, "Offset", *origin);
  read_directions(path, fields, v);
  check_geometry(path, v, limits.max_voxel_bytes);
  const VoxelSource src = locate_data(path, fields, lines);
  check_confined(path, src.path, limits.confine_to);
  read_voxels(src, v);
  return v;
}

}  // namespace vrc
