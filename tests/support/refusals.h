// A core's rejections by reason, for the hostile-input tests to assert which
// check refused a message, not only that one did.
#pragma once

#include <string>

#include "proto/refusal.h"

namespace vrc::test {

// "name count" for each reason with a count, in the enum's order, joined by ", ".
template <class Core>
std::string refusals(const Core& core) {
  std::string out;
  for (std::size_t i = 0; i < static_cast<std::size_t>(proto::Refusal::kCount); ++i)
    if (const auto n = core.rejected(static_cast<proto::Refusal>(i)))
      out += (out.empty() ? "" : ", ") + std::string(proto::kRefusalNames[i]) + " " + std::to_string(n);
  return out;
}

}  // namespace vrc::test
