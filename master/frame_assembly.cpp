#include "frame_assembly.h"

#include <algorithm>
#include <cstring>
#include <span>

#include "proto/pixel_weights.h"

namespace vrc::master {

FrameAssembly::FrameAssembly(std::uint32_t width, std::uint32_t height, PixelFormat format)
    : bpp_(bytes_per_pixel(format)),
      colors_(std::size_t{width} * height * bpp_),
      weights_(std::size_t{width} * height),
      held_(weights_.size(), 0),
      owner_(weights_.size(), kNobody),
      backup_(weights_.size(), kNobody) {}

void FrameAssembly::restart() {
  // Colours and weights are written for every pixel before the frame is
  // complete; only the colours, taken for the delivery, need their room back.
  colors_.resize(weights_.size() * bpp_);
  std::fill(held_.begin(), held_.end(), std::uint8_t{0});
  std::fill(owner_.begin(), owner_.end(), kNobody);
  std::fill(backup_.begin(), backup_.end(), kNobody);
  runs_.clear();
  received_ = 0;
  computed_.clear();
  outstanding_.clear();
}

std::uint32_t& FrameAssembly::count_of(std::vector<std::uint32_t>& v, std::uint32_t i) {
  if (i >= v.size()) v.resize(i + 1, 0);
  return v[i];
}

void FrameAssembly::assign(proto::PixelRange range, std::uint32_t position) {
  const std::uint32_t end = std::min<std::uint64_t>(std::uint64_t{range.first} + range.count, held_.size());
  std::uint32_t& mine = count_of(outstanding_, position);
  for (std::uint32_t p = range.first; p < end; ++p) {
    if (held_[p] || owner_[p] == position) continue;
    if (owner_[p] != kNobody) {
      outstanding_[owner_[p]]--;
      backup_[p] = owner_[p];
    }
    owner_[p] = static_cast<std::uint16_t>(position);
    ++mine;
  }
}

bool FrameAssembly::hand_over(proto::PixelRange range, std::uint32_t from, std::uint32_t to) {
  if (std::uint64_t{range.first} + range.count > held_.size() || from == to) return false;
  const std::uint32_t end = range.first + range.count;
  for (std::uint32_t p = range.first; p < end; ++p)
    if (!held_[p] && owner_[p] != from) return false;
  std::uint32_t moved = 0;
  for (std::uint32_t p = range.first; p < end; ++p)
    if (!held_[p]) {
      owner_[p] = static_cast<std::uint16_t>(to);
      ++moved;
    }
  count_of(outstanding_, from) -= moved;
  count_of(outstanding_, to) += moved;
  return true;
}

void FrameAssembly::distrust(std::uint32_t position) {
  for (std::size_t p = 0; p < held_.size(); ++p) {
    if (backup_[p] == position) backup_[p] = kNobody;
    if (owner_[p] != position || held_[p]) continue;
    outstanding_[position]--;
    owner_[p] = std::exchange(backup_[p], kNobody);
    if (owner_[p] != kNobody) outstanding_[owner_[p]]++;
  }
}

FrameAssembly::Taken FrameAssembly::add(const proto::ComputationResult& r, std::uint32_t position) {
  Taken t;
  std::uint64_t total = 0;
  for (const auto& range : r.ranges) {
    if (std::uint64_t{range.first} + range.count > held_.size()) return {"pixel range outside the image"};
    total += range.count;
  }
  if (!proto::valid_weight_bytes(r.weight_bytes)) return {"weights are 2 or 4 bytes a pixel"};
  if (r.colors.size() != total * bpp_ || r.weights.size() != total * r.weight_bytes)
    return {"colour or weight bytes do not match the pixel ranges"};
  std::size_t i = 0;  // the result's pixel at range pixel p
  for (const auto& range : r.ranges) {
    const std::uint32_t end = range.first + range.count;
    // Copied in runs of pixels the sender may give and that are not yet
    // held: nearly always the whole range.
    for (std::uint32_t p = range.first; p < end;) {
      if (held_[p] || !may_send(p, position)) {
        ++(held_[p] ? t.held_already : t.not_responsible);
        ++p, ++i;
        continue;
      }
      std::uint32_t q = p;
      for (; q < end && !held_[q] && may_send(q, position); ++q)
        if (owner_[q] != kNobody) outstanding_[owner_[q]]--;
      const std::size_t n = q - p;
      std::memcpy(&colors_[p * bpp_], r.colors.data() + i * bpp_, n * bpp_);
      proto::read_weights(r.weights.data() + i * r.weight_bytes, r.weight_bytes, std::span(&weights_[p], n));
      std::fill_n(&held_[p], n, std::uint8_t{1});
      runs_.push_back({p, static_cast<std::uint32_t>(n), position});
      received_ += static_cast<std::uint32_t>(n);
      count_of(computed_, position) += static_cast<std::uint32_t>(n);
      t.taken += static_cast<std::uint32_t>(n);
      i += n;
      p = q;
    }
  }
  return t;
}

proto::PixelRange FrameAssembly::missing_span() const {
  const auto first = std::find(held_.begin(), held_.end(), 0);
  if (first == held_.end()) return {0, 0};
  const auto last = std::find(held_.rbegin(), held_.rend(), 0).base();
  return {static_cast<std::uint32_t>(first - held_.begin()), static_cast<std::uint32_t>(last - first)};
}

std::vector<proto::OwnerRun> FrameAssembly::owner_runs() const {
  std::vector<proto::OwnerRun> sorted = runs_;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<proto::OwnerRun> out;
  for (const auto& run : sorted) {
    if (!out.empty() && out.back().position == run.position && out.back().first + out.back().count == run.first)
      out.back().count += run.count;
    else
      out.push_back(run);
  }
  return out;
}

}  // namespace vrc::master
