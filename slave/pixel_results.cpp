#include "pixel_results.h"

#include <algorithm>
#include <cstring>
#include <span>
#include <stdexcept>

#include "proto/pixel_weights.h"

namespace vrc::slave {

void PixelResults::open(proto::PixelRange r) {
  Span s;
  s.first = r.first;
  s.count = r.count;
  s.colors.resize(std::size_t{r.count} * bpp_);
  s.costs.resize(r.count);
  s.state.resize(r.count, kPending);
  spans_.push_back(std::move(s));
  current_ = &spans_.back();
}

void PixelResults::give_away(proto::PixelRange r) {
  if (r.count == 0) return;
  Span& s = span_of(r.first);
  std::memset(&s.state[r.first - s.first], kSettled, r.count);
}

PixelResults::Span& PixelResults::find_span(std::uint32_t pixel) {
  for (Span& s : spans_)
    if (pixel - s.first < s.count) return s;
  throw std::logic_error("a pixel outside the ranges this slave took finished");
}

void PixelResults::take(proto::ComputationResult& r, std::size_t max_pixels) {
  struct Run {
    Span* span;
    std::uint32_t at, count;
  };
  std::vector<Run> runs;
  std::uint32_t max_cost = 0;
  std::size_t taken = 0;
  for (Span& s : spans_) {
    std::uint8_t* state = s.state.data();
    while (s.settled < s.reach && state[s.settled] == kSettled) ++s.settled;
    for (std::uint32_t p = s.settled; p < s.reach && taken < max_pixels;) {
      const void* hit = std::memchr(state + p, kFinished, s.reach - p);
      if (!hit) break;
      p = static_cast<std::uint32_t>(static_cast<const std::uint8_t*>(hit) - state);
      std::uint32_t q = p;
      while (q < s.reach && state[q] == kFinished && taken + (q - p) < max_pixels) ++q;
      taken += q - p;
      runs.push_back({&s, p, q - p});
      max_cost = std::max(max_cost, *std::max_element(&s.costs[p], &s.costs[p] + (q - p)));
      std::memset(state + p, kSettled, q - p);
      p = q;
    }
    while (s.settled < s.reach && state[s.settled] == kSettled) ++s.settled;
  }
  r.weight_bytes = proto::weight_bytes_for(max_cost);
  r.colors.reserve(taken * bpp_);
  r.weights.reserve(taken * r.weight_bytes);
  for (const Run& run : runs) {
    const std::uint32_t pixel = run.span->first + run.at;
    auto& ranges = r.ranges;
    if (!ranges.empty() && ranges.back().first + ranges.back().count == pixel) ranges.back().count += run.count;
    else ranges.push_back({pixel, run.count});
    const char* colors = &run.span->colors[std::size_t{run.at} * bpp_];
    r.colors.insert(r.colors.end(), colors, colors + std::size_t{run.count} * bpp_);
    proto::append_weights(r.weights, std::span(&run.span->costs[run.at], run.count), r.weight_bytes);
  }
  unsent_ -= taken;
}

}  // namespace vrc::slave
