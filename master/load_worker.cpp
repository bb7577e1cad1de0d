#include "load_worker.h"

#include <fmt/format.h>

namespace vrc::master {

LoadWorker::LoadWorker(zmq::context_t& ctx, VolumeLoader loader)
    : loader_(std::move(loader)), wake_read_(ctx, zmq::socket_type::pair), wake_write_(ctx, zmq::socket_type::pair) {
  const std::string address = fmt::format("inproc://vrc-load-worker-{}", static_cast<const void*>(this));
  wake_read_.bind(address);
  wake_write_.connect(address);
  thread_ = std::thread([this] { run(); });
}

LoadWorker::~LoadWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  more_.notify_one();
  thread_.join();
}

void LoadWorker::start(LoadRequest r) {
  {
    std::lock_guard lock(mutex_);
    todo_.push_back(std::move(r));
  }
  more_.notify_one();
}

std::vector<LoadWorker::Done> LoadWorker::take_done() {
  zmq::message_t m;
  while (wake_read_.recv(m, zmq::recv_flags::dontwait)) {
  }
  std::lock_guard lock(mutex_);
  return std::exchange(done_, {});
}

void LoadWorker::run() {
  for (;;) {
    LoadRequest r;
    {
      std::unique_lock lock(mutex_);
      more_.wait(lock, [&] { return stop_ || !todo_.empty(); });
      if (stop_) return;
      r = std::move(todo_.front());
      todo_.pop_front();
    }
    Done d{r.token, nullptr, {}};
    try {
      d.volume = loader_(r.dataset);
    } catch (const std::exception& e) {
      d.error = e.what();
    }
    {
      std::lock_guard lock(mutex_);
      done_.push_back(std::move(d));
    }
    // The socket is this thread's alone to write; the loop only reads its end.
    wake_write_.send(zmq::str_buffer("done"), zmq::send_flags::dontwait);
  }
}

}  // namespace vrc::master
