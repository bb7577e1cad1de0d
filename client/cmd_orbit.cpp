#include "cmd_orbit.h"

#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "common/image/exr_write.h"
#include "common/image/video_write.h"
#include "common/render/invisible_volume.h"
#include "curve_flags.h"
#include "endpoint_flag.h"
#include "frame_files.h"
#include "interrupt.h"
#include "local_cluster.h"
#include "master_session.h"
#include "orbit_client.h"
#include "orbit_flags.h"
#include "orbit_page.h"
#include "orbit_report.h"
#include "progress_line.h"
#include "proto/convert.h"
#include "render_options.h"

namespace vrc::cli {

namespace {

// Frame 1's statistics say how much of the volume the transfer function hides.
// They come from the master: anything not of the expected shape is passed over.
void warn_if_invisible(const nlohmann::json& stats) {
  const auto values = stats.find("volume_values");
  const auto transparent = stats.find("bricks_transparent"), bricks = stats.find("bricks");
  if (values == stats.end() || !values->is_array() || values->size() != 2 || !(*values)[0].is_number() ||
      !(*values)[1].is_number() || transparent == stats.end() || !transparent->is_number_unsigned() ||
      bricks == stats.end() || !bricks->is_number_unsigned())
    return;
  const std::string w = invisible_volume_warning(transparent->get<std::uint32_t>(), bricks->get<std::uint32_t>(),
                                                 BrickRange{(*values)[0].get<float>(), (*values)[1].get<float>()});
  if (!w.empty()) spdlog::warn("{}", w);
}

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kPollSlice_s = 0.2;  // how often signals and children are looked at
// A master not reached by then is reported: the connection is refused, or leads nowhere.
constexpr double kReachWithin_s = 5.0;

struct OrbitCommand {
  RenderOptions opt;
  OrbitFlags frames;
  std::string master;
  CurveFlags curve;
  int local = 0;
  std::uint32_t processes = 40, limit = 10;
  std::string daemon_log_level = "info";
  double timeout_s = 60.0;
  bool exr = false;
  std::string out;
  bool overwrite = false;
  std::vector<std::pair<std::string, CLI::Option*>> unsupported;  // RenderOptions flags orbit cannot honour (hidden)

  void check() const;
  PixelFormat pixel_format() const { return exr ? PixelFormat::RgbaF32 : opt.png_format(); }
  proto::SubmitJob job() const;
  void run() const;
};

void OrbitCommand::check() const {
  for (const auto& [n, o] : unsupported)
    if (o->count() > 0) {
      throw CLI::ValidationError(n,
                                 "vrc orbit cannot send raw volumes: the master loads a volume by its file type; "
                                 "give it an NRRD header (.nhdr) that points at the raw data");
    }
  if (master.empty() == (local == 0))
    throw CLI::ValidationError("--master", "give exactly one of --master and --local");
  if (opt.auto_tf() && (opt.window || opt.level))
    throw CLI::ValidationError("--window",
                               "with --tf auto the master picks the transfer function from the volume; "
                               "name one with --tf to window it");
  frames.check(opt.orbit.azimuth_deg);
  frames.check_video(opt.width, opt.height, !opt.transparent());
}

proto::SubmitJob OrbitCommand::job() const {
  proto::SubmitJob j;
  // The path as the master sees it: ours made absolute for our own master
  // (started with --data-root /), else as given, relative to its data root.
  j.volume = local > 0 ? fs::absolute(opt.volume).lexically_normal().string() : opt.volume;
  j.series = opt.series;
  // auto: the master picks, from the volume it loads (SubmitJob::tf_json empty).
  j.tf_json = opt.auto_tf() ? std::string() : to_json(opt.load_tf(nullptr)).dump();
  j.settings = proto::to_msg(opt.settings);
  j.width = static_cast<std::uint32_t>(opt.width);
  j.height = static_cast<std::uint32_t>(opt.height);
  j.brick_size = opt.brick_size;
  j.up_axis = proto::to_msg(opt.orbit.up_axis);
  j.elevation_deg = opt.orbit.elevation_deg;
  j.fit_visible = opt.fit_visible();
  j.distance = opt.orbit.distance;
  j.fov_deg = opt.orbit.fov_deg;
  j.orthographic = opt.orbit.projection == Projection::Orthographic ? 1 : 0;
  j.azimuths_deg = frames.list(opt.orbit.azimuth_deg);
  if (const std::optional<Camera> c = opt.explicit_camera()) {
    j.explicit_camera = true;
    j.eye = proto::to_msg(c->eye);
    j.center = proto::to_msg(c->center);
    j.up = proto::to_msg(c->up);
  }
  // PNGs alone need only the 8-bit colours: the slaves send those.
  j.pixel_format = static_cast<std::uint8_t>(pixel_format());
  return j;
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The frames written so far, for messages that must say how far the job got.
struct Written {
  std::vector<int> frames;
  fs::path dir;

  std::string text() const {
    return frames.empty() ? "no frames written" : "frames written: " + frame_list(frames) + " in " + dir.string();
  }
};

void OrbitCommand::run() const {
  const proto::SubmitJob spec = job();  // loads the transfer function: a bad one fails before anything starts
  const std::optional<ClientCurve> keys = curve.load();
  if (exr) require_exr_module();
  const fs::path dir = out;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
  // An earlier job's frames would stay beside this one's, of another size or count.
  if (const std::vector<fs::path> old = job_files_in(dir); !old.empty()) {
    if (!overwrite)
      throw std::runtime_error(
          fmt::format("{} holds {} files of an earlier job ({} ... {}): give --overwrite to "
                      "remove them first, or another --out",
                      dir.string(), old.size(), old.front().filename().string(), old.back().filename().string()));
    for (const fs::path& p : old)
      if (!fs::remove(p, ec) && ec)
        throw std::runtime_error(fmt::format("--overwrite: cannot remove {}: {}", p.string(), ec.message()));
  }
  // The video takes the frames as they are written; on failure what is in it plays.
  std::optional<VideoWriter> video;
  if (!frames.video.empty()) video.emplace(frames.video, opt.width, opt.height, frames.fps);
  install_interrupt_handlers();

  std::unique_ptr<LocalCluster> cluster;
  std::string endpoint = master;
  const bool tty = ::isatty(2) == 1;
  ProgressLine progress(static_cast<int>(spec.azimuths_deg.size()), tty);
  OrbitReport report;
  report.volume = spec.volume;
  report.width = opt.width;
  report.height = opt.height;
  report.settings = settings_of(spec);
  Written written{{}, dir};
  std::unique_ptr<MasterSession> session;
  std::unique_ptr<OrbitClient> client;
  const Clock::time_point t0 = Clock::now();
  const auto now = [&] { return seconds_since(t0); };
  std::optional<double> submitted;
  auto finish_report = [&](const std::string& error) {
    if (client && client->job()) report.job = *client->job();
    report.total_s = now() - *submitted;
    report.error = error;
    report.write((dir / "stats.json").string());
    try {
      write_orbit_page(dir);
    } catch (const std::exception& e) {
      spdlog::warn("no report.html: {}", e.what());  // the frames and stats.json are what matter
    }
  };
  auto flush = [&] {
    for (const proto::Message& m : client->take_outbox()) session->send(m);
  };
  // A client that leaves mid-job (error, Ctrl-C) cancels it: the cluster
  // does not go on rendering for nobody.
  auto cancel_job = [&] {
    if (!client || !session || !client->cancel()) return false;
    session->leave();
    flush();
    return true;
  };
  // A frame the core handed out: its files, its statistics, the progress line.
  auto write_frame = [&](const DeliveredFrame& d) {
    // The marker needs the frame's orientation only, known here without the volume.
    std::optional<Camera> marker;
    if (opt.orientation_marker) {
      OrbitSpec o = opt.orbit;
      o.azimuth_deg = spec.azimuths_deg[d.frame - 1];
      marker = orbit_orientation(o);
    }
    const FrameFiles files = write_frame_files(dir, d, pixel_format(), marker ? &*marker : nullptr, opt.png_format());
    if (video) video->add(frame_rgb8(d, pixel_format(), marker ? &*marker : nullptr).data());
    nlohmann::json stats = nlohmann::json::parse(d.stats_json, nullptr, false);
    if (stats.is_discarded() || !stats.is_object())
      stats = nlohmann::json{{"frame", d.frame}, {"stats_unreadable", d.stats_json}};
    stats["files"] = {{"frame", files.frame}, {"ownership", files.ownership}, {"weights", files.weights}};
    if (!files.exr.empty()) stats["files"]["exr"] = files.exr;
    stats["weights_max"] = files.weights_max;
    const double wall = stats.value("wall_s", 0.0);
    if (d.frame == 1) warn_if_invisible(stats);
    report.frames.push_back(std::move(stats));
    written.frames.push_back(static_cast<int>(d.frame));
    progress.frame_done(static_cast<int>(d.frame), wall, files.frame);
  };

  try {
    if (local > 0) {
      LocalClusterSpec cs;
      cs.slaves = local;
      cs.processes = processes;
      cs.minimum_cooperate_limit = limit;
      cs.brick_size = opt.brick_size;
      cs.preload = spec.volume;
      cs.log_dir = dir / "logs";
      cs.log_level = daemon_log_level;
      cs.master_bin = find_daemon("vrc-master", "VRC_MASTER_BIN", "master");
      cs.slave_bin = find_daemon("vrc-slave", "VRC_SLAVE_BIN", "slave");
      progress.status(fmt::format("starting a master and {} on loopback (logs in {})", plural(local, "slave"),
                                  cs.log_dir.string()));
      cluster = std::make_unique<LocalCluster>(cs, [] { return interrupt_signal() != 0; });
      throw_if_interrupted();
      endpoint = cluster->master_endpoint();
    }
    report.master = endpoint;

    session = std::make_unique<MasterSession>(endpoint, keys);
    client = std::make_unique<OrbitClient>(spec, OrbitClientOptions{endpoint, timeout_s, keys.has_value()});
    submitted = now();
    client->start(*submitted);
    for (;;) {
      flush();
      for (OrbitClient::Event& ev : client->take_events()) {
        if (const auto* s = std::get_if<OrbitClient::Status>(&ev)) progress.status(s->text);
        if (const auto* f = std::get_if<OrbitClient::Frame>(&ev)) write_frame(f->frame);
        if (const auto* f = std::get_if<OrbitClient::Failed>(&ev)) {
          if (!f->report) throw std::runtime_error(f->why);
          const std::string why = f->why + "; " + written.text();
          finish_report(why);
          throw std::runtime_error(why);
        }
        if (std::holds_alternative<OrbitClient::Done>(ev)) {
          finish_report({});
          if (video) video->close();
          progress.finish();
          if (cluster) cluster->stop();
          std::fputs(report.table().c_str(), stdout);
          std::fprintf(stdout, "\nwrote %s%s, their ownership and weight images and stats.json to %s\n",
                       plural(client->total(), "frame").c_str(), exr ? " (PNG and EXR)" : "", dir.c_str());
          if (video) std::fprintf(stdout, "wrote %s (%d frames a second)\n", frames.video.c_str(), frames.fps);
          std::fflush(stdout);
          return;
        }
      }
      throw_if_interrupted();
      if (cluster)
        if (const std::string dead = cluster->check_alive(); !dead.empty()) {
          const std::string why = dead + "; " + written.text();
          finish_report(why);
          throw std::runtime_error(why);
        }
      // A master that is not there (nothing listens, no route, a wrong
      // port) is told in seconds: a refused connection is retried silently.
      if (!session->reached() && !client->job() && now() - *submitted >= kReachWithin_s)
        throw std::runtime_error(fmt::format(
            "cannot reach the master at {}: no connection within {:g} s ({} attempts refused or failed): is it "
            "running, and is the endpoint right (tcp://HOST:PORT)?",
            endpoint, kReachWithin_s, session->connect_retries()));
      const double wait_s = std::clamp(client->next_wakeup() - now(), 0.0, kPollSlice_s);
      std::optional<proto::Message> msg = session->next(std::chrono::milliseconds(static_cast<int>(wait_s * 1000)));
      if (msg) client->handle(now(), std::move(*msg));
      client->tick(now());
    }
  } catch (const Interrupted& e) {
    progress.finish();
    const bool cancelled = cancel_job();
    if (client && client->job()) finish_report(fmt::format("interrupted by signal {}", e.signal));
    std::fprintf(stderr, "vrc: interrupted%s%s; %s\n",
                 cancelled ? fmt::format(", job {} cancelled", *client->job()).c_str() : "",
                 cluster ? ", stopping the local cluster" : "", written.text().c_str());
    session.reset();
    cluster.reset();
    throw CLI::RuntimeError(128 + e.signal);
  } catch (...) {
    progress.finish();
    cancel_job();
    throw;
  }
}

}  // namespace

void add_orbit_command(CLI::App& app) {
  auto cmd = std::make_shared<OrbitCommand>();
  CLI::App* sub = app.add_subcommand(
      "orbit", "Render an orbit on a cluster: submit it to a master (--master), or start one on loopback (--local N)");
  cmd->opt.add_to(*sub);
  sub->get_option("volume")->description(
      "Volume file (.nrrd .nhdr .mhd .mha .nii .nii.gz). With --master: the path on the master, relative to its "
      "data root; with --local: a path here");
  sub->get_option("--azimuth")
      ->description("Azimuth of the first frame in degrees (0 looks from the patient's front, 90 from the left)");
  for (const char* name : {"--raw-dims", "--raw-type", "--raw-spacing", "--raw-big-endian", "--raw-skip"}) {
    CLI::Option* o = sub->get_option(name);
    o->group("");  // hidden: check() explains why orbit refuses them
    cmd->unsupported.emplace_back(name, o);
  }

  cmd->frames.add_to(*sub, true);

  auto* master =
      sub->add_option("--master", cmd->master, "Submit to this master, e.g. tcp://HOST:5555")->check(check_endpoint);
  auto* local = sub->add_option("--local", cmd->local,
                                "Start a master and N slaves on free loopback ports for this job, and stop them after")
                    ->check(CLI::Range(1u, proto::kMaxFrameSlaves))
                    ->excludes(master);
  cmd->curve.add_to(*sub, master);
  sub->add_option("--processes", cmd->processes, "With --local: Number_Of_Processes (ray processes per slave)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000))
      ->needs(local);
  sub->add_option("--limit", cmd->limit,
                  "With --local: Minimum_Cooperate_Limit (a slave with fewer pixels left refuses help)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 30))
      ->needs(local);
  sub->add_option("--log-level", cmd->daemon_log_level, "With --local: the daemons' log level")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}))
      ->needs(local);
  sub->add_option("--timeout", cmd->timeout_s,
                  "Fail if the master accepts no job, or then delivers no frame, for this many seconds (longer than "
                  "the slowest frame); time queued behind other jobs does not count. A master that goes away is "
                  "noticed sooner, by its heartbeats, and one that cannot be reached at all after 5 s")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1e7));
  sub->add_flag("--exr", cmd->exr,
                "Also write frame_NNNN.exr (float RGBA; the slaves then send float colours, 16 bytes a pixel "
                "instead of 3)");
  sub->add_option("--out", cmd->out, "Output folder")->required();
  sub->add_flag("--overwrite", cmd->overwrite,
                "Remove an earlier job's frame, ownership and weight images and stats.json from --out first "
                "(without it, such a folder is refused)");
  sub->footer(
      "Writes, in --out: frame_NNNN.png (the bytes `vrc render` writes for that frame's camera), ownership_NNNN.png\n"
      "(each pixel coloured by the position of the slave that computed it), weights_NNNN.png (pixel cost, darker\n"
      "is costlier), with --exr frame_NNNN.exr, stats.json (the master's statistics of every frame; also written,\n"
      "with \"error\", when a job fails or is interrupted), report.html (the frames as a player, their legends,\n"
      "plots and Table 1; `vrc report OUT_DIR` writes it again) and, with --local, logs/master.log and\n"
      "logs/slave-K.log; with --video, the video where it says.\n"
      "Prints Table 1 (pixels assigned and computed per slave and frame, and the frame times) on stdout when the\n"
      "job is done.\n"
      "vrc and the master heartbeat each other while the job runs: if the master goes quiet for its liveness\n"
      "(3 heartbeats of 1 s by default), vrc fails naming the frames written; if vrc goes quiet or leaves (an\n"
      "error, Ctrl-C, a kill), the master cancels the job and frees its slaves.\n"
      "Exit status: 0 done; 1 rejected, failed, timed out, the master gone or a daemon died; 128+N on signal N\n"
      "(130: Ctrl-C, which cancels the job and stops a --local cluster).");
  sub->callback([cmd] {
    cmd->opt.finish();
    cmd->check();
    // The client's own log lines go to stderr: stdout carries the table.
    spdlog::set_default_logger(spdlog::stderr_color_mt("vrc-orbit"));
    cmd->run();
  });
}

}  // namespace vrc::cli
