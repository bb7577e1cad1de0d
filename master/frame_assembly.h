// One frame being put together from the slaves' results, and the ledger of
// who is responsible for each of its pixels (DESIGN.md, invariant 5): a pixel
// is taken only from the slave responsible for it (or the one that was before
// a re-issue, as a backup: the first valid result wins), and only once. The
// master keeps the weights, for the next frame's split; the colours go on to
// the client in the results themselves (only_taken), which it assembles.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/render/pixel_format.h"
#include "proto/messages.h"

namespace vrc::master {

class FrameAssembly {
 public:
  // Positions in the frame's order; a frame holds fewer slaves than this.
  static constexpr std::uint16_t kNobody = 0xffff;
  static_assert(proto::kMaxFrameSlaves < kNobody, "a position must fit the per-pixel owner");

  FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format);
  // The same frame size and format again, nothing held, no one responsible:
  // an assembly whose frame has gone out serves the next but one, without
  // allocating (at 2048x2048 a new one cost the master some 40 ms a frame).
  void restart();

  // The slave at `position` becomes responsible for the pixels of `range` not
  // yet held; the one responsible before stays its backup.
  void assign(proto::PixelRange range, std::uint32_t position);
  // The slave at `from` hands `range` to its helper at `to`. Every pixel of it
  // not yet held must be `from`'s; otherwise nothing changes and it is false.
  bool hand_over(proto::PixelRange range, std::uint32_t from, std::uint32_t to);
  // The slave at `position` is trusted with no pixel any more (lost, dropped):
  // its pixels fall to their backups, or to nobody until they are re-issued.
  void distrust(std::uint32_t position);

  struct Taken {
    std::string error;  // a malformed result, taken not at all
    std::uint32_t taken = 0;
    // The pixels taken, in the result's order; `at`: the first one's index among the result's pixels.
    struct Run {
      proto::PixelRange pixels;
      std::uint32_t at = 0;
    };
    std::vector<Run> runs;
    std::uint32_t held_already = 0;     // a backup's or a re-issue's second copy
    std::uint32_t not_responsible = 0;  // pixels that were not the sender's
  };
  Taken add(const proto::ComputationResult& r, std::uint32_t position);
  // The pixels of plain (not deflated) `r` that `t` says were taken: what the
  // client gets of a result that was only partly taken.
  proto::ComputationResult only_taken(const proto::ComputationResult& r, const Taken& t) const;

  bool complete() const { return received_ == pixels_; }
  std::uint32_t received() const { return received_; }
  std::uint32_t computed_by(std::uint32_t position) const { return at(computed_, position); }
  // Pixels not yet held that the slave at `position` is responsible for.
  std::uint32_t outstanding(std::uint32_t position) const { return at(outstanding_, position); }
  // The smallest range holding every pixel not yet received (count 0 when complete).
  proto::PixelRange missing_span() const;

  const std::vector<std::uint32_t>& weights() const { return weights_; }
  // Who computed which pixels: in pixel order, neighbouring runs of one
  // slave joined. Whole (covering the image) once complete.
  std::vector<proto::OwnerRun> owner_runs() const;

 private:
  // Who answers for a stretch of pixels, and whether they are in. The frame is
  // a handful of such stretches (one a slave, split by hand-overs and by the
  // results taken), not a record a pixel: at 2048 x 2048 the per-pixel arrays
  // cost the master 3.1 ms a frame to assign and most of its 4.5 ms to take
  // results in, passes over 20 MB (bench/README, "Brick requests").
  struct Stretch {
    std::uint16_t owner = kNobody;   // the position responsible, or kNobody
    std::uint16_t backup = kNobody;  // the position responsible before a re-issue
    bool held = false;               // taken
    bool operator==(const Stretch&) const = default;
  };
  using Stretches = std::map<std::uint32_t, Stretch>;  // by first pixel, covering the image

  static std::uint32_t at(const std::vector<std::uint32_t>& v, std::uint32_t i) { return i < v.size() ? v[i] : 0; }
  std::uint32_t& count_of(std::vector<std::uint32_t>& v, std::uint32_t i);
  // A stretch begins at p (p < pixels_; else end()), split off the one holding it.
  Stretches::iterator split_at(std::uint32_t p);
  std::uint32_t end_of(Stretches::const_iterator it) const {
    const auto next = std::next(it);
    return next == stretches_.end() ? pixels_ : next->first;
  }
  // Joins equal neighbours among the stretches that begin within [first, last].
  void join(std::uint32_t first, std::uint32_t last);

  std::size_t bpp_;
  std::uint32_t pixels_;
  std::vector<std::uint32_t> weights_;
  Stretches stretches_;
  std::vector<proto::OwnerRun> runs_;  // as taken: disjoint, in no order
  std::uint32_t received_ = 0;
  std::vector<std::uint32_t> computed_;     // pixels taken, by position
  std::vector<std::uint32_t> outstanding_;  // pixels owned and not held, by position
};

}  // namespace vrc::master
