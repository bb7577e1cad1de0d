#include "common/volume/zlib_stream.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>

#include "common/volume/volume_checks.h"

namespace vrc {

namespace {
constexpr std::size_t kInputChunk = 256 * 1024;
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr int kZlibOrGzip = 15 + 32;  // max window, header auto-detected
}  // namespace

InflateStream::InflateStream(std::string path, std::istream& in, std::uint64_t input_bytes)
    : path_(std::move(path)),
      in_(in),
      input_bytes_(input_bytes),
      input_left_(input_bytes),
      zs_(std::make_unique<z_stream_s>()),
      input_(kInputChunk) {
  if (inflateInit2(zs_.get(), kZlibOrGzip) != Z_OK) fail(path_, "cannot initialise zlib");
}

InflateStream::~InflateStream() { inflateEnd(zs_.get()); }

void InflateStream::check_can_hold(std::uint64_t more_output) const {
  const std::uint64_t total_output = produced_ + more_output;
  if (total_output / kMaxDeflateRatio > input_bytes_) {
    fail(path_, fmt::format("truncated compressed data: {} bytes cannot decompress to the {} bytes expected",
                            input_bytes_, total_output));
  }
}

bool InflateStream::refill() {
  if (input_left_ == 0) return false;
  const auto want = static_cast<std::streamsize>(std::min<std::uint64_t>(input_.size(), input_left_));
  in_.read(reinterpret_cast<char*>(input_.data()), want);
  const auto got = in_.gcount();
  if (got <= 0) {
    input_left_ = 0;
    return false;
  }
  input_left_ -= static_cast<std::uint64_t>(got);
  zs_->next_in = input_.data();
  zs_->avail_in = static_cast<uInt>(got);
  return true;
}

std::size_t InflateStream::inflate_some(std::byte* out, std::size_t n) {
  std::size_t left = n;
  zs_->next_out = reinterpret_cast<Bytef*>(out);
  while (left > 0 && !ended_) {
    if (zs_->avail_in == 0 && !refill()) break;
    const auto chunk = static_cast<uInt>(std::min<std::size_t>(left, std::size_t{1} << 30));
    zs_->avail_out = chunk;
    const int rc = inflate(zs_.get(), Z_NO_FLUSH);
    left -= chunk - zs_->avail_out;
    if (rc == Z_STREAM_END) {
      ended_ = true;
      if (zs_->avail_in > 0 || refill()) fail(path_, "trailing bytes after the compressed stream");
    } else if (rc != Z_OK && rc != Z_BUF_ERROR) {
      fail(path_, fmt::format("corrupt compressed data: {}", zs_->msg ? zs_->msg : "bad stream"));
    }
  }
  produced_ += n - left;
  return n - left;
}

void InflateStream::fail_short(std::uint64_t expected) const {
  if (ended_) {
    fail(path_, fmt::format("compressed data decompresses to only {} bytes, expected {}", produced_, expected));
  }
  fail(path_, fmt::format("truncated compressed data: input ends after {} decompressed bytes, expected {}", produced_,
                          expected));
}

void InflateStream::read(std::byte* out, std::size_t n) {
  const std::uint64_t expected = produced_ + n;
  if (inflate_some(out, n) < n) fail_short(expected);
}

void InflateStream::skip(std::uint64_t n) {
  const std::uint64_t expected = produced_ + n;
  std::array<std::byte, 64 * 1024> scratch;
  while (produced_ < expected) {
    const auto chunk = static_cast<std::size_t>(std::min<std::uint64_t>(scratch.size(), expected - produced_));
    if (inflate_some(scratch.data(), chunk) < chunk) fail_short(expected);
  }
}

void InflateStream::expect_end() {
  const std::uint64_t expected = produced_;
  std::byte extra;
  if (inflate_some(&extra, 1) > 0) {
    fail(path_, fmt::format("compressed data decompresses to more than the {} bytes expected", expected));
  }
  if (!ended_) {
    fail(path_, fmt::format("truncated compressed data: stream end missing after {} bytes", expected));
  }
}

}  // namespace vrc
