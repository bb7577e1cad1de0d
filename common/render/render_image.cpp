#include "common/render/render_image.h"

#include <algorithm>
#include <atomic>
#include <cstring>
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
  const RayMarch march = ray_march_for(frame);
  // A pixel the footprint leaves out is a ray that is done at once: its
  // colour and cost are those of any such ray, so they are worked out once.
  // Most are such for the sample CT, whose volume box 64 % of the rays miss.
  const PixelColor left_out = finish_ray(ray, frame);
  const auto width = static_cast<std::uint32_t>(frame.width);
  auto leave_out = [&](std::uint32_t from, std::uint32_t to) {
    std::fill(out + from, out + to, left_out);
    if (cost) std::fill(cost + from, cost + to, kRayBoxCost);
    counters.cost += std::uint64_t{to - from} * kRayBoxCost;
  };
  // A row at a time: the footprint is a span of columns per row.
  for (std::uint32_t i = 0; i < count;) {
    const std::uint32_t pixel = first + i;
    const auto y = static_cast<int>(pixel / width);
    const auto x0 = static_cast<int>(pixel % width);
    const std::uint32_t n = std::min(count - i, width - static_cast<std::uint32_t>(x0));  // this row's pixels
    // The row's pixels [i, i + n) and, among them, those the footprint keeps: [in, in_end).
    const auto clip = [&](int x) { return i + static_cast<std::uint32_t>(std::clamp(x - x0, 0, static_cast<int>(n))); };
    const std::uint32_t in = clip(frame.footprint.first(y)), in_end = std::max(in, clip(frame.footprint.end(y)));
    leave_out(i, in);
    for (std::uint32_t k = in; k < in_end; ++k) {
      begin_kept_ray(ray, frame, first + k, x0 + static_cast<int>(k - i), y);  // may_see(): begin_ray() would ask again
      BrickId missing = kNoBrick;
      if (!ray.done && march(ray, frame, bricks, UINT32_MAX, &missing, used) == RayStatus::NeedBrick)
        throw std::logic_error("render_pixels: brick " + std::to_string(missing) + " is not held");
      out[k] = finish_ray(ray, frame);
      if (cost) cost[k] = ray.cost;
      counters.add(ray);
    }
    leave_out(in_end, i + n);
    i += n;
  }
  return counters;
}

int default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

void for_pixel_chunks(std::uint32_t n, int threads, const std::function<void(std::uint32_t, std::uint32_t)>& work) {
  if (threads <= 0) threads = default_threads();
  constexpr std::uint32_t kChunk = 256;
  std::atomic<std::uint32_t> next{0};
  std::mutex mu;
  std::exception_ptr failure;
  auto loop = [&] {
    try {
      for (std::uint32_t start; (start = next.fetch_add(kChunk)) < n;) work(start, std::min(kChunk, n - start));
    } catch (...) {
      std::lock_guard lock(mu);
      failure = std::current_exception();
    }
  };
  std::vector<std::jthread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(loop);
  loop();
  pool.clear();
  if (failure) std::rethrow_exception(failure);
}

Image frame_image(const FrameSetup& frame) {
  Image img;
  img.width = frame.width;
  img.height = frame.height;
  img.pixels.resize(frame.pixel_count());
  img.cost.resize(frame.pixel_count());
  return img;
}

Image render_image(const FrameSetup& frame, const BrickSet& bricks, int threads, RenderCounters* counters) {
  Image img = frame_image(frame);
  const std::uint32_t n = frame.pixel_count();
  // Each pixel is a pure function of its index, so the split never shows in the image.
  std::mutex mu;
  RenderCounters total;
  // Which bricks the rays read, merged from the chunks: the bricks the frame never needed.
  std::vector<std::uint8_t> read(bricks.capacity(), 0);
  for_pixel_chunks(n, threads, [&](std::uint32_t start, std::uint32_t len) {
    std::vector<std::uint8_t> used(bricks.capacity(), 0);
    const RenderCounters c =
        render_pixels(frame, bricks, start, len, img.pixels.data() + start, img.cost.data() + start, &used);
    std::lock_guard lock(mu);
    total += c;
    // Eight flags to a word: at -O2 a byte loop here was half a per cent of a frame's instructions.
    std::size_t b = 0;
    for (; b + 8 <= used.size(); b += 8) {
      std::uint64_t r, u;
      std::memcpy(&r, read.data() + b, 8);
      std::memcpy(&u, used.data() + b, 8);
      r |= u;
      std::memcpy(read.data() + b, &r, 8);
    }
    for (; b < used.size(); ++b) read[b] |= used[b];
  });
  total.bricks_read = static_cast<std::uint32_t>(std::count(read.begin(), read.end(), 1));
  if (counters) *counters = total;
  return img;
}

}  // namespace vrc
