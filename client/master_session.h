// The client's side of one job: a DEALER socket to the master, the SubmitJob,
// then whatever the master says back, one message at a time.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include <zmq.hpp>

#include "proto/messages.h"

namespace vrc::cli {

class MasterSession {
 public:
  explicit MasterSession(const std::string& endpoint);
  const std::string& endpoint() const { return endpoint_; }

  void submit(const proto::SubmitJob& job);
  // Waits at most `wait` for the next message (zmq_poll, no spinning). Returns
  // nullopt when nothing came, or when a signal interrupted the wait.
  std::optional<proto::Message> next(std::chrono::milliseconds wait);

 private:
  std::string endpoint_;
  zmq::context_t ctx_;
  zmq::socket_t sock_;
};

}  // namespace vrc::cli
