// Why a message (or part of one) was refused: named, so that the logs, the
// statistics and the hostile-input tests say which check caught it, not only
// that one did (h11's LocalProtocolError, quinn's TransportError codes).
#pragma once

#include <array>
#include <cstdint>

namespace vrc::proto {

enum class Refusal : std::uint8_t {
  Invalid,         // a field out of range, a malformed result, a message this role never takes
  WrongLink,       // a neighbour's message on the master's link, or the other way round
  UnknownSender,   // its connection is none the receiver knows (no Hello, no slave of the frame)
  ForgedSender,    // the sender the body names is not the one its connection is
  WrongRole,       // with CURVE: the key is not listed for what the message does (a client saying Hello)
  NotResponsible,  // pixels of the current assignment that are not the sender's to compute
  UnknownPeer,     // a request naming a slave that is not in the frame (lost, or never there)
  kCount
};

inline constexpr std::array<const char*, static_cast<std::size_t>(Refusal::kCount)> kRefusalNames{
    "invalid", "wrong_link", "unknown_sender", "forged_sender", "wrong_role", "not_responsible", "unknown_peer"};

inline const char* refusal_name(Refusal r) { return kRefusalNames[static_cast<std::size_t>(r)]; }

}  // namespace vrc::proto
