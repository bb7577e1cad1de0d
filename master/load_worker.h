// The master's loads off its loop: one thread that loads the datasets the
// core asks for (MasterCore::take_loads), in order, and wakes the loop's
// zmq_poll through an inproc socket when one is done. The core goes on
// heartbeating and answering meanwhile.
#pragma once

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "master_core.h"

namespace vrc::master {

class LoadWorker {
 public:
  LoadWorker(zmq::context_t& ctx, VolumeLoader loader);
  ~LoadWorker();
  LoadWorker(const LoadWorker&) = delete;
  LoadWorker& operator=(const LoadWorker&) = delete;

  void start(LoadRequest r);
  // Readable when a load is done: poll it beside the sockets.
  zmq::socket_t& done_signal() { return wake_read_; }
  struct Done {
    std::uint64_t token = 0;
    std::shared_ptr<const BrickedVolume> volume;
    std::string error;
  };
  // Non-blocking: the loads finished since the last call.
  std::vector<Done> take_done();

 private:
  void run();

  VolumeLoader loader_;
  zmq::socket_t wake_read_, wake_write_;
  std::mutex mutex_;
  std::condition_variable more_;
  std::deque<LoadRequest> todo_;
  std::vector<Done> done_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace vrc::master
