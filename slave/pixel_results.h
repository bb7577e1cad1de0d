// A frame's finished pixels on a slave, kept by pixel until they go to the
// master. Rays finish nearly in the order their pixels were taken, so each
// pixel's colour (already in the job's pixel format) and weight are written
// where they will be sent from: a batch is the runs of finished pixels,
// copied out, with no sort and no gather.
#pragma once

#include <cstdint>
#include <vector>

#include "common/render/pixel_format.h"
#include "proto/messages.h"

namespace vrc::slave {

class PixelResults {
 public:
  explicit PixelResults(PixelFormat format) : format_(format), bpp_(bytes_per_pixel(format)) {}

  // Pixels that may finish here from now on: the frame's own range, or help
  // taken on. Help may hand back pixels this slave gave away: the newest
  // range is the one pixels finish in.
  void open(proto::PixelRange r);
  // Pixels of an open range that will not finish here: given away as help.
  void give_away(proto::PixelRange r);
  // A pixel of an open range finished (once).
  void put(std::uint32_t pixel, const PixelColor& color, std::uint32_t cost) {
    Span& s = span_of(pixel);
    const std::uint32_t i = pixel - s.first;
    encode_pixel(format_, color, &s.colors[i * bpp_]);
    s.costs[i] = cost;
    s.state[i] = kFinished;
    if (i >= s.reach) s.reach = i + 1;
    ++unsent_;
  }
  std::size_t unsent() const { return unsent_; }
  // Moves finished pixels not yet sent, at most `max_pixels` of them, into
  // r's (empty) ranges, colours and weights (16 bits when they fit): the runs
  // of each range in pixel order.
  void take(proto::ComputationResult& r, std::size_t max_pixels);

 private:
  enum : std::uint8_t { kPending = 0, kFinished = 1, kSettled = 2 };  // settled: sent or given away
  struct Span {
    std::uint32_t first = 0, count = 0;
    std::uint32_t settled = 0;  // pixels first .. first + settled - 1 are settled
    std::uint32_t reach = 0;    // none at first + reach or beyond has finished
    std::vector<char> colors;
    std::vector<std::uint32_t> costs;
    std::vector<std::uint8_t> state;
  };
  Span& span_of(std::uint32_t pixel) {
    // Nearly always the range being computed: the last one opened.
    if (pixel - current_->first < current_->count) return *current_;
    return find_span(pixel);
  }
  Span& find_span(std::uint32_t pixel);

  PixelFormat format_;
  std::size_t bpp_;
  std::vector<Span> spans_;  // in the order opened
  Span* current_ = nullptr;
  std::size_t unsent_ = 0;
};

}  // namespace vrc::slave
