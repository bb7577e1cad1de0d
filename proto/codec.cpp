#include "codec.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace vrc::proto {

namespace {

// Far above what any of our messages holds (a JobSetup's block ranges are
// the largest array), and a bound on what decoding a message may allocate.
constexpr std::size_t kMaxElements = std::size_t{1} << 24;
constexpr int kMaxDepth = 32;

template <std::size_t I = 0>
const char* name_of(std::size_t index) {
  if constexpr (I < std::variant_size_v<Message>) {
    static constexpr std::array kNames{
        "Hello",         "Welcome",   "Heartbeat",   "SubmitJob", "JobAccepted",    "JobRejected",
        "FrameDelivery", "JobDone",   "JobFailed",   "JobSetup",  "NewComputation", "FrameEnd",
        "VoxelRequest",  "VoxelData", "HelpOffer",   "HelpReply", "NotifyWork",     "ComputationResult",
        "FrameStats",    "Error",     "Goodbye",     "CancelJob", "StatusRequest",  "StatusReport",
        "JobQueued",     "JobEnded",  "DealReceived"};
    static_assert(kNames.size() == std::variant_size_v<Message>);
    return kNames[index];
  }
  return "?";
}

template <std::size_t I = 0>
bool convert_body(std::size_t type, const msgpack::object& body, std::optional<Message>& out) {
  if constexpr (I < std::variant_size_v<Message>) {
    if (type == I) {
      std::variant_alternative_t<I, Message> m;
      body.convert(m);
      out = std::move(m);
      return true;
    }
    return convert_body<I + 1>(type, body, out);
  }
  return false;
}

// A first pass over the bytes, before msgpack builds objects: msgpack sizes an
// array's objects when it reads the array's header, so a few bytes claiming
// 2^24 elements at each of 32 levels would ask for gigabytes. Every element
// takes at least a byte, so a message cannot hold more elements than bytes.
struct ShapeCheck : msgpack::null_visitor {
  std::size_t budget;  // elements the rest of the message could still hold
  int depth = 0;
  std::string error;
  explicit ShapeCheck(std::size_t bytes) : budget(std::min(bytes, kMaxElements)) {}
  bool claim(std::uint64_t n) {
    if (++depth > kMaxDepth) error = "nested deeper than " + std::to_string(kMaxDepth);
    else if (n > budget)
      error = "an array or map claims " + std::to_string(n) + " elements, more than the message holds";
    else budget -= n;
    return error.empty();
  }
  bool start_array(std::uint32_t n) { return claim(n); }
  bool end_array() { return --depth, true; }
  bool start_map(std::uint32_t n) { return claim(std::uint64_t{n} * 2); }
  bool end_map() { return --depth, true; }
  void parse_error(std::size_t, std::size_t) { error = "malformed message: not msgpack"; }
  void insufficient_bytes(std::size_t, std::size_t) { error = "malformed message: truncated"; }
};

}  // namespace

const char* message_name(const Message& m) { return name_of(m.index()); }

namespace {

template <class Stream>
void pack_message(Stream& out, const Message& m) {
  msgpack::packer<Stream> pk(out);
  pk.pack_array(3);
  pk.pack(kProtocolVersion);
  pk.pack(static_cast<std::uint32_t>(m.index()));
  std::visit([&](const auto& body) { pk.pack(body); }, m);
}

struct CountingStream {
  std::size_t size = 0;
  void write(const char*, std::size_t n) { size += n; }
};

struct FixedStream {
  char* at;
  void write(const char* p, std::size_t n) {
    std::memcpy(at, p, n);
    at += n;
  }
};

}  // namespace

std::size_t encoded_size(const Message& m) {
  CountingStream c;
  pack_message(c, m);
  return c.size;
}

void encode_into(const Message& m, char* out) {
  FixedStream f{out};
  pack_message(f, m);
}

std::string encode(const Message& m) {
  std::string bytes(encoded_size(m), '\0');
  encode_into(m, bytes.data());
  return bytes;
}

Decoded decode(std::string_view bytes, std::size_t max_bytes) {
  if (bytes.size() > max_bytes)
    return {std::nullopt, "message of " + std::to_string(bytes.size()) + " bytes is over the limit"};
  try {
    ShapeCheck shape(bytes.size());
    std::size_t offset = 0;
    if (!msgpack::parse(bytes.data(), bytes.size(), offset, shape))
      return {std::nullopt, shape.error.empty() ? "malformed message" : shape.error};
    if (offset != bytes.size()) return {std::nullopt, "trailing bytes after the message"};
    const msgpack::unpack_limit limit(kMaxElements, kMaxElements, max_bytes, max_bytes, max_bytes, kMaxDepth);
    offset = 0;
    // Strings and binaries are read from `bytes` itself, which outlives the
    // conversion below: a brick or a frame is copied once, into the message.
    const auto in_place = [](msgpack::type::object_type, std::size_t, void*) { return true; };
    msgpack::object_handle oh = msgpack::unpack(bytes.data(), bytes.size(), offset, in_place, nullptr, limit);
    if (offset != bytes.size()) return {std::nullopt, "trailing bytes after the message"};
    const msgpack::object& o = oh.get();
    if (o.type != msgpack::type::ARRAY || o.via.array.size != 3) return {std::nullopt, "not a vrc envelope"};
    const msgpack::object* e = o.via.array.ptr;
    if (e[0].type != msgpack::type::POSITIVE_INTEGER || e[1].type != msgpack::type::POSITIVE_INTEGER)
      return {std::nullopt, "not a vrc envelope"};
    if (e[0].via.u64 != kProtocolVersion)
      return {std::nullopt,
              "protocol version " + std::to_string(e[0].via.u64) + ", expected " + std::to_string(kProtocolVersion)};
    Decoded d;
    if (!convert_body(e[1].via.u64, e[2], d.message))
      return {std::nullopt, "unknown message type " + std::to_string(e[1].via.u64)};
    return d;
  } catch (const std::exception& ex) {
    return {std::nullopt, std::string("malformed message: ") + ex.what()};
  }
}

}  // namespace vrc::proto
