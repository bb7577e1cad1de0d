// Running code that may crash on bad input in a child process, so that the
// caller survives it: GDCM, as Debian builds it, asserts (aborts) on many a
// damaged file, and a master that loads a cut-short slice must refuse the
// job, not die. The child's answer comes back through a pipe as framed
// messages: notes (what it is doing, for the error if it dies), data, or the
// message of an exception it threw.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace vrc {

// The child's end of the pipe.
class ChildWriter {
 public:
  explicit ChildWriter(int fd) : fd_(fd) {}
  void note(std::string_view what);             // the latest is kept: "reading FILE"
  void data(std::span<const std::byte> bytes);  // handed to the parent's on_data, in order
  void error(std::string_view message);

 private:
  void frame(char kind, std::span<const std::byte> payload);
  int fd_;
};

struct ChildOutcome {
  std::string error;      // what the child threw, if it threw
  std::string last_note;  // the last note it made
  std::string death;      // empty if it exited normally, else how it died ("killed by signal 6 (Aborted)")
};

// Forks; the child runs work(writer) and exits (an exception's message is
// sent as the error); the parent feeds each data message to on_data and
// returns once the child is gone. If on_data throws, the child is killed and
// reaped before the exception goes on. The child must not touch what other
// threads of the parent hold (it has only this thread): no sockets, no logs.
ChildOutcome isolated_call(const std::function<void(ChildWriter&)>& work,
                           const std::function<void(std::span<const std::byte>)>& on_data);

}  // namespace vrc
