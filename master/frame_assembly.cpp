#include "frame_assembly.h"

#include <algorithm>
#include <span>

#include "proto/pixel_packing.h"
#include "proto/pixel_weights.h"

namespace vrc::master {

FrameAssembly::FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format)
    : bpp_(bytes_per_pixel(format)), pixels_(width * height), weights_(pixels_), stretches_{{0, Stretch{}}} {}

void FrameAssembly::restart() {
  // Every weight is written before the frame is complete.
  stretches_ = {{0, Stretch{}}};
  runs_.clear();
  received_ = 0;
  computed_.clear();
  outstanding_.clear();
}

std::uint32_t& FrameAssembly::count_of(std::vector<std::uint32_t>& v, std::uint32_t i) {
  if (i >= v.size()) v.resize(i + 1, 0);
  return v[i];
}

FrameAssembly::Stretches::iterator FrameAssembly::split_at(std::uint32_t p) {
  if (p >= pixels_) return stretches_.end();
  auto it = std::prev(stretches_.upper_bound(p));
  return it->first == p ? it : stretches_.emplace_hint(std::next(it), p, it->second);
}

void FrameAssembly::join(std::uint32_t first, std::uint32_t last) {
  auto it = stretches_.lower_bound(first);
  if (it != stretches_.begin()) --it;
  for (auto next = std::next(it); next != stretches_.end() && next->first <= last; next = std::next(it)) {
    if (next->second == it->second) stretches_.erase(next);
    else it = next;
  }
}

void FrameAssembly::assign(proto::PixelRange range, std::uint32_t position) {
  const std::uint32_t end = std::min<std::uint64_t>(std::uint64_t{range.first} + range.count, pixels_);
  count_of(outstanding_, position);
  if (range.first >= end) return;
  const auto stop = split_at(end);
  for (auto it = split_at(range.first); it != stop; ++it) {
    Stretch& s = it->second;
    if (s.held || s.owner == position) continue;
    const std::uint32_t n = end_of(it) - it->first;
    if (s.owner != kNobody) {
      outstanding_[s.owner] -= n;
      s.backup = s.owner;
    }
    s.owner = static_cast<std::uint16_t>(position);
    outstanding_[position] += n;
  }
  join(range.first, end);
}

bool FrameAssembly::hand_over(proto::PixelRange range, std::uint32_t from, std::uint32_t to) {
  if (std::uint64_t{range.first} + range.count > pixels_ || from == to) return false;
  const std::uint32_t end = range.first + range.count;
  std::uint32_t moved = 0;
  if (range.count > 0) {
    const auto stop = split_at(end);
    const auto start = split_at(range.first);
    const bool givers =
        std::all_of(start, stop, [&](const auto& e) { return e.second.held || e.second.owner == from; });
    if (givers)
      for (auto it = start; it != stop; ++it)
        if (!it->second.held) {
          it->second.owner = static_cast<std::uint16_t>(to);
          moved += end_of(it) - it->first;
        }
    join(range.first, end);
    if (!givers) return false;
  }
  count_of(outstanding_, from) -= moved;
  count_of(outstanding_, to) += moved;
  return true;
}

void FrameAssembly::distrust(std::uint32_t position) {
  for (auto it = stretches_.begin(); it != stretches_.end(); ++it) {
    Stretch& s = it->second;
    if (s.backup == position) s.backup = kNobody;
    if (s.owner != position || s.held) continue;
    const std::uint32_t n = end_of(it) - it->first;
    outstanding_[position] -= n;
    s.owner = std::exchange(s.backup, kNobody);
    if (s.owner != kNobody) outstanding_[s.owner] += n;
  }
  join(0, pixels_);
}

FrameAssembly::Taken FrameAssembly::add(const proto::ComputationResult& r, std::uint32_t position) {
  Taken t;
  std::uint64_t total = 0;
  for (const auto& range : r.ranges) {
    if (std::uint64_t{range.first} + range.count > pixels_) return {"pixel range outside the image"};
    total += range.count;
  }
  if (!proto::valid_weight_bytes(r.weight_bytes)) return {"weights are 2 or 4 bytes a pixel"};
  if (r.colors.size() != total * bpp_ || r.weights.size() != total * r.weight_bytes)
    return {"colour or weight bytes do not match the pixel ranges"};
  std::size_t i = 0;  // the result's pixel at a stretch's first
  for (const auto& range : r.ranges) {
    if (range.count == 0) continue;
    const std::uint32_t end = range.first + range.count;
    const auto stop = split_at(end);
    for (auto it = split_at(range.first); it != stop; ++it) {
      Stretch& s = it->second;
      const std::uint32_t p = it->first, n = end_of(it) - p;
      if (s.held || (s.owner != position && s.backup != position)) {
        (s.held ? t.held_already : t.not_responsible) += n;
        i += n;
        continue;
      }
      if (s.owner != kNobody) outstanding_[s.owner] -= n;
      s.held = true;
      t.runs.push_back({{p, n}, static_cast<std::uint32_t>(i)});
      proto::read_weights(r.weights.data() + i * r.weight_bytes, r.weight_bytes, std::span(&weights_[p], n));
      runs_.push_back({p, n, position});
      received_ += n;
      count_of(computed_, position) += n;
      t.taken += n;
      i += n;
    }
    join(range.first, end);
  }
  return t;
}

proto::ComputationResult FrameAssembly::only_taken(const proto::ComputationResult& r, const Taken& t) const {
  proto::ComputationResult out{r.job, r.frame, r.from, {}, {}, r.weight_bytes, {}, r.issue, proto::kPlain};
  for (const Taken::Run& run : t.runs) {
    // Runs that continue one another (a stretch split by the ledger) go as one range.
    if (!out.ranges.empty() && out.ranges.back().first + out.ranges.back().count == run.pixels.first)
      out.ranges.back().count += run.pixels.count;
    else out.ranges.push_back(run.pixels);
    const auto part = [&](const std::vector<char>& v, std::size_t bytes, std::vector<char>& into) {
      const auto from = v.begin() + static_cast<std::ptrdiff_t>(std::size_t{run.at} * bytes);
      into.insert(into.end(), from, from + static_cast<std::ptrdiff_t>(std::size_t{run.pixels.count} * bytes));
    };
    part(r.colors, bpp_, out.colors);
    part(r.weights, r.weight_bytes, out.weights);
  }
  return out;
}

proto::PixelRange FrameAssembly::missing_span() const {
  std::uint32_t first = pixels_, last = 0;
  for (auto it = stretches_.begin(); it != stretches_.end(); ++it)
    if (!it->second.held) {
      first = std::min(first, it->first);
      last = end_of(it);
    }
  return first == pixels_ ? proto::PixelRange{0, 0} : proto::PixelRange{first, last - first};
}

std::vector<proto::OwnerRun> FrameAssembly::owner_runs() const {
  std::vector<proto::OwnerRun> sorted = runs_;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<proto::OwnerRun> out;
  for (const auto& run : sorted) {
    if (!out.empty() && out.back().position == run.position && out.back().first + out.back().count == run.first)
      out.back().count += run.count;
    else out.push_back(run);
  }
  return out;
}

}  // namespace vrc::master
