#include "cmd_render.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "common/image/image_write.h"
#include "common/image/video_write.h"
#include "common/render/cpu_variant.h"
#include "common/render/invisible_volume.h"
#include "common/render/render_stats.h"
#include "common/system/process_memory.h"
#include "orbit_flags.h"
#include "render_options.h"
#include "text_file.h"

namespace vrc::cli {

namespace {

struct RenderCommand {
  RenderOptions opt;
  int threads = 0;
  int repeat = 1;
  OrbitFlags orbit_flags;
  std::string out = "frame.png";
  std::string stats_path, weights_path;

  void run() const;
};

void write_json(const std::string& path, const nlohmann::json& j) { write_text_file(path, j.dump(2) + '\n'); }

void RenderCommand::run() const {
  // Refuse an unwritable destination before the work, not after it.
  const auto parent = std::filesystem::absolute(out).parent_path();
  const bool orbit = orbit_flags.given();
  if (!orbit && !std::filesystem::is_directory(parent))
    throw std::runtime_error(out + ": folder " + parent.string() + " does not exist");
  if (!orbit) check_color_image_path(out);
  if (!weights_path.empty()) check_png_path(weights_path);
  // A VRC_CPU that cannot be followed is refused here; elsewhere it is a warning.
  if (const CpuChoice& cpu = startup_cpu_choice(); !cpu.problem.empty()) throw std::runtime_error(cpu.problem);
  const auto load_started = std::chrono::steady_clock::now();
  const BrickedVolume vol = opt.load();
  // A dataset of gigabytes takes seconds: say where they went.
  if (const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - load_started).count(); s >= 1.0)
    fmt::print(stderr, "vrc render: loaded {} ({}x{}x{}, {:.0f} MB) in {:.1f} s\n", opt.volume, vol.meta.dims()[0],
               vol.meta.dims()[1], vol.meta.dims()[2], static_cast<double>(vol.meta.voxel_bytes()) / 1e6, s);
  std::string chosen_tf;
  const TransferFunction tf = opt.load_tf(&vol.intensity, &chosen_tf);
  if (orbit) std::filesystem::create_directories(out);
  const std::vector<double> azimuths =
      orbit ? orbit_flags.list(opt.orbit.azimuth_deg) : std::vector{opt.orbit.azimuth_deg};
  const int frames = static_cast<int>(azimuths.size());
  nlohmann::json all = nlohmann::json::array();
  std::optional<VideoWriter> video;
  if (!orbit_flags.video.empty()) video.emplace(orbit_flags.video, opt.width, opt.height, orbit_flags.fps);

  // The frames share all of the setup but the camera (tables, cell masks, clear reach).
  std::unique_ptr<const FrameSetup> last;
  for (int f = 0; f < frames; ++f) {
    const Camera cam = opt.camera(vol.meta, azimuths[static_cast<std::size_t>(f)], tf);
    last = last ? std::make_unique<const FrameSetup>(*last, cam)
                : std::make_unique<const FrameSetup>(vol.meta, tf, opt.settings, cam, opt.width, opt.height);
    const FrameSetup& setup = *last;
    if (f == 0 && !chosen_tf.empty()) fmt::print(stderr, "vrc render: {}\n", chosen_tf);
    if (f == 0)
      if (const std::string w = invisible_volume_warning(
              setup.transparent_bricks(), vol.meta.grid.brick_count(),
              BrickRange{static_cast<float>(vol.intensity.min), static_cast<float>(vol.intensity.max)});
          !w.empty())
        fmt::print(stderr, "vrc render: warning: {}\n", w);
    // With --repeat the first render warms caches and the median of the rest is reported.
    const int runs = repeat > 1 ? repeat + 1 : 1;
    std::vector<double> times;
    Image img;
    RenderCounters counters;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      img = render_image(setup, vol.bricks, threads, &counters);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (runs == 1 || r > 0) times.push_back(s);
    }
    const double t = median(times);
    char name[64];
    std::snprintf(name, sizeof name, "frame_%04d.png", f + 1);
    const std::string image_path = orbit ? (std::filesystem::path(out) / name).string() : out;
    const Camera* marker = opt.orientation_marker ? &setup.camera : nullptr;
    write_color_image(image_path, img, marker, opt.png_format());
    if (video) video->add(png_rgb8(img, marker).data());
    if (!weights_path.empty() || orbit) {
      std::snprintf(name, sizeof name, "weights_%04d.png", f + 1);
      write_weight_image(orbit ? (std::filesystem::path(out) / name).string() : weights_path, img.width, img.height,
                         img.cost);
    }
    nlohmann::json js = frame_stats(setup, counters, img.cost);
    js["frame"] = f + 1;
    js["threads"] = threads > 0 ? threads : default_threads();
    js["cpu_variant"] = cpu_variant_name(ray_cpu_variant());
    js["time_s"] = t;
    js["times_s"] = times;
    js["samples_per_s"] = t > 0 ? static_cast<double>(counters.samples) / t : 0.0;
    js["peak_rss_bytes"] = peak_rss_bytes();
    js["image_file"] = image_path;
    all.push_back(js);
    if (orbit) std::fprintf(stderr, "frame %d/%d  %.3f s  %s\n", f + 1, frames, t, image_path.c_str());
  }
  if (!stats_path.empty()) write_json(stats_path, orbit ? nlohmann::json{{"frames", all}} : all[0]);
  else if (orbit) write_json((std::filesystem::path(out) / "stats.json").string(), nlohmann::json{{"frames", all}});
  if (!orbit) std::fprintf(stderr, "wrote %s (%.3f s)\n", out.c_str(), all[0]["time_s"].get<double>());
  if (video) {
    video->close();
    std::fprintf(stderr, "wrote %s (%d frames at %d a second)\n", orbit_flags.video.c_str(), frames, orbit_flags.fps);
  }
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto cmd = std::make_shared<RenderCommand>();
  CLI::App* sub =
      app.add_subcommand("render", "Render in this process (one frame, or an orbit with --frames or --azimuths)");
  cmd->opt.add_to(*sub);
  sub->add_option("--threads", cmd->threads, "Threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--repeat", cmd->repeat,
                  "Render each frame this many times and report the median time; above 1, after one more, untimed, "
                  "warm-up render")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  // --orbit-frames: its name before render and orbit shared their orbit flags.
  cmd->orbit_flags.add_to(*sub, false, "--frames,--orbit-frames");
  sub->add_option("--out", cmd->out, "Output image (.png or .exr); with --frames or --azimuths, a folder")
      ->capture_default_str();
  sub->add_option("--stats", cmd->stats_path, "Write statistics as JSON to this file");
  sub->add_option("--weights", cmd->weights_path, "Write per-pixel cost as a grey PNG (.png; darker: costlier)");
  sub->callback([cmd] {
    cmd->opt.finish();
    cmd->orbit_flags.check(cmd->opt.orbit.azimuth_deg);
    cmd->orbit_flags.check_video(cmd->opt.width, cmd->opt.height, !cmd->opt.transparent());
    cmd->run();
  });
}

}  // namespace vrc::cli
