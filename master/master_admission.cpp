// Who may send the master what (DESIGN.md, invariant 5): a message's own
// sender field against its connection, and with CURVE the role the
// connection's key is listed in.
#include <fmt/format.h>

#include "master_core.h"

namespace vrc::master {

using namespace vrc::proto;

namespace {
// The sender a slave's message names in its body, if it names one.
std::optional<SlaveId> claimed_sender(const Message& msg) {
  if (const auto* m = std::get_if<ComputationResult>(&msg)) return m->from;
  if (const auto* m = std::get_if<FrameStats>(&msg)) return m->from;
  if (const auto* m = std::get_if<VoxelRequest>(&msg)) return m->from;
  if (const auto* m = std::get_if<HelpReply>(&msg)) return m->from;
  if (const auto* m = std::get_if<DealReceived>(&msg)) return m->from;
  return std::nullopt;
}
bool from_slaves(const Message& m) {
  return claimed_sender(m) || std::holds_alternative<ErrorMsg>(m) || std::holds_alternative<Goodbye>(m);
}
bool from_clients(const Message& m) {
  return std::holds_alternative<SubmitJob>(m) || std::holds_alternative<CancelJob>(m);
}
}  // namespace

bool MasterCore::admit(double now, const std::string& peer, const Message& msg, const std::string& key) {
  const SlaveInfo* s = slave_by_peer(peer);
  const char* what = message_name(msg);
  const auto refuse = [&](Refusal why, const std::string& text) {
    rejects_.reject(now, fmt::format("{} {}", what, text), why);
    return false;
  };
  if (opts_.authenticated) {
    // The config's key lists give the roles: a key listed as a client's is
    // never a slave, and a slave's key speaks only for its own name.
    if (const auto* h = std::get_if<Hello>(&msg); h && key != "slave " + h->name)
      return refuse(Refusal::WrongRole, fmt::format("as slave '{}' from the key of '{}'", h->name, key));
    if (s && key != "slave " + s->name)
      return refuse(Refusal::WrongRole, fmt::format("on slave {}'s connection from the key of '{}'", s->name, key));
    if (from_clients(msg) && !key.starts_with("client "))
      return refuse(Refusal::WrongRole, fmt::format("from the key of '{}', which is not a client's", key));
  }
  if (from_clients(msg) && s) return refuse(Refusal::WrongRole, "from the connection of slave " + s->name);
  if (from_slaves(msg) && !s) return refuse(Refusal::UnknownSender, "from a connection that said no Hello");
  if (const auto claimed = claimed_sender(msg); claimed && *claimed != s->id)
    return refuse(Refusal::ForgedSender, fmt::format("claiming to be from slave {}, on the connection of slave {} ({})",
                                                     *claimed, s->name, s->id));
  return true;
}

}  // namespace vrc::master
