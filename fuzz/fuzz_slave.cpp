// libFuzzer target: a slave's state machine fed a sequence of messages on
// its two links (frames.h: the low bit of `who` picks the neighbour link, the
// bits above name the neighbour's connection, s1, s2, ...),
// running its ray processes between them. Seeds are what slave s0 received
// in real runs (make_seeds). Whatever arrives, nothing may crash.
#include "frames.h"
#include "proto/codec.h"
#include "quiet_log.h"
#include "slave/slave_core.h"

using namespace vrc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_log();
  slave::SlaveOptions o;
  o.name = "s0";
  o.endpoint = "tcp://s0:1";
  o.max_image_pixels = 64 * 64;  // keeps each run fast; the checks are the same
  slave::SlaveCore core(o);
  core.start(0);
  double now = 0;
  for (const fuzz::Frame& f : fuzz::split_frames(data, size)) {
    now += f.dt_s;
    proto::Decoded d = proto::decode(f.bytes);
    if (!d.message) continue;
    if (f.who & 1)
      core.handle(now, std::move(*d.message), slave::Link::Neighbour, {"s" + std::to_string(f.who >> 1), ""});
    else core.handle(now, std::move(*d.message), slave::Link::Master);
    for (int round = 0; round < 16 && core.runnable(); ++round) core.run_round(now);
    core.tick(now);
    core.take_outbox();
  }
  return 0;
}
