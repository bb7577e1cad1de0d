// libFuzzer target: the master's state machine fed a sequence of messages
// from a client, two slaves and a stranger, with time passing between them
// (frames.h). Seeds are real runs (make_seeds), so mutations land in live
// jobs and frames. Whatever arrives, handle() and tick() must not crash.
#include <map>

#include "common/volume/synthetic_volumes.h"
#include "frames.h"
#include "master/master_core.h"
#include "proto/codec.h"
#include "quiet_log.h"

using namespace vrc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_log();
  static const char* const kPeers[] = {"client", "s0", "s1", "stranger"};
  master::MasterOptions o;
  o.slave_order = {"s0", "s1"};
  o.limits.max_image_pixels = 64 * 64;  // keeps each run fast; the checks are the same
  master::MasterCore core(o, [](const master::DatasetRequest& d) {
    static std::map<int, std::shared_ptr<const BrickedVolume>> bricked;
    if (d.path != "phantom") throw std::runtime_error("no such volume");
    auto& v = bricked[d.brick_size];
    if (!v) v = std::make_shared<const BrickedVolume>(make_bricks(shepp_logan_volume(16), d.brick_size));
    return v;
  });
  double now = 0;
  for (const fuzz::Frame& f : fuzz::split_frames(data, size)) {
    now += f.dt_s;
    proto::Decoded d = proto::decode(f.bytes);
    if (d.message) core.handle(now, kPeers[f.who % 4], std::move(*d.message));
    core.tick(now);
    core.take_outbox();
  }
  return 0;
}
