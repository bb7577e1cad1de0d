#include "accuracy_report.h"

#include <cmath>
#include <cstdio>

namespace vrc::cli {

namespace {

double samples_per_s(const SweepRow& r) { return r.time_s > 0.0 ? static_cast<double>(r.samples) / r.time_s : 0.0; }

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

nlohmann::json psnr_json(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

std::string accuracy_csv(const std::vector<SweepRow>& rows) {
  std::string out =
      "shading,step_voxels,step_mm,early_termination,skip_empty,preintegrate,default,pareto,time_s,cpu_s,samples_per_s,"
      "samples,setup_s,rmse_float,psnr_float,max_abs_float,rmse_8bit,psnr_8bit,max_abs_8bit\n";
  for (const auto& r : rows) {
    const auto& p = r.point;
    const auto& e = r.error;
    for (const std::string& f :
         {std::string(p.shading ? "on" : "off"), number(p.step_voxels), number(r.step_mm), number(p.early_termination),
          std::string(p.skip_empty ? "on" : "off"), std::string(p.preintegrate ? "on" : "off"),
          std::string(r.is_default ? "yes" : "no"), std::string(r.pareto ? "yes" : "no"), number(r.time_s),
          number(r.cpu_s), number(samples_per_s(r)), std::to_string(r.samples), number(r.setup_s),
          number(e.linear.rmse), number(e.linear.psnr), number(e.linear.max_abs), number(e.eight.rmse),
          number(e.eight.psnr), number(e.eight.max_abs)})
      out += f + ',';
    out.back() = '\n';
  }
  return out;
}

nlohmann::json accuracy_rows_json(const std::vector<SweepRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) {
    const auto& p = r.point;
    const auto& e = r.error;
    out.push_back(
        {{"label", point_label(p)},
         {"shading", p.shading},
         {"step_voxels", p.step_voxels},
         {"step_mm", r.step_mm},
         {"early_termination", p.early_termination},
         {"skip_empty", p.skip_empty},
         {"preintegrate", p.preintegrate},
         {"default", r.is_default},
         {"pareto", r.pareto},
         {"time_s", r.time_s},
         {"times_s", r.times_s},
         {"cpu_s", r.cpu_s},
         {"cpu_times_s", r.cpu_times_s},
         {"samples_per_s", samples_per_s(r)},
         {"samples", r.samples},
         {"setup_s", r.setup_s},
         {"float", {{"rmse", e.linear.rmse}, {"psnr_db", psnr_json(e.linear.psnr)}, {"max_abs", e.linear.max_abs}}},
         {"8bit", {{"rmse", e.eight.rmse}, {"psnr_db", psnr_json(e.eight.psnr)}, {"max_abs", e.eight.max_abs}}}});
  }
  return out;
}

std::string accuracy_text_table(const std::vector<SweepRow>& rows) {
  std::string out = "shading  settings               wall ms   CPU ms  Msamples/s  RMSE float  PSNR 8-bit  max 8-bit\n";
  for (const auto& r : rows) {
    char line[200];
    std::snprintf(line, sizeof line, "%-8s %-22s %7.1f %8.1f %11.1f %11.5f %11.2f %10.0f  %s%s\n",
                  r.point.shading ? "on" : "off", point_label(r.point).c_str(), 1e3 * r.time_s, 1e3 * r.cpu_s,
                  1e-6 * samples_per_s(r), r.error.linear.rmse, r.error.eight.psnr, r.error.eight.max_abs,
                  r.pareto ? "pareto" : "", r.is_default ? (r.pareto ? ", default" : "default") : "");
    out += line;
  }
  return out;
}

}  // namespace vrc::cli
