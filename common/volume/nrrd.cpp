// NRRD (teem.sourceforge.net/nrrd/format.html), attached or detached header,
// raw or gzip encoding.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>
#include <optional>

#include "common/volume/text_header.h"
#include "common/volume/volume_checks.h"
#include "common/volume/volume_file.h"
#include "common/volume/volume_io.h"

namespace vrc {

namespace {
bool is_magic(std::string_view line) {
  return line.size() == 8 && line.starts_with("NRRD000") && line[7] >= '1' && line[7] <= '5';
}

// Vectors are "(x,y,z)" and may hold spaces, so they are cut at parentheses,
// not at whitespace; anything else ("none") is a token of its own.
std::vector<std::string_view> vector_tokens(std::string_view value) {
  std::vector<std::string_view> tokens;
  std::size_t pos = 0;
  while ((pos = value.find_first_not_of(" \t", pos)) != std::string_view::npos) {
    const bool vector = value[pos] == '(';
    std::size_t end = vector ? value.find(')', pos) : value.find_first_of(" \t", pos);
    end = std::min(vector && end != std::string_view::npos ? end + 1 : end, value.size());
    tokens.push_back(value.substr(pos, end - pos));
    pos = end;
  }
  return tokens;
}

glm::dvec3 parse_vector(const std::string& path, std::string_view field, std::string_view token) {
  if (token.size() < 2 || token.front() != '(' || token.back() != ')') {
    fail(path, fmt::format("malformed '{}': {} is not a vector like (x,y,z)", field, quote(token)));
  }
  return parse_reals3(path, field, token.substr(1, token.size() - 2), true);
}

// The header's space as the signs that take its coordinates to LPS
// (patient_space.h). Without one, or in a space with no anatomical meaning,
// the axes are taken as LPS's, as vrc always did.
glm::dvec3 signs_to_lps(const std::string& path, std::optional<std::string_view> space) {
  if (!space) return {1, 1, 1};
  const std::string s = lower(*space);
  if (s == "left-posterior-superior" || s == "lps" || s == "scanner-xyz" || s == "3d-right-handed") return {1, 1, 1};
  if (s == "right-anterior-superior" || s == "ras") return {-1, -1, 1};
  if (s == "left-anterior-superior" || s == "las") return {1, -1, 1};
  fail(path, fmt::format("unsupported space {} (3-D spaces: right-anterior-superior, left-anterior-superior, "
                         "left-posterior-superior, scanner-xyz, 3D-right-handed)",
                         quote(*space)));
}

// Each axis's vector: its direction (in LPS) and, by its length, its spacing.
void read_directions(const std::string& path, std::string_view value, const glm::dvec3& signs, Volume& v) {
  const auto tokens = vector_tokens(value);
  if (tokens.size() != 3)
    fail(path, fmt::format("malformed 'space directions': expected 3 vectors, got {}", tokens.size()));
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 d = signs * parse_vector(path, "space directions", tokens[a]);
    v.directions[a] = d;
    v.spacing[a] = glm::length(d);  // exact for a vector along an axis: sqrt(x * x) is |x|
  }
}

HeaderFields read_fields(const std::string& path, HeaderLines& lines, bool& data_follows) {
  const auto magic = lines.next();
  if (!magic || !is_magic(*magic)) fail(path, "bad magic: not a NRRD file (first line must be NRRD0001..NRRD0005)");
  HeaderFields fields(path);
  data_follows = false;
  while (const auto line = lines.next()) {
    if (line->empty()) {
      data_follows = true;
      break;
    }
    // Comments and key/value pairs say nothing about the voxels.
    if (line->front() == '#' || line->find(":=") != std::string_view::npos) continue;
    const auto colon = line->find(':');
    if (colon == std::string_view::npos || trim(line->substr(0, colon)).empty()) {
      lines.fail_malformed(*line, "'field: value'");
    }
    fields.add(lower(trim(line->substr(0, colon))), trim(line->substr(colon + 1)));
  }
  return fields;
}

VoxelSource locate_data(const std::string& path, const HeaderFields& fields, const HeaderLines& lines,
                        bool data_follows) {
  VoxelSource src;
  if (const auto file = fields.get({"data file", "datafile"})) {
    if (*file == "LIST" || file->starts_with("LIST ") || file->find('%') != std::string_view::npos) {
      fail(path, "multi-file data ('data file' list or pattern) not supported");
    }
    src.path = (std::filesystem::path(path).parent_path() / std::string(*file)).string();
  } else {
    if (!data_follows) fail(path, "missing data: no blank line after the header and no 'data file' field");
    src.path = path;
    src.offset = lines.offset();
  }
  const std::string encoding = lower(fields.require("encoding"));
  if (encoding != "raw" && encoding != "gzip" && encoding != "gz") {
    fail(path, fmt::format("unsupported encoding {} (only raw and gzip)", quote(encoding)));
  }
  src.compressed = encoding != "raw";
  if (const auto skip = fields.get({"byte skip"})) {
    const std::int64_t n = parse_integer(path, "byte skip", *skip);
    if (n < -1 || (n == -1 && src.compressed)) {
      fail(path, fmt::format("bad 'byte skip' {} (must be >= 0, or -1 with raw encoding)", n));
    }
    src.at_end = n == -1;
    src.skip = src.at_end ? 0 : static_cast<std::uint64_t>(n);
  }
  if (const auto lines_to_skip = fields.get({"line skip"}); lines_to_skip && *lines_to_skip != "0") {
    fail(path, "'line skip' not supported");
  }
  return src;
}
}  // namespace

Volume load_nrrd(const std::string& path, const LoadLimits& limits) {
  HeaderLines lines(path);
  bool data_follows;
  const HeaderFields fields = read_fields(path, lines, data_follows);

  check_dimension(path, parse_integer(path, "dimension", fields.require("dimension")));
  Volume v;
  v.type = parse_type(path, lower(fields.require("type")));
  v.dims = parse_integers3(path, "sizes", fields.require("sizes"));
  const auto spacings = fields.get({"spacings"});
  const auto directions = fields.get({"space directions"});
  if (spacings && directions) fail(path, "both 'spacings' and 'space directions' given");
  const glm::dvec3 signs = signs_to_lps(path, fields.get({"space"}));
  if (spacings) v.spacing = parse_reals3(path, "spacings", *spacings);
  if (directions) read_directions(path, *directions, signs, v);
  if (const auto origin = fields.get({"space origin"})) v.origin = signs * parse_vector(path, "space origin", *origin);
  check_geometry(path, v, limits.max_voxel_bytes);

  VoxelSource src = locate_data(path, fields, lines, data_follows);
  check_confined(path, src.path, limits.confine_to);
  if (scalar_size(v.type) > 1) {
    const std::string endian = lower(fields.require("endian"));
    if (endian != "little" && endian != "big") fail(path, fmt::format("malformed 'endian': {}", quote(endian)));
    src.big_endian = endian == "big";
  }
  read_voxels(src, v);
  return v;
}

}  // namespace vrc
