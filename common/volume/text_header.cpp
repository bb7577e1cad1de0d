#include "common/volume/text_header.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>

#include "common/volume/volume_checks.h"
#include "common/volume/volume_file.h"

namespace vrc {

HeaderLines::HeaderLines(std::string path) : path_(std::move(path)) {
  InputFile f = open_input(path_);
  text_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(f.size, kMaxHeaderBytes)));
  f.stream.read(text_.data(), static_cast<std::streamsize>(text_.size()));
  if (static_cast<std::size_t>(f.stream.gcount()) != text_.size()) fail(path_, "read error in header");
  whole_file_ = text_.size() == f.size;
}

std::optional<std::string_view> HeaderLines::next() {
  const std::size_t newline = text_.find('\n', pos_);
  if (newline == std::string::npos && !whole_file_) {
    fail(path_, fmt::format("header does not end within its first {} bytes", kMaxHeaderBytes));
  }
  if (pos_ == text_.size()) return std::nullopt;
  const std::size_t end = newline == std::string::npos ? text_.size() : newline;
  std::string_view line(text_.data() + pos_, end - pos_);
  pos_ = newline == std::string::npos ? end : end + 1;
  ++line_number_;
  if (line.ends_with('\r')) line.remove_suffix(1);
  return line;
}

void HeaderLines::fail_malformed(std::string_view line, std::string_view expected) const {
  fail(path_, fmt::format("malformed header line {}: {} (expected {})", line_number_, quote(line), expected));
}

void HeaderFields::add(std::string key, std::string_view value) {
  if (!fields_.emplace(key, value).second) fail(path_, fmt::format("duplicate field {}", quote(key)));
}

std::optional<std::string_view> HeaderFields::get(std::initializer_list<std::string_view> names) const {
  for (const auto name : names) {
    if (const auto it = fields_.find(name); it != fields_.end()) return it->second;
  }
  return std::nullopt;
}

std::string_view HeaderFields::require(std::string_view name) const {
  const auto value = get({name});
  if (!value) fail(path_, fmt::format("missing required field '{}'", name));
  return *value;
}

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::vector<std::string_view> split(std::string_view s, std::string_view separators) {
  std::vector<std::string_view> parts;
  std::size_t pos = 0;
  while ((pos = s.find_first_not_of(separators, pos)) != std::string_view::npos) {
    const auto end = std::min(s.find_first_of(separators, pos), s.size());
    parts.push_back(s.substr(pos, end - pos));
    pos = end;
  }
  return parts;
}

namespace {
template <class T>
T parse_number(const std::string& path, std::string_view field, std::string_view token, std::string_view kind) {
  T value{};
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || end != token.data() + token.size()) {
    fail(path, fmt::format("malformed '{}': {} is not {}", field, quote(token), kind));
  }
  return value;
}

std::vector<std::string_view> three_tokens(const std::string& path, std::string_view field, std::string_view value,
                                           std::string_view separators) {
  auto tokens = split(value, separators);
  if (tokens.size() != 3) {
    fail(path, fmt::format("malformed '{}': expected 3 values, got {} in {}", field, tokens.size(), quote(value)));
  }
  return tokens;
}
}  // namespace

std::int64_t parse_integer(const std::string& path, std::string_view field, std::string_view token) {
  return parse_number<std::int64_t>(path, field, token, "an integer");
}

double parse_real(const std::string& path, std::string_view field, std::string_view token) {
  return parse_number<double>(path, field, token, "a number");
}

std::array<std::int64_t, 3> parse_integers3(const std::string& path, std::string_view field, std::string_view value) {
  const auto t = three_tokens(path, field, value, " \t");
  return {parse_integer(path, field, t[0]), parse_integer(path, field, t[1]), parse_integer(path, field, t[2])};
}

glm::dvec3 parse_reals3(const std::string& path, std::string_view field, std::string_view value, bool commas) {
  const auto t = three_tokens(path, field, value, commas ? ", \t" : " \t");
  return {parse_real(path, field, t[0]), parse_real(path, field, t[1]), parse_real(path, field, t[2])};
}

}  // namespace vrc
