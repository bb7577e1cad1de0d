// bench/scale: the real master and slave state machines (tests/support/cluster_sim.h)
// on a virtual clock, for N = 1, 2, 4, ... slaves, on the same orbit, under
// several schedulers. Not a test: it prints what it measured.
//
// The model, and where each number comes from:
//   compute   each slave runs its rays at `rate` cost units a second, measured
//             here first: frame 1 rendered by vrc render's code on one thread,
//             its summed pixel cost over the thread's CPU time;
//   handling  each node is busy for the CPU time its real handling of each
//             message and timer takes on this machine (decoding, the
//             per-frame set-up, assembly, encoding), measured as it runs:
//             the master serialises what reaches it;
//   network   each message takes the latency, each link (one per pair of
//             nodes) carries link_mbit, and all of the master's traffic in,
//             and out, shares one link of master_link_mbit;
//   daemons   the slave daemon's budget (16384 cost units a round) and poll
//             slice (2 ms of rounds between taking mail).
// The schedulers, all on the same rays (every frame is checked byte for byte
// against the one-slave run's):
//   equal     every frame split evenly, no cooperation;
//   weighted  split by the previous frame's per-pixel cost, no cooperation;
//   paper     weighted split and neighbour cooperation (vrc's default);
//   equalizer Equalizer's load balancer: each slave's share of the pixels
//             moves half-way towards its share of the speeds (pixels a
//             second) it showed in the last frame, over contiguous ranges
//             (our tiles), no cooperation;
//   steal     even split, and a slave that runs dry takes half of the
//             remaining pixels of any slave, in an order of its own (OSPRay's
//             MPI work stealing), not only of its neighbours.
// Per N: E(N) = T(1) / (N T(N)) over frames 2.., T being the summed frame
// times and T(1) the paper's one-slave run; the load imbalance (the busiest
// slave's busy time over the mean, per frame, averaged); bytes and messages
// per frame; the master's busy share. As a table, CSV and an SVG of E(N).
#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/config/cluster_config.h"
#include "common/render/render_image.h"
#include "common/system/heap_tuning.h"
#include "common/volume/volume_io.h"
#include "net/transport.h"
#include "tests/support/cluster_helpers.h"
#include "tests/support/cluster_sim.h"

using namespace vrc;

namespace {

struct Scheduler {
  std::string name;
  master::Split split;
  bool cooperate, any_slave;
};
const std::vector<Scheduler> kSchedulers{{"equal", master::Split::Equal, false, false},
                                         {"weighted", master::Split::Cost, false, false},
                                         {"paper", master::Split::Cost, true, false},
                                         {"equalizer", master::Split::SlaveTime, false, false},
                                         {"steal", master::Split::Equal, true, true}};
const Scheduler& paper_scheduler() { return kSchedulers[2]; }

struct Row {
  std::string scheduler;
  int slaves = 0;
  double frames_s = 0;  // summed frame times, frames 2..
  double efficiency = 0;
  double imbalance = 0;
  double result_bytes = 0, brick_bytes = 0, control_bytes = 0;  // per frame, frames 2..
  double messages = 0;                                          // per frame, frames 2..
  // Bricks a frame, frames 2..: moved and copied between slaves, sent by the master; requests forwarded.
  double moved = 0, copied = 0, from_master = 0, forwarded = 0;
  double master_busy = 0;    // share of the job's time
  std::string master_costs;  // its three costliest kinds of handling, ms a frame
  double real_s = 0;         // what the run took here
  bool identical = true;
};

std::string kind_of(const std::string& bytes) {
  const auto d = proto::decode(bytes);
  if (!d.message) return "control";
  if (std::holds_alternative<proto::ComputationResult>(*d.message)) return "results";
  if (std::holds_alternative<proto::VoxelData>(*d.message)) return "bricks";
  return "control";
}

// One job on n slaves. Its frames are compared with `reference`, or, if that is empty, become it.
// With `frame_stats`, each frame's statistics (the master's, as stats.json has them) go there, a JSON line each.
Row run(const Scheduler& s, int n, const test::SimOptions& base, std::shared_ptr<const BrickedVolume> vol,
        const proto::SubmitJob& job, std::vector<std::vector<char>>& reference, std::ostream* frame_stats = nullptr) {
  test::SimOptions o = base;
  o.split = s.split;
  o.help_any_slave = s.any_slave;
  if (!s.cooperate) o.minimum_cooperate_limit = job.width * job.height;
  o.keep_pixels = false;
  test::ClusterSim sim(n, o, test::loader_of(vol));
  // Each frame against the one-slave run's (which makes the reference), as it comes.
  const bool making_reference = reference.empty();
  bool identical = true;
  sim.on_frame = [&](const cli::DeliveredFrame& f) {
    if (making_reference) reference.push_back(f.colors);
    else identical = identical && f.frame <= reference.size() && f.colors == reference[f.frame - 1];
  };
  std::map<std::string, double> bytes;
  double messages = 0;
  // Traffic after frame 1 is in: the frames that view coherence splits.
  sim.on_post = [&](int, const std::string&, const std::string& b) {
    if (sim.frames.empty()) return;
    bytes[kind_of(b)] += static_cast<double>(b.size());
    messages += 1;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const double v0 = sim.now();
  if (!sim.run_job(job))
    throw std::runtime_error(fmt::format("{} with {} slaves: the job did not complete", s.name, n));
  Row r;
  r.scheduler = s.name;
  r.slaves = n;
  r.real_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::size_t frames = sim.frames.size();
  double imbalance = 0;
  if (frame_stats)
    for (const auto& f : sim.frames)
      *frame_stats
          << nlohmann::json{{"scheduler", s.name}, {"slaves", n}, {"stats", nlohmann::json::parse(f.stats_json)}}.dump()
          << "\n";
  for (std::size_t f = 1; f < frames; ++f) {
    const auto st = nlohmann::json::parse(sim.frames[f].stats_json);
    r.frames_s += st["wall_s"].get<double>();
    double most = 0, sum = 0;
    for (const auto& sl : st["slaves"]) {
      r.moved += sl.value("bricks_moved_out", 0.0);
      r.copied += sl.value("bricks_copied_out", 0.0);
      r.from_master += sl.value("bricks_from_master", 0.0);
      r.forwarded += sl.value("voxel_requests_forwarded", 0.0);
      const double busy = sl.value("busy_s", 0.0);
      most = std::max(most, busy);
      sum += busy;
    }
    imbalance += sum > 0 ? most / (sum / static_cast<double>(st["slaves"].size())) : 1.0;
  }
  const double later = static_cast<double>(frames - 1);
  r.imbalance = imbalance / later;
  r.result_bytes = bytes["results"] / later;
  r.brick_bytes = bytes["bricks"] / later;
  r.control_bytes = bytes["control"] / later;
  r.messages = messages / later;
  for (double* v : {&r.moved, &r.copied, &r.from_master, &r.forwarded}) *v /= later;
  r.master_busy = sim.master_busy_s() / (sim.now() - v0);
  std::vector<std::pair<double, std::string>> costs;
  for (const auto& [what, s] : sim.master_busy_by()) costs.emplace_back(s, what);
  std::sort(costs.rbegin(), costs.rend());
  for (std::size_t i = 0; i < std::min<std::size_t>(3, costs.size()); ++i)
    r.master_costs +=
        fmt::format("{}{} {:.2f}", i ? ", " : "", costs[i].second, 1e3 * costs[i].first / static_cast<double>(frames));
  r.identical = identical;
  return r;
}

std::vector<int> parse_counts(const std::string& list) {
  std::vector<int> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    const int v = std::stoi(item);
    if (v < 1 || v > static_cast<int>(proto::kMaxFrameSlaves))
      throw std::runtime_error(fmt::format("--slaves: {} is not 1..{}", item, proto::kMaxFrameSlaves));
    out.push_back(v);
  }
  return out;
}

void write_svg(const std::string& path, const std::vector<Row>& rows, const std::string& title) {
  const double w = 640, h = 400, left = 60, right = 120, top = 40, bottom = 50;
  int most = 1;
  for (const Row& r : rows) most = std::max(most, r.slaves);
  const double lmax = std::max(1.0, std::log2(static_cast<double>(most)));
  const auto x = [&](int n) { return left + (w - left - right) * std::log2(static_cast<double>(n)) / lmax; };
  const auto y = [&](double e) { return top + (h - top - bottom) * (1.0 - std::clamp(e, 0.0, 1.2) / 1.2); };
  std::ofstream out(path);
  out << fmt::format(
             R"(<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" font-family="sans-serif" font-size="12">)",
             w, h)
      << "\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << fmt::format(R"(<text x="{}" y="20" font-size="14">{}</text>)", left, title) << "\n";
  for (double e = 0; e <= 1.2001; e += 0.2)
    out << fmt::format(
               R"(<line x1="{}" x2="{}" y1="{:.1f}" y2="{:.1f}" stroke="#ddd"/><text x="{}" y="{:.1f}" text-anchor="end">{:.1f}</text>)",
               left, w - right, y(e), y(e), left - 6, y(e) + 4, e)
        << "\n";
  for (int n = 1; n <= most; n *= 2)
    out << fmt::format(R"(<text x="{:.1f}" y="{}" text-anchor="middle">{}</text>)", x(n), h - bottom + 18, n) << "\n";
  out << fmt::format(R"(<text x="{}" y="{}" text-anchor="middle">slaves</text>)", (left + w - right) / 2, h - 12)
      << fmt::format(
             "<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">efficiency E(N)</text>",
             (top + h - bottom) / 2, (top + h - bottom) / 2)
      << "\n";
  const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};
  int k = 0;
  for (const Scheduler& s : kSchedulers) {
    std::string points;
    for (const Row& r : rows)
      if (r.scheduler == s.name) points += fmt::format("{:.1f},{:.1f} ", x(r.slaves), y(r.efficiency));
    if (points.empty()) continue;
    out << fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="2"/>)", points, colours[k % 5])
        << fmt::format(R"(<text x="{}" y="{}" fill="{}">{}</text>)", w - right + 10, top + 18 * k + 10, colours[k % 5],
                       s.name)
        << "\n";
    ++k;
  }
  out << "</svg>\n";
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory_in_heap();  // as the daemons do: their frames' buffers are reused, not faulted in again
  CLI::App app{"bench/scale: the real master and slave state machines on a virtual clock, 1 to 1024 slaves"};
  std::string volume = "data/cranium/cranium.nhdr", tf = "ct-bone", size = "512x512", slaves = "1,2,4,8,16,32,64";
  std::string schedulers = "equal,weighted,paper,equalizer,steal", csv, svg, frame_stats;
  int frames = 35, brick = 32;
  std::string pack = packing_name(static_cast<std::uint8_t>(kDefaultPixelPacking));
  bool master_free = false, no_redirect = false;
  std::uint32_t max_forwards = slave::SlaveOptions{}.max_forwards;
  double step = 5, azimuth = 180, elevation = 15, latency_ms = 0.1, link_mbit = 1000, master_link_mbit = 1000,
         slice_ms = 2, rate = 0;
  app.add_option("--volume", volume, "Volume file")->capture_default_str();
  app.add_option("--tf", tf, "Transfer function preset")->capture_default_str();
  app.add_option("--size", size, "Image size WxH")->capture_default_str();
  app.add_option("--frames", frames, "Frames of the orbit (E over frames 2..)")
      ->capture_default_str()
      ->check(CLI::Range(2, 10000));
  app.add_option("--step-deg", step, "Degrees a frame")->capture_default_str();
  app.add_option("--azimuth", azimuth, "Azimuth of frame 1")->capture_default_str();
  app.add_option("--elevation", elevation, "Elevation of the orbit")->capture_default_str();
  app.add_option("--slaves", slaves, "Slave counts, comma-separated")->capture_default_str();
  app.add_option("--schedulers", schedulers, "Of equal, weighted, paper, equalizer, steal")->capture_default_str();
  app.add_option("--rate", rate,
                 "Cost units a second a slave computes, instead of the rate measured from vrc render's code "
                 "(which drifts with the machine by up to half between runs): to compare two builds")
      ->check(CLI::PositiveNumber);
  app.add_option("--latency-ms", latency_ms, "One-way latency of every message")->capture_default_str();
  app.add_option("--link-mbit", link_mbit, "Each pair's link, Mbit/s")->capture_default_str();
  app.add_option("--master-link-mbit", master_link_mbit, "The master's link, shared by all its traffic, each way")
      ->capture_default_str();
  app.add_option("--slice-ms", slice_ms, "The slave daemon's rounds between polls")->capture_default_str();
  app.add_option("--brick-size", brick, "Brick edge in cells")->capture_default_str();
  app.add_option("--max-forwards", max_forwards,
                 "A brick request goes to the master after this many forwards (the paper's chain: as many as slaves)")
      ->capture_default_str();
  app.add_flag("--no-redirect", no_redirect,
               "The master serves every brick request that reaches it, instead of sending it on to a holder");
  app.add_flag("--master-free", master_free,
               "The master's handling takes no time and its link is unbounded: the bound the slaves alone set");
  app.add_option("--pack", pack, "How the slaves pack their results (cluster.pack_pixels)")
      ->capture_default_str()
      ->check(CLI::IsMember({"plain", "lz4", "deflate"}));
  app.add_option("--csv", csv, "Also write the table as CSV here");
  app.add_option("--svg", svg, "Also plot E(N) per scheduler here");
  app.add_option(
      "--frame-stats", frame_stats,
      "Also write every frame's statistics here, a JSON line each (as stats.json's frames; bench/scale-check)");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::err);  // thousands of simulated daemons' lines
  try {
    unsigned w = 0, h = 0;
    if (std::sscanf(size.c_str(), "%ux%u", &w, &h) != 2 || w < 1 || h < 1)
      throw std::runtime_error("--size is WxH, e.g. 512x512");
    std::vector<Scheduler> chosen;
    std::stringstream in(schedulers);
    for (std::string item; std::getline(in, item, ',');) {
      const auto it =
          std::find_if(kSchedulers.begin(), kSchedulers.end(), [&](const auto& s) { return s.name == item; });
      if (it == kSchedulers.end())
        throw std::runtime_error("--schedulers: unknown '" + item + "' (equal, weighted, paper, equalizer, steal)");
      chosen.push_back(*it);
    }
    const std::vector<int> counts = parse_counts(slaves);
    const auto vol = std::make_shared<const BrickedVolume>(make_bricks(load_volume(volume), brick));
    std::vector<double> azimuths;
    for (int f = 0; f < frames; ++f) azimuths.push_back(azimuth + step * f);
    proto::SubmitJob job = test::orbit_job(volume, tf, w, h, azimuths, elevation);
    job.pixel_format = static_cast<std::uint8_t>(PixelFormat::Rgb8);

    // Calibration: vrc render's code on one thread, frame 1.
    OrbitSpec orbit;
    orbit.up_axis = proto::from_msg(job.up_axis);
    orbit.azimuth_deg = azimuth;
    orbit.elevation_deg = job.elevation_deg;
    orbit.distance = job.distance;
    orbit.fov_deg = job.fov_deg;
    const FrameSetup setup(vol->meta, parse_transfer_function(nlohmann::json::parse(job.tf_json), "tf"),
                           proto::from_msg(job.settings), orbit_camera(vol->meta, orbit, static_cast<double>(w) / h),
                           static_cast<int>(w), static_cast<int>(h));
    // The best of three: the first pays for cold caches, and the machine is shared.
    RenderCounters counters;
    double render_s = 1e30;
    for (int i = 0; i < 3; ++i) {
      counters = {};
      const double c0 = net::thread_cpu_now();
      render_image(setup, vol->bricks, 1, &counters);
      render_s = std::min(render_s, net::thread_cpu_now() - c0);
    }
    // The set-up of each later frame (FrameSetup for a new camera): a slave's tables only its own rows,
    // so its cost lies between that of no rows and of all (a single process's).
    orbit.azimuth_deg += step;
    const Camera next = orbit_camera(vol->meta, orbit, static_cast<double>(w) / h);
    const auto setup_cost = [&](RowSpan rows) {
      const FrameSetup last(setup, next, rows);  // the slave's last frame's, with the same rows tabled
      double best = 1e30;
      for (int i = 0; i < 5; ++i) {
        const double c0 = net::thread_cpu_now();
        const FrameSetup again(last, next, rows);
        best = std::min(best, net::thread_cpu_now() - c0);
      }
      return best;
    };
    const double setup_none_s = setup_cost({0, 0}), setup_all_s = setup_cost({});
    test::SimOptions o;
    o.rate = rate > 0 ? rate : static_cast<double>(counters.cost) / render_s;
    o.budget = 16384;
    o.processes = 40;
    o.latency_s = latency_ms / 1000;
    o.link_bytes_per_s = link_mbit * 1e6 / 8;
    o.master_link_bytes_per_s = master_link_mbit * 1e6 / 8;
    o.slice_s = slice_ms / 1000;
    o.max_forwards = max_forwards;
    o.cpu_clock = net::thread_cpu_now;
    o.pack_pixels = *packing_named(pack);  // CLI11 checked the name
    o.redirect_requests = !no_redirect;
    if (master_free) {
      o.charge_master = false;
      o.master_link_bytes_per_s = std::numeric_limits<double>::infinity();
    }
    o.time_cap_s = 1e6;
    o.step_cap = ~std::uint64_t{0};
    fmt::print(
        "bench/scale: {} {}x{}, {} frames of {} deg; compute {:.3g} cost units/s{} (frame 1 on one thread: {} "
        "units in {:.3f} s CPU); a frame's set-up {:.2f} ms CPU for a slave's none of the rows, {:.2f} for all; "
        "latency {} ms, links {} Mbit/s, the "
        "master's {}; budget {}, slice {} ms; requests to the master after {} forwards, {}; pixels {}; handling "
        "charged at its measured CPU time{}\n",
        volume, w, h, frames, step, o.rate, rate > 0 ? " as given" : "", counters.cost, render_s, 1e3 * setup_none_s,
        1e3 * setup_all_s, latency_ms, link_mbit,
        master_free ? std::string("unbounded") : fmt::format("{} Mbit/s", master_link_mbit), o.budget, slice_ms,
        max_forwards, no_redirect ? "which serves them" : "which sends them on to a holder it knows of", pack,
        master_free ? ", the master's as nothing" : "");
    fmt::print("{:>9} {:>5} {:>10} {:>6} {:>9} {:>10} {:>10} {:>10} {:>8} {:>8} {:>18} {:>7} {:>4}\n", "scheduler", "N",
               "T(N) s", "E(N)", "imbalance", "results/f", "bricks/f", "control/f", "msgs/f", "master%",
               "mv/cp/master/fwd", "real s", "same");
    std::vector<Row> rows;
    // The one-slave run of the paper's scheduler: T(1), and the frames every other run must equal.
    // It runs twice, the first for the frames and to warm the caches (the first run's handling
    // costs more: page faults, cold caches), the second for T(1).
    std::vector<std::vector<char>> reference;
    run(paper_scheduler(), 1, o, vol, job, reference);
    const double t1 = run(paper_scheduler(), 1, o, vol, job, reference).frames_s;
    std::ofstream stats_out;
    if (!frame_stats.empty()) {
      stats_out.open(frame_stats);
      if (!stats_out) throw std::runtime_error("--frame-stats: cannot write " + frame_stats);
    }
    for (const Scheduler& s : chosen)
      for (int n : counts) {
        Row r = run(s, n, o, vol, job, reference, stats_out.is_open() ? &stats_out : nullptr);
        r.efficiency = t1 / (n * r.frames_s);
        fmt::print(
            "{:>9} {:>5} {:>10.4f} {:>6.3f} {:>9.3f} {:>10.0f} {:>10.0f} {:>10.0f} {:>8.0f} {:>7.1f}% {:>18} "
            "{:>7.1f} {:>4}\n",
            r.scheduler, r.slaves, r.frames_s, r.efficiency, r.imbalance, r.result_bytes, r.brick_bytes,
            r.control_bytes, r.messages, 100 * r.master_busy,
            fmt::format("{:.0f}/{:.0f}/{:.0f}/{:.0f}", r.moved, r.copied, r.from_master, r.forwarded), r.real_s,
            r.identical ? "yes" : "NO");
        fmt::print("{:>17} the master's busiest, ms a frame: {}\n", "", r.master_costs);
        std::fflush(stdout);
        rows.push_back(r);
      }
    if (!csv.empty()) {
      std::ofstream out(csv);
      out << "scheduler,slaves,frames_s,efficiency,imbalance,result_bytes_per_frame,brick_bytes_per_frame,"
             "control_bytes_per_frame,messages_per_frame,master_busy_share,bricks_moved,bricks_copied,"
             "bricks_from_master,requests_forwarded,identical\n";
      for (const Row& r : rows)
        out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.scheduler, r.slaves, r.frames_s,
                           r.efficiency, r.imbalance, r.result_bytes, r.brick_bytes, r.control_bytes, r.messages,
                           r.master_busy, r.moved, r.copied, r.from_master, r.forwarded, r.identical ? 1 : 0);
    }
    if (!svg.empty())
      write_svg(svg, rows,
                fmt::format("E(N), {} {}x{}, {} frames, links {:g} Mbit/s, the master's {:g}",
                            std::filesystem::path(volume).stem().string(), w, h, frames, link_mbit, master_link_mbit));
    const bool all_same = std::all_of(rows.begin(), rows.end(), [](const Row& r) { return r.identical; });
    if (!all_same) fmt::print(stderr, "bench/scale: some run's frames differ from the one-slave run's\n");
    return all_same ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench/scale: {}\n", e.what());
    return 1;
  }
}
