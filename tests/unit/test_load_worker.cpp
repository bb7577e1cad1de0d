// The master's load worker: a load runs on its thread while the caller's
// poll goes on, and the poll wakes when it is done.
#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "master/load_worker.h"
#include "tests/support/cluster_helpers.h"

using namespace vrc;

TEST_CASE("a load runs off the caller's loop and wakes its poll when done, in order, errors included") {
  const auto vol = test::shared_phantom(16, 8);
  zmq::context_t ctx;
  master::LoadWorker worker(ctx, [&](const master::DatasetRequest& d) -> std::shared_ptr<const BrickedVolume> {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    if (d.path == "bad") throw std::runtime_error("no such file");
    return vol;
  });
  const auto t0 = std::chrono::steady_clock::now();
  worker.start({1, {"good", "", 8}});
  worker.start({2, {"bad", "", 8}});
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100));  // start() does not wait
  std::vector<master::LoadWorker::Done> done;
  for (int i = 0; i < 50 && done.size() < 2; ++i) {
    zmq::pollitem_t item{worker.done_signal().handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    for (auto& d : worker.take_done()) done.push_back(std::move(d));
  }
  REQUIRE(done.size() == 2);
  CHECK(done[0].token == 1);
  CHECK(done[0].volume == vol);
  CHECK(done[1].token == 2);
  CHECK(done[1].volume == nullptr);
  CHECK(done[1].error == "no such file");
}
