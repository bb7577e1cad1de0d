#include "local_cluster.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace vrc::cli {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

constexpr int kStartAttempts = 3;
constexpr auto kStartTimeout = std::chrono::seconds(10);
constexpr auto kStopGrace = std::chrono::seconds(3);
constexpr auto kPollInterval = std::chrono::milliseconds(10);

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

bool executable(const fs::path& p) { return ::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p); }

// Distinct ports the kernel considers free now. All are held open until the
// last is chosen, so they differ; a daemon may still lose one to a race, which
// the caller handles by starting again.
std::vector<std::uint16_t> free_loopback_ports(int n) {
  std::vector<int> fds;
  std::vector<std::uint16_t> ports;
  auto close_all = [&] {
    for (int fd : fds) ::close(fd);
  };
  for (int i = 0; i < n; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) {
      close_all();
      throw std::runtime_error(errno_text("socket"));
    }
    fds.push_back(fd);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      close_all();
      throw std::runtime_error(errno_text("cannot find a free loopback port"));
    }
    ports.push_back(ntohs(a.sin_port));
  }
  close_all();
  return ports;
}

// Something accepts TCP connections on 127.0.0.1:port.
bool listening(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

// Our environment without the variables that would override the generated
// config (the loader lets VRC_* win over the file).
std::vector<std::string> child_environment() {
  static const char* const owned[] = {"VRC_MASTER_ENDPOINT",         "VRC_DATA_ROOT",  "VRC_PROCESSES",
                                      "VRC_MINIMUM_COOPERATE_LIMIT", "VRC_BRICK_SIZE", "VRC_SLAVE_NAME",
                                      "VRC_SLAVE_ENDPOINT"};
  std::vector<std::string> env;
  for (char** e = environ; e && *e; ++e) {
    const std::string kv = *e;
    bool drop = false;
    for (const char* k : owned)
      if (kv.rfind(std::string(k) + "=", 0) == 0) drop = true;
    if (!drop) env.push_back(kv);
  }
  return env;
}

// fork + exec with stdin from /dev/null and stdout and stderr into `log`.
// Reports a failed exec through a close-on-exec pipe, so a wrong binary is an
// error here rather than a mysterious early exit.
pid_t spawn(const std::string& bin, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_s{bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s = child_environment();
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error(errno_text("cannot write " + log.string()));
  const int null_fd = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  int report[2];
  if (null_fd < 0 || ::pipe2(report, O_CLOEXEC) != 0) {
    ::close(log_fd);
    if (null_fd >= 0) ::close(null_fd);
    throw std::runtime_error(errno_text("cannot start " + bin));
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec.
    ::setpgid(0, 0);                     // Ctrl-C at the terminal is for vrc, which stops us in order
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // and if vrc is killed outright, we go too
    if (::getppid() != parent) ::_exit(127);
    ::dup2(null_fd, 0);
    ::dup2(log_fd, 1);
    ::dup2(log_fd, 2);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execve(bin.c_str(), argv.data(), envp.data());
    const int e = errno;
    [[maybe_unused]] auto n = ::write(report[1], &e, sizeof e);
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(report[1]);
  ::close(log_fd);
  ::close(null_fd);
  if (pid < 0) {
    ::close(report[0]);
    errno = fork_errno;
    throw std::runtime_error(errno_text("cannot start " + bin));
  }
  int e = 0;
  ssize_t n;
  do n = ::read(report[0], &e, sizeof e);
  while (n < 0 && errno == EINTR);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof e)) {
    ::waitpid(pid, nullptr, 0);
    throw std::runtime_error("cannot run " + bin + ": " + std::strerror(e));
  }
  return pid;
}

std::string last_log_line(const fs::path& log) {
  std::ifstream f(log);
  std::string line, last;
  while (std::getline(f, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

bool log_mentions(const fs::path& log, const std::string& text) {
  std::ifstream f(log);
  std::string line;
  while (std::getline(f, line))
    if (line.find(text) != std::string::npos) return true;
  return false;
}

fs::path make_temp_dir() {
  std::string tmpl = (fs::temp_directory_path() / "vrc-local-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error(errno_text("cannot create a temporary folder"));
  return tmpl;
}

fs::path self_exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

std::string find_daemon(const std::string& name, const char* env_var, const std::string& build_subdir) {
  if (const char* v = std::getenv(env_var); v && *v) {
    if (!executable(v)) throw std::runtime_error(std::string(env_var) + "=" + v + " is not an executable file");
    return v;
  }
  std::vector<fs::path> tried;
  const fs::path dir = self_exe_dir();
  if (!dir.empty()) {
    tried.push_back(dir / name);
    tried.push_back((dir.parent_path() / build_subdir / name).lexically_normal());
  }
  for (const auto& p : tried)
    if (executable(p)) return p.string();
  std::string where;
  for (const auto& p : tried) where += (where.empty() ? "" : ", ") + p.string();
  throw std::runtime_error("cannot find " + name + " (looked at " + (where.empty() ? "nothing" : where) + "); set " +
                           env_var);
}

LocalCluster::LocalCluster(LocalClusterSpec spec, const std::function<bool()>& cancelled) : spec_(std::move(spec)) {
  if (spec_.slaves < 1) throw std::runtime_error("a local cluster needs at least one slave");
  fs::create_directories(spec_.log_dir);
  temp_dir_ = make_temp_dir();
  config_path_ = temp_dir_ / "cluster.toml";
  try {
    for (int attempt = 1;; ++attempt) {
      if (start_once(cancelled) == Start::Ok) return;
      const std::string why = check_alive();
      stop();
      if (attempt == kStartAttempts)
        throw std::runtime_error("the local cluster did not start after " + std::to_string(kStartAttempts) +
                                 " tries on fresh ports: " + why);
    }
  } catch (...) {
    stop();
    std::error_code ec;
    fs::remove_all(temp_dir_, ec);
    throw;
  }
}

LocalCluster::~LocalCluster() {
  stop();
  std::error_code ec;
  fs::remove_all(temp_dir_, ec);
}

void LocalCluster::write_config(const std::vector<std::uint16_t>& ports) {
  std::ostringstream t;
  t << "# Generated by vrc orbit --local: a master and " << spec_.slaves << " slaves on loopback.\n"
    << "[master]\n"
    << "endpoint = \"" << master_endpoint_ << "\"\n"
    << "data_root = \"/\"\n"
    << "wait_for_slaves_s = " << spec_.wait_for_slaves_s << "\n\n"
    << "[cluster]\n"
    << "processes = " << spec_.processes << "\n"
    << "minimum_cooperate_limit = " << spec_.minimum_cooperate_limit << "\n"
    << "brick_size = " << spec_.brick_size << "\n";
  for (int k = 1; k <= spec_.slaves; ++k)
    t << "\n[[slaves]]\nname = \"slave-" << k << "\"\nendpoint = \"tcp://127.0.0.1:" << ports[k] << "\"\n";
  std::ofstream f(config_path_);
  if (!f || !(f << t.str()) || !f.flush()) throw std::runtime_error("cannot write " + config_path_.string());
}

LocalCluster::Start LocalCluster::start_once(const std::function<bool()>& cancelled) {
  children_.clear();
  const auto ports = free_loopback_ports(spec_.slaves + 1);
  master_endpoint_ = "tcp://127.0.0.1:" + std::to_string(ports[0]);
  write_config(ports);
  const std::string cfg = config_path_.string();

  Child master{"master", spec_.log_dir / "master.log", ports[0]};
  std::vector<std::string> master_args{"--config", cfg, "--data-root", "/", "--log-level", spec_.log_level};
  if (!spec_.preload.empty()) master_args.insert(master_args.end(), {"--preload", spec_.preload});
  master.pid = spawn(spec_.master_bin, master_args, master.log);
  children_.push_back(master);
  for (int k = 1; k <= spec_.slaves; ++k) {
    const std::string name = "slave-" + std::to_string(k);
    Child c{name, spec_.log_dir / (name + ".log"), ports[static_cast<std::size_t>(k)]};
    c.pid = spawn(spec_.slave_bin, {"--config", cfg, "--name", name, "--log-level", spec_.log_level}, c.log);
    children_.push_back(c);
  }

  std::vector<bool> ready(children_.size(), false);
  const auto deadline = Clock::now() + kStartTimeout;
  for (;;) {
    if (cancelled && cancelled()) return Start::Ok;  // the caller sees the signal and stops us
    check_alive();
    for (const Child& c : children_) {
      if (!c.ended) continue;
      // The port went to someone else between our choice and the daemon's bind: try others.
      if (WIFEXITED(c.status) && WEXITSTATUS(c.status) == 1 && log_mentions(c.log, "cannot bind"))
        return Start::PortTaken;
      throw std::runtime_error(describe_end(c));
    }
    bool all = true;
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (!ready[i]) ready[i] = listening(children_[i].port);
      all = all && ready[i];
    }
    if (all) return Start::Ok;
    if (Clock::now() > deadline) {
      std::string late;
      for (std::size_t i = 0; i < children_.size(); ++i)
        if (!ready[i]) late += (late.empty() ? "" : ", ") + children_[i].name + " (" + children_[i].log.string() + ")";
      throw std::runtime_error("the local cluster did not come up within " +
                               std::to_string(std::chrono::duration_cast<std::chrono::seconds>(kStartTimeout).count()) +
                               " s: not listening: " + late);
    }
    std::this_thread::sleep_for(kPollInterval);
  }
}

std::string LocalCluster::describe_end(const Child& c) const {
  std::string how;
  if (WIFEXITED(c.status)) how = "exited with code " + std::to_string(WEXITSTATUS(c.status));
  else if (WIFSIGNALED(c.status))
    how = std::string("was killed by signal ") + std::to_string(WTERMSIG(c.status)) + " (" +
          ::strsignal(WTERMSIG(c.status)) + ")";
  else how = "ended";
  std::string out = (c.name == "master" ? "vrc-master" : "vrc-slave " + c.name) + " " + how + "; see " + c.log.string();
  if (const std::string last = last_log_line(c.log); !last.empty()) out += " (last line: " + last + ")";
  return out;
}

std::string LocalCluster::check_alive() {
  std::string first;
  for (Child& c : children_) {
    if (!c.ended && c.pid > 0) {
      int st = 0;
      const pid_t r = ::waitpid(c.pid, &st, WNOHANG);
      if (r == c.pid) {
        c.ended = true;
        c.status = st;
      }
    }
    if (c.ended && first.empty()) first = describe_end(c);
  }
  return first;
}

// The slaves go first: each says goodbye to the master on the way out and
// lingers up to a second for that message to leave, which it cannot if the
// master is already gone. Then the master (children_[0]).
void LocalCluster::stop() {
  if (children_.empty()) return;
  stop_children(1, children_.size());
  stop_children(0, 1);
}

void LocalCluster::stop_children(std::size_t from, std::size_t to) {
  for (std::size_t i = from; i < to; ++i)
    if (!children_[i].ended && children_[i].pid > 0) ::kill(children_[i].pid, SIGTERM);
  const auto deadline = Clock::now() + kStopGrace;
  for (;;) {
    bool all = true;
    for (std::size_t i = from; i < to; ++i) {
      Child& c = children_[i];
      if (c.ended || c.pid <= 0) continue;
      int st = 0;
      const pid_t r = ::waitpid(c.pid, &st, WNOHANG);
      if (r == c.pid || (r < 0 && errno == ECHILD)) {
        c.ended = true;
        c.status = st;
      } else {
        all = false;
      }
    }
    if (all) break;
    if (Clock::now() > deadline) {
      for (std::size_t i = from; i < to; ++i) {
        Child& c = children_[i];
        if (c.ended || c.pid <= 0) continue;
        ::kill(c.pid, SIGKILL);
        int st = 0;
        while (::waitpid(c.pid, &st, 0) < 0 && errno == EINTR) {
        }
        c.ended = true;
        c.status = st;
      }
      break;
    }
    std::this_thread::sleep_for(kPollInterval);
  }
}

}  // namespace vrc::cli
