// The envelope every message travels in: a msgpack array
// [protocol version, type number, body]. Decoding never throws: a message
// that is malformed in any way comes back as an error string for the log.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "common/config/limits.h"
#include "messages.h"

namespace vrc::proto {

inline constexpr std::size_t kDefaultMaxMessageBytes = Limits{}.max_message_bytes;

std::string encode(const Message& m);
// The same bytes, written straight into a buffer of encoded_size(m) bytes:
// a frame of megabytes is packed once, with no growing buffer and no copy.
std::size_t encoded_size(const Message& m);
void encode_into(const Message& m, char* out);

struct Decoded {
  std::optional<Message> message;
  std::string error;  // set when message is empty
};
Decoded decode(std::string_view bytes, std::size_t max_bytes = kDefaultMaxMessageBytes);

}  // namespace vrc::proto
