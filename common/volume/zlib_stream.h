// Bounded zlib/gzip decompression. Output goes straight into the caller's
// buffer, and a stream holding more or fewer bytes than promised is an error,
// so a lying header can neither make a loader copy data twice nor trust a
// short stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <istream>
#include <memory>
#include <string>
#include <vector>

struct z_stream_s;

namespace vrc {

class InflateStream {
 public:
  // Decompresses the input_bytes that `in` holds from its current position:
  // one zlib or gzip stream (told apart by its header), nothing after it.
  InflateStream(std::string path, std::istream& in, std::uint64_t input_bytes);
  ~InflateStream();
  InflateStream(const InflateStream&) = delete;
  InflateStream& operator=(const InflateStream&) = delete;

  // Deflate expands at most 1032:1, so this rejects a short input before the
  // caller allocates what its header promises.
  void check_can_hold(std::uint64_t more_output) const;
  // Fills all n bytes or fails.
  void read(std::byte* out, std::size_t n);
  void skip(std::uint64_t n);
  // Fails unless the stream ends, checksum verified, exactly here.
  void expect_end();

 private:
  std::size_t inflate_some(std::byte* out, std::size_t n);
  bool refill();
  [[noreturn]] void fail_short(std::uint64_t expected) const;

  std::string path_;
  std::istream& in_;
  std::uint64_t input_bytes_;
  std::uint64_t input_left_;
  std::unique_ptr<z_stream_s> zs_;
  std::vector<unsigned char> input_;
  std::uint64_t produced_ = 0;
  bool ended_ = false;
};

}  // namespace vrc
