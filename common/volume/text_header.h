// What the text headers of NRRD and MetaImage share: reading the start of
// the file line by line, collecting fields, and parsing values strictly.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <glm/vec3.hpp>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vrc {

// Headers are small; refusing longer ones keeps a binary file from being
// read whole in search of a line break.
inline constexpr std::size_t kMaxHeaderBytes = 1 << 20;

class HeaderLines {
 public:
  explicit HeaderLines(std::string path);
  // The next line without its line ending; nullopt at the end of the file.
  std::optional<std::string_view> next();
  // Just past the last line returned: where attached data starts.
  std::uint64_t offset() const { return pos_; }
  [[noreturn]] void fail_malformed(std::string_view line, std::string_view expected) const;

 private:
  std::string path_;
  std::string text_;
  bool whole_file_ = false;
  std::size_t pos_ = 0;
  int line_number_ = 0;
};

class HeaderFields {
 public:
  explicit HeaderFields(std::string path) : path_(std::move(path)) {}
  void add(std::string key, std::string_view value);
  // The value of the first of these names (aliases of one field) present.
  std::optional<std::string_view> get(std::initializer_list<std::string_view> names) const;
  std::string_view require(std::string_view name) const;

 private:
  std::string path_;
  std::map<std::string, std::string, std::less<>> fields_;
};

std::string_view trim(std::string_view s);
std::string lower(std::string_view s);
std::vector<std::string_view> split(std::string_view s, std::string_view separators);

std::int64_t parse_integer(const std::string& path, std::string_view field, std::string_view token);
double parse_real(const std::string& path, std::string_view field, std::string_view token);
std::array<std::int64_t, 3> parse_integers3(const std::string& path, std::string_view field, std::string_view value);
// Three numbers separated by whitespace, or by commas when `commas`.
glm::dvec3 parse_reals3(const std::string& path, std::string_view field, std::string_view value, bool commas = false);

}  // namespace vrc
