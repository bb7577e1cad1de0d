#include "net/curve_security.h"

namespace vrc::net {

namespace {

constexpr const char* kZapDomain = "vrc";

CurveKeyPair own_key_pair(const std::string& file, const std::string& listed, const std::string& who,
                          const std::string& config_key) {
  if (file.empty()) throw KeyError(who + " has no key file: set " + config_key + " in the config or give --key-file");
  CurveKeyPair pair = read_key_pair_file(file);
  if (pair.public_key != listed)
    throw KeyError(file + " holds the key pair of " + pair.public_key + ", but the config lists " + listed + " for " +
                   who);
  return pair;
}

}  // namespace

DaemonSecurity DaemonSecurity::for_master(zmq::context_t& ctx, const ClusterConfig& cfg, const std::string& key_file) {
  if (!cfg.curve.on) return DaemonSecurity(cfg, std::nullopt);
  require_curve_support();
  DaemonSecurity s(cfg, own_key_pair(key_file.empty() ? cfg.curve.master_key_file : key_file,
                                     cfg.curve.master_public_key, "the master", "master.key_file"));
  AllowedKeys allowed;
  for (const SlaveEntry& e : cfg.slaves) allowed.add(e.public_key, "slave " + e.name);
  for (const NamedKey& k : cfg.curve.clients) allowed.add(k.public_key, "client " + k.name);
  s.admitted_ = allowed.size();
  s.zap_ = std::make_unique<ZapHandler>(ctx, std::move(allowed), "master");
  return s;
}

DaemonSecurity DaemonSecurity::for_slave(zmq::context_t& ctx, const ClusterConfig& cfg, const std::string& name,
                                         const std::string& key_file) {
  if (!cfg.curve.on) return DaemonSecurity(cfg, std::nullopt);
  require_curve_support();
  const SlaveEntry* self = cfg.slave(name);
  if (!self)
    throw KeyError("security.curve is on, so slave '" + name + "' must be listed in the config with its public_key");
  DaemonSecurity s(cfg, own_key_pair(key_file.empty() ? self->key_file : key_file, self->public_key,
                                     "slave '" + name + "'", "its key_file"));
  decode_key(cfg.curve.master_public_key, "master.public_key");
  AllowedKeys allowed;
  for (const SlaveEntry& e : cfg.slaves) allowed.add(e.public_key, "slave " + e.name);
  s.admitted_ = allowed.size();
  s.zap_ = std::make_unique<ZapHandler>(ctx, std::move(allowed), "slave " + name);
  return s;
}

void DaemonSecurity::serve(zmq::socket_t& router) const {
  if (!on()) return;
  router.set(zmq::sockopt::curve_server, true);
  router.set(zmq::sockopt::curve_secretkey, decode_key(own_->secret_key, "secret_key"));
  router.set(zmq::sockopt::zap_domain, kZapDomain);
}

void make_curve_client(zmq::socket_t& dealer, const CurveKeyPair& own, const std::string& server_key) {
  dealer.set(zmq::sockopt::curve_serverkey, decode_key(server_key, "the server's public key"));
  dealer.set(zmq::sockopt::curve_publickey, decode_key(own.public_key, "public_key"));
  dealer.set(zmq::sockopt::curve_secretkey, decode_key(own.secret_key, "secret_key"));
}

void DaemonSecurity::connect_to_master(zmq::socket_t& dealer) const {
  if (on()) make_curve_client(dealer, *own_, cfg_.curve.master_public_key);
}

bool DaemonSecurity::connect_to_slave(zmq::socket_t& dealer, const std::string& endpoint) const {
  if (!on()) return true;
  for (const SlaveEntry& e : cfg_.slaves)
    if (e.endpoint == endpoint) {
      make_curve_client(dealer, *own_, e.public_key);
      return true;
    }
  return false;
}

std::string DaemonSecurity::describe() const {
  if (!on())
    return "CURVE is off: connections are neither authenticated nor encrypted, so keep the cluster on a private "
           "network";
  return "CURVE is on: encrypted, admitting only the " + std::to_string(admitted_) + " public keys the config lists";
}

}  // namespace vrc::net
