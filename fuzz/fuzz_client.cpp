// libFuzzer target: the orbit client's core fed what a master might send it:
// acceptances, queue reports, the results it relays and the frames' ends
// (frames.h; `who` is not read), with the clock moving between them. Seeds
// are what the client received in a real run (make_seeds). Whatever arrives,
// nothing may crash, and no frame is handed out that is not whole.
#include <cstdio>
#include <cstdlib>

#include "client/orbit_client.h"
#include "client_job.h"
#include "frames.h"
#include "proto/codec.h"
#include "quiet_log.h"

using namespace vrc;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_log();
  const proto::SubmitJob job = fuzz::client_seed_job();
  cli::OrbitClient client(job, {});
  client.start(0);
  double now = 0;
  for (const fuzz::Frame& f : fuzz::split_frames(data, size)) {
    now += f.dt_s;
    proto::Decoded d = proto::decode(f.bytes);
    if (d.message) client.handle(now, std::move(*d.message));
    client.tick(now);
    client.take_outbox();
    for (const auto& e : client.take_events())
      if (const auto* frame = std::get_if<cli::OrbitClient::Frame>(&e)) {
        const std::size_t pixels = std::size_t{job.width} * job.height;
        if (frame->frame.colors.size() != pixels * 16 || frame->frame.weights.size() != pixels) {
          std::fprintf(stderr, "fuzz_client: frame %u handed out with %zu colour bytes, %zu weights\n",
                       frame->frame.frame, frame->frame.colors.size(), frame->frame.weights.size());
          std::abort();
        }
      }
  }
  return 0;
}
