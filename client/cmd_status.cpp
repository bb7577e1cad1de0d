#include "cmd_status.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "curve_flags.h"
#include "endpoint_flag.h"
#include "master_session.h"
#include "proto/stats_json.h"

namespace vrc::cli {

namespace {

struct StatusCommand {
  std::string master;
  double timeout_s = 5.0;
  bool json = false;
  CurveFlags curve;
  void run() const;
};

std::string heard(const proto::SlaveStatus& s) {
  return s.silent_s < 0.05 ? "just now" : fmt::format("{:.1f} s ago", s.silent_s);
}

std::string table(const std::string& endpoint, const proto::StatusReport& r) {
  std::string out = fmt::format("master {}: ", endpoint);
  out += r.job ? fmt::format("job {}, frame {} of {}", r.job, r.frame, r.frames) : std::string("idle");
  out += fmt::format("; {} job{} queued; heartbeat {} ms, liveness {}\n", r.jobs_queued, r.jobs_queued == 1 ? "" : "s",
                     r.heartbeat_ms, r.liveness);
  if (!r.rejected.empty()) {
    std::string by_reason;
    for (const auto& [why, n] : r.rejected) by_reason += fmt::format("{}{} {}", by_reason.empty() ? "" : ", ", why, n);
    out += "rejected since the master started: " + by_reason + "\n";
  }
  if (r.slaves.empty()) return out + "no slave has registered\n";
  out += fmt::format(
      "{:>3}  {:<16} {:>4}  {:<5}  {:>11}  {:>6}  {:<20} {:>8} {:>8} {:>11} {:>7} {:>6} {:>8} {:>11} {:>7} {:>7}\n",
      "#", "slave", "id", "state", "heard", "bricks", "last frame", "assigned", "computed", "cost", "busy_s", "given",
      "received", "from master", "held MB", "peak MB");
  int position = 0;
  for (const auto& s : r.slaves) {
    out += fmt::format("{:>3}  {:<16} {:>4}  {:<5}  {:>11}  {:>6}  ", s.alive ? std::to_string(++position) : "-",
                       s.name, s.id, s.alive ? "alive" : "lost", heard(s), s.bricks_held);
    if (s.last_frame == 0) {
      out += "none yet\n";
      continue;
    }
    out += fmt::format("{:<20} {:>8} {:>8}",
                       fmt::format("job {} frame {}{}", s.last_job, s.last_frame, s.lost_in_last_frame ? " lost" : ""),
                       s.assigned, s.computed);
    if (s.stats_reported)
      out +=
          fmt::format(" {:>11} {:>7.3f} {:>6} {:>8} {:>11} {:>7.0f} {:>7.0f}", s.last.cost, s.last.busy_s,
                      s.last.pixels_given, s.last.pixels_received, s.last.bricks_from_master,
                      static_cast<double>(s.last.held_bytes) / 1e6, static_cast<double>(s.last.peak_rss_bytes) / 1e6);
    out += "\n";
  }
  return out;
}

void StatusCommand::run() const {
  MasterSession session(master, curve.load());
  session.send(proto::StatusRequest{});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    auto msg = session.next(std::chrono::milliseconds(100));
    const auto* r = msg ? std::get_if<proto::StatusReport>(&*msg) : nullptr;
    if (!r) continue;
    const std::string text = json ? proto::to_json(*r).dump(2) + "\n" : table(master, *r);
    std::fputs(text.c_str(), stdout);
    std::fflush(stdout);
    return;
  }
  throw std::runtime_error(
      fmt::format("no answer from the master at {} within {:g} s: is it running and reachable?", master, timeout_s));
}

}  // namespace

void add_status_command(CLI::App& app) {
  auto cmd = std::make_shared<StatusCommand>();
  CLI::App* sub = app.add_subcommand(
      "status", "Show a running master's slaves: neighbour order, liveness, bricks held, and their last frame");
  sub->add_option("--master", cmd->master, "The master, e.g. tcp://HOST:5555")->required()->check(check_endpoint);
  sub->add_option("--timeout", cmd->timeout_s, "Fail if the master does not answer within this many seconds")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1e6));
  sub->add_flag("--json", cmd->json, "Print the report as JSON");
  cmd->curve.add_to(*sub, nullptr);
  sub->footer(
      "One row per slave that has registered: the alive ones first, in the neighbour order of the next frame (#),\n"
      "then the lost ones (-). heard: since the master last heard from it; bricks: the bricks the master knows it\n"
      "holds (reported at each frame's end, with those the master has sent it since). last frame: the last frame\n"
      "it took part in, with the pixels the master assigned it and counted from it, and from its own report the\n"
      "cost units, busy seconds, pixels given to and received from neighbours, and bricks fetched from the master.\n"
      "Exit status: 0 answered; 1 no answer within --timeout.");
  sub->callback([cmd] { cmd->run(); });
}

}  // namespace vrc::cli
