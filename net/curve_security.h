// CurveZMQ for one daemon, as the cluster config says (security.curve): its
// key pair, the ZAP handler that admits only the listed public keys, and the
// socket options. With CURVE off every call is a no-op and sockets stay plain.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "common/config/cluster_config.h"
#include "net/curve_keys.h"
#include "net/zap_handler.h"

namespace vrc::net {

// Before connect: `dealer` speaks CURVE as `own` to the server with this public key.
void make_curve_client(zmq::socket_t& dealer, const CurveKeyPair& own, const std::string& server_key);

class DaemonSecurity {
 public:
  // The master admits the listed slaves and clients. `key_file` (from
  // --key-file) replaces the config's. Throws KeyError: a missing or bad key
  // file, a key pair that is not the one the config lists, a bad listed key,
  // or a libzmq without CURVE.
  static DaemonSecurity for_master(zmq::context_t& ctx, const ClusterConfig& cfg, const std::string& key_file);
  // A slave admits the listed slaves (its neighbours) and must be listed itself.
  static DaemonSecurity for_slave(zmq::context_t& ctx, const ClusterConfig& cfg, const std::string& name,
                                  const std::string& key_file);

  bool on() const { return own_.has_value(); }
  // Before bind: the socket speaks CURVE as a server and asks the ZAP handler.
  void serve(zmq::socket_t& router) const;
  // Before connect: the socket speaks CURVE to the master.
  void connect_to_master(zmq::socket_t& dealer) const;
  // Before connect: to the slave listed with this endpoint. False if none is
  // listed (with CURVE on, an unlisted peer cannot be authenticated).
  bool connect_to_slave(zmq::socket_t& dealer, const std::string& endpoint) const;
  // One line for the start-up log: what protects the sockets.
  std::string describe() const;

 private:
  DaemonSecurity(const ClusterConfig& cfg, std::optional<CurveKeyPair> own) : cfg_(cfg), own_(std::move(own)) {}

  ClusterConfig cfg_;
  std::optional<CurveKeyPair> own_;
  std::size_t admitted_ = 0;
  std::unique_ptr<ZapHandler> zap_;
};

}  // namespace vrc::net
