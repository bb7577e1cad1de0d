#include "common/system/isolated_call.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace vrc {

namespace {

constexpr char kNote = 'n', kData = 'd', kError = 'e';

bool write_all(int fd, const void* p, std::size_t n) {
  const auto* c = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t w = ::write(fd, c, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    c += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// false at end of file before n bytes.
bool read_all(int fd, void* p, std::size_t n) {
  auto* c = static_cast<char*>(p);
  while (n > 0) {
    const ssize_t r = ::read(fd, c, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    c += r;
    n -= static_cast<std::size_t>(r);
  }
  return true;
}

std::string how_it_died(int status) {
  if (WIFSIGNALED(status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(status), ::strsignal(WTERMSIG(status)));
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0) return fmt::format("exited with status {}", WEXITSTATUS(status));
  return {};
}

// The child, reaped however the parent leaves.
class Child {
 public:
  Child(pid_t pid, int fd) : pid_(pid), fd_(fd) {}
  ~Child() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      wait();
    }
    if (fd_ >= 0) ::close(fd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  int fd() const { return fd_; }
  int wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_;
  int fd_;
};

}  // namespace

void ChildWriter::frame(char kind, std::span<const std::byte> payload) {
  const std::uint64_t n = payload.size();
  // A parent gone away (it threw) leaves nothing to tell: end quietly.
  if (!write_all(fd_, &kind, 1) || !write_all(fd_, &n, sizeof n) || !write_all(fd_, payload.data(), payload.size()))
    ::_exit(0);
}
void ChildWriter::note(std::string_view what) { frame(kNote, std::as_bytes(std::span(what))); }
void ChildWriter::data(std::span<const std::byte> bytes) { frame(kData, bytes); }
void ChildWriter::error(std::string_view message) { frame(kError, std::as_bytes(std::span(message))); }

ChildOutcome isolated_call(const std::function<void(ChildWriter&)>& work,
                           const std::function<void(std::span<const std::byte>)>& on_data) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(fmt::format("pipe: {}", std::strerror(errno)));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(fmt::format("fork: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    // The parent's crash handlers (a test framework's, say) would report the
    // child's death as their own: the child dies as a plain process does.
    for (int sig : {SIGPIPE, SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, SIG_DFL);
    // What an abort prints (GDCM's assertion text) is not the user's to read:
    // the parent says what happened, naming the child's last note.
    if (const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC); null >= 0) ::dup2(null, STDERR_FILENO);
    ChildWriter w(fds[1]);
    try {
      work(w);
    } catch (const std::exception& e) {
      w.error(e.what());
    } catch (...) {
      w.error("unknown error");
    }
    ::_exit(0);  // no atexit handlers, no flushing of the parent's buffers
  }
  ::close(fds[1]);
  Child child(pid, fds[0]);
  ChildOutcome out;
  std::vector<std::byte> payload;
  char kind = 0;
  std::uint64_t n = 0;
  while (read_all(child.fd(), &kind, 1)) {
    if (!read_all(child.fd(), &n, sizeof n)) break;
    payload.resize(n);
    if (!read_all(child.fd(), payload.data(), n)) break;
    if (kind == kData) {
      on_data(payload);
    } else {
      std::string text(reinterpret_cast<const char*>(payload.data()), payload.size());
      (kind == kNote ? out.last_note : out.error) = std::move(text);
    }
  }
  out.death = how_it_died(child.wait());
  return out;
}

}  // namespace vrc
