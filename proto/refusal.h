// Why a message (or part of one) was refused: named, so that the logs, the
// statistics and the hostile-input tests say which check caught it, not only
// that one did (h11's LocalProtocolError, quinn's TransportError codes).
#pragma once

#include <array>
#include <cstdint>

namespace vrc::proto {

enum class Refusal : std::uint8_t {
  Invalid,         // a field out of range: a Hello's name, a Welcome's heartbeat, a slave's statistics
  WrongLink,       // a neighbour's message on the master's link, or the other way round
  UnknownSender,   // its connection is none the receiver knows (no Hello, no slave of the frame)
  ForgedSender,    // the sender the body names is not the one its connection is
  WrongRole,       // with CURVE: the key is not listed for what the message does (a client saying Hello)
  NotResponsible,  // pixels of the current assignment that are not the sender's to compute
  UnknownPeer,     // a request naming a slave that is not in the frame (lost, or never there)
  Unexpected,      // a message this role never takes, or one that answers nothing asked
  Undecodable,     // bytes that are no message of the protocol (transport.cpp)
  BadJob,          // a job, its setup or one of its frames that fails its checks
  UnknownJob,      // a message of a job the receiver does not have, or outside any
  StaleFrame,      // a frame older than the one under way
  NotIssued,       // a result under an assignment the master has not sent yet
  BadPixels,       // a result or a help reply whose pixels, colours or weights do not fit
  BadBrick,        // a brick, or a request for one, that is not of the dataset
  Unsolicited,     // a brick from a neighbour that nobody asked for
  NameInUse,       // a Hello under the name of another connection's live slave
  TooMany,         // a Hello past the most slaves a frame can have
  kCount
};

inline constexpr std::array<const char*, static_cast<std::size_t>(Refusal::kCount)> kRefusalNames{
    "invalid",      "wrong_link", "unknown_sender", "forged_sender", "wrong_role",  "not_responsible",
    "unknown_peer", "unexpected", "undecodable",    "bad_job",       "unknown_job", "stale_frame",
    "not_issued",   "bad_pixels", "bad_brick",      "unsolicited",   "name_in_use", "too_many"};

inline const char* refusal_name(Refusal r) { return kRefusalNames[static_cast<std::size_t>(r)]; }

}  // namespace vrc::proto
