#include "render_image.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace vrc {

void RenderCounters::add(const RayState& r) {
  samples += r.samples;
  samples_skipped += r.samples_skipped;
  samples_terminated += r.samples_terminated;
  blocks_skipped += r.blocks_skipped;
  cost += r.cost;
}

RenderCounters& RenderCounters::operator+=(const RenderCounters& o) {
  samples += o.samples;
  samples_skipped += o.samples_skipped;
  samples_terminated += o.samples_terminated;
  blocks_skipped += o.blocks_skipped;
  cost += o.cost;
  return *this;
}

RenderCounters render_pixels(const FrameSetup& frame, const BrickSet& bricks, std::uint32_t first, std::uint32_t count,
                             PixelColor* out, std::uint32_t* cost, std::vector<std::uint8_t>* used) {
  RenderCounters counters;
  RayState ray;
  for (std::uint32_t i = 0; i < count; ++i) {
    begin_ray(ray, frame, first + i);
    BrickId missing = kNoBrick;
    if (advance_ray(ray, frame, bricks, UINT32_MAX, &missing, used) == RayStatus::NeedBrick)
      throw std::logic_error("render_pixels: brick " + std::to_string(missing) + " is not held");
    out[i] = finish_ray(ray, frame);
    if (cost) cost[i] = ray.cost;
    counters.add(ray);
  }
  return counters;
}

int default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

Image render_image(const FrameSetup& frame, const BrickSet& bricks, int threads, RenderCounters* counters) {
  Image img;
  img.width = frame.width;
  img.height = frame.height;
  const std::uint32_t n = frame.pixel_count();
  img.pixels.resize(n);
  img.cost.resize(n);
  if (threads <= 0) threads = default_threads();

  // Threads take chunks of pixels from a shared counter; each pixel is a pure
  // function of its index, so the split never shows in the image.
  constexpr std::uint32_t kChunk = 256;
  std::atomic<std::uint32_t> next{0};
  std::mutex mu;
  RenderCounters total;
  std::exception_ptr failure;
  // Which bricks the rays read, per thread, then merged: the bricks the frame never needed.
  std::vector<std::uint8_t> read(bricks.capacity(), 0);
  auto work = [&] {
    RenderCounters mine;
    std::vector<std::uint8_t> used(bricks.capacity(), 0);
    try {
      for (std::uint32_t start; (start = next.fetch_add(kChunk)) < n;) {
        const std::uint32_t len = std::min(kChunk, n - start);
        mine += render_pixels(frame, bricks, start, len, img.pixels.data() + start, img.cost.data() + start, &used);
      }
    } catch (...) {
      std::lock_guard lock(mu);
      failure = std::current_exception();
    }
    std::lock_guard lock(mu);
    total += mine;
    for (std::size_t b = 0; b < used.size(); ++b) read[b] |= used[b];
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  pool.clear();
  if (failure) std::rethrow_exception(failure);
  total.bricks_read = static_cast<std::uint32_t>(std::count(read.begin(), read.end(), 1));
  if (counters) *counters = total;
  return img;
}

}  // namespace vrc
