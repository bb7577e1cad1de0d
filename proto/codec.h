// The envelope every message travels in: a msgpack array
// [protocol version, type number, body]. Decoding never throws: a message
// that is malformed in any way comes back as an error string for the log.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "common/limits.h"
#include "messages.h"

namespace vrc::proto {

inline constexpr std::size_t kDefaultMaxMessageBytes = Limits{}.max_message_bytes;

std::string encode(const Message& m);

struct Decoded {
  std::optional<Message> message;
  std::string error;  // set when message is empty
};
Decoded decode(std::string_view bytes, std::size_t max_bytes = kDefaultMaxMessageBytes);

}  // namespace vrc::proto
