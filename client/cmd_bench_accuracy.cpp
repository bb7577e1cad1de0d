#include "cmd_bench_accuracy.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>

#include "accuracy_plot.h"
#include "accuracy_report.h"
#include "accuracy_sweep.h"
#include "common/image/image_write.h"
#include "common/render/reference_render.h"
#include "render_options.h"
#include "text_file.h"

namespace vrc::cli {

namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct BenchAccuracyCommand {
  RenderOptions opt;
  SweepSpec spec;
  std::string out = "out/bench-accuracy";
  int runs = 5;
  int threads = 1;
  int reference_threads = 0;
  double reference_step = 1.0 / 16.0;
  bool check_reference = true;

  void run() const;
};

void BenchAccuracyCommand::run() const {
  Volume voxels = opt.load_voxels();
  const BrickedVolume vol = make_bricks(Volume(voxels), opt.brick_size);
  std::string chosen_tf;
  const TransferFunction tf = opt.load_tf(&vol.intensity, &chosen_tf);
  if (!chosen_tf.empty()) fmt::print(stderr, "vrc bench accuracy: {}\n", chosen_tf);
  if (tf.blend != Blend::Composite)
    throw CLI::ValidationError("--tf", "'" + opt.tf + "' blends by " + std::string(blend_name(tf.blend)) +
                                           ": the bench measures composite rendering only");
  fs::create_directories(out);
  const VolumeMeta& meta = vol.meta;
  const double voxel_mm = std::min({meta.spacing.x, meta.spacing.y, meta.spacing.z});
  const Camera cam = opt.camera(meta, opt.orbit.azimuth_deg, tf);
  auto path = [&](const std::string& name) { return (fs::path(out) / name).string(); };

  // The references, one per shading setting: converged, in double, no early termination, no skipping.
  nlohmann::json ref_json = nlohmann::json::array();
  Image reference[2];  // [shading]
  for (bool shading : {true, false}) {
    auto render_reference = [&](double step_voxels) {
      RenderSettings s = opt.settings;
      s.step_mm = step_voxels * voxel_mm;
      s.early_termination = 1.0;
      s.skip_empty = false;
      s.preintegrate = false;
      s.shading.enabled = shading;
      const FrameSetup f(meta, tf, s, cam, opt.width, opt.height);
      return reference_render(f, voxels, reference_threads);
    };
    const auto t0 = std::chrono::steady_clock::now();
    Image& ref = reference[shading];
    ref = render_reference(reference_step);
    const double ref_s = seconds_since(t0);
    const std::string name = shading ? "reference_shading_on.png" : "reference_shading_off.png";
    write_color_image(path(name), ref);
    nlohmann::json j{{"shading", shading},
                     {"step_voxels", reference_step},
                     {"step_mm", reference_step * voxel_mm},
                     {"time_s", ref_s},
                     {"image", name}};
    spdlog::info("bench accuracy: reference, shading {}, step {} voxels: {:.1f} s", shading ? "on" : "off",
                 reference_step, ref_s);
    if (check_reference) {
      // How converged the reference is: the same integrator at twice the step, against it.
      const ImageError e = image_error(render_reference(2.0 * reference_step), ref);
      j["check"] = {{"step_voxels", 2.0 * reference_step},
                    {"rmse_float", e.linear.rmse},
                    {"max_abs_float", e.linear.max_abs},
                    {"max_abs_8bit", e.eight.max_abs}};
      spdlog::info("bench accuracy: reference, shading {}, step {} voxels against it: RMSE {:.3g}, max {:.3g}",
                   shading ? "on" : "off", 2.0 * reference_step, e.linear.rmse, e.linear.max_abs);
    }
    ref_json.push_back(j);
  }
  voxels = Volume{};  // the sweep needs only the bricks

  const std::vector<SweepPoint> points = sweep_points(spec);
  std::vector<SweepRow> rows;
  for (std::size_t k = 0; k < points.size(); ++k) {
    SweepRow row;
    row.point = points[k];
    row.is_default = points[k] == default_point();
    const RenderSettings s = settings_of(points[k], opt.settings, voxel_mm);
    const auto t_setup = std::chrono::steady_clock::now();
    const FrameSetup f(meta, tf, s, cam, opt.width, opt.height);
    row.setup_s = seconds_since(t_setup);
    row.step_mm = f.step_mm;
    RenderCounters counters;
    Image img = render_image(f, vol.bricks, threads, &counters);  // warm-up
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      img = render_image(f, vol.bricks, threads, &counters);
      row.cpu_times_s.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
      row.times_s.push_back(seconds_since(t0));
    }
    row.time_s = median(row.times_s);
    row.cpu_s = median(row.cpu_times_s);
    row.samples = counters.samples;
    row.error = image_error(img, reference[points[k].shading]);
    spdlog::info("bench accuracy: {}/{} shading {}, {}: {:.4f} s ({:.4f} s CPU), RMSE {:.5f}, max 8-bit {}", k + 1,
                 points.size(), points[k].shading ? "on" : "off", point_label(points[k]), row.time_s, row.cpu_s,
                 row.error.linear.rmse, row.error.eight.max_abs);
    rows.push_back(std::move(row));
  }
  mark_pareto(rows);

  nlohmann::json report{{"volume", opt.volume},
                        {"transfer_function", tf.name},
                        {"image", {{"width", opt.width}, {"height", opt.height}}},
                        {"camera", to_json(cam)},
                        {"voxel_mm", voxel_mm},
                        {"threads", threads},
                        {"runs", runs},
                        {"reference", ref_json},
                        {"rows", accuracy_rows_json(rows)}};
  for (const auto& r : rows)
    if (r.is_default)
      report[r.point.shading ? "default_on_front_shading_on" : "default_on_front_shading_off"] = r.pareto;
  write_text_file(path("accuracy.json"), report.dump(2) + '\n');
  write_text_file(path("accuracy.csv"), accuracy_csv(rows));
  char title[512];
  std::snprintf(title, sizeof title, "vrc bench accuracy: %s, %s, %dx%d, %d thread%s",
                fs::path(opt.volume).filename().string().c_str(), tf.name.c_str(), opt.width, opt.height, threads,
                threads == 1 ? "" : "s");
  write_text_file(path("accuracy.svg"), accuracy_svg(rows, title));
  std::fputs(accuracy_text_table(rows).c_str(), stdout);
  for (const auto& r : rows)
    if (r.is_default)
      std::printf("default (shading %s): %s the Pareto front\n", r.point.shading ? "on" : "off",
                  r.pareto ? "on" : "NOT on");
  std::printf("wrote %s, %s, %s\n", path("accuracy.csv").c_str(), path("accuracy.json").c_str(),
              path("accuracy.svg").c_str());
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  auto cmd = std::make_shared<BenchAccuracyCommand>();
  cmd->opt.size = "256x256";
  CLI::App* sub = bench->add_subcommand(
      "accuracy", "Error against render time: a converged reference, then a sweep of sampling settings");
  cmd->opt.add_scene_options(*sub);
  sub->add_option("--steps", cmd->spec.steps_voxels,
                  "Steps of the sweep, in voxels (multiples of the smallest spacing)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 64.0));
  sub->add_option("--erts", cmd->spec.early_terminations, "Early-termination thresholds of the sweep (1: off)")
      ->capture_default_str()
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--runs", cmd->runs, "Timed renders per setting, after a warm-up; the medians are reported")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  sub->add_option("--threads", cmd->threads, "Threads of the timed renders (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--reference-threads", cmd->reference_threads, "Threads of the reference (0: all cores)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--reference-step", cmd->reference_step, "The reference's step, in voxels")
      ->capture_default_str()
      ->check(CLI::Range(1e-4, 1.0));
  sub->add_flag("!--no-reference-check", cmd->check_reference,
                "Do not render the reference again at twice its step to show how converged it is");
  sub->add_option("--out", cmd->out, "Output folder")->capture_default_str();
  sub->footer(
      "The reference is a separate integrator in double precision (common/render/reference_render.h): no tables, no\n"
      "early termination, no skipping, the transfer function integrated exactly along each step (the value taken\n"
      "as linear over it); one for shading on and one for off, and again at twice its step to show how far it is\n"
      "converged. The sweep, for shading on and off: every --steps step with pre-integration off and on, every\n"
      "--erts threshold and skipping off at vrc's default step (0.5 voxels); the rest is vrc's defaults. Errors are\n"
      "over the R, G, B of every pixel against the reference of the same shading, for the float and the 8-bit\n"
      "output. Times are medians of --runs renders, wall and CPU; the Pareto front is taken on CPU time, which\n"
      "other processes' load does not inflate.\n"
      "Writes, in --out: accuracy.csv, accuracy.json (also the references' times and convergence check),\n"
      "accuracy.svg (RMSE against CPU time; Pareto-optimal settings filled and joined, vrc's default ringed) and\n"
      "reference_shading_on.png / _off.png. Prints the table and whether vrc's default is on the front.");
  sub->callback([cmd] {
    cmd->opt.finish();
    spdlog::set_default_logger(spdlog::stderr_color_mt("vrc-bench"));
    cmd->run();
  });
}

}  // namespace vrc::cli
