// Text put into HTML or SVG markup: the characters that would start markup
// or end an attribute, as entities.
#pragma once

#include <string>

namespace vrc::cli {

inline std::string markup_escaped(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace vrc::cli
