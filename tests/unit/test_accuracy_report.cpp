// What `vrc bench accuracy` computes around the renders: the sweep, the
// error figures, the Pareto front and the files it writes.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "accuracy_plot.h"
#include "accuracy_report.h"
#include "accuracy_sweep.h"
#include "image_error.h"

using namespace vrc;
using namespace vrc::cli;

namespace {

Image image(std::vector<PixelColor> px) {
  Image img;
  img.width = static_cast<int>(px.size());
  img.height = 1;
  img.pixels = std::move(px);
  return img;
}

SweepRow row(bool shading, double step, double time_s, double rmse) {
  SweepRow r;
  r.point.shading = shading;
  r.point.step_voxels = step;
  r.time_s = 2.0 * time_s;  // wall time does not rank: CPU time does
  r.cpu_s = time_s;
  r.error.linear.rmse = rmse;
  r.error.linear.psnr = rmse > 0 ? -20.0 * std::log10(rmse) : std::numeric_limits<double>::infinity();
  return r;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("the sweep has every point once and vrc's default once per shading") {
  const std::vector<SweepPoint> pts = sweep_points(SweepSpec{});
  // Per shading: 5 steps x pre-integration off/on, 5 thresholds (0.99 at 0.5 v is already there), skipping off.
  CHECK(pts.size() == 2 * (10 + 4 + 1));
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = i + 1; j < pts.size(); ++j) CHECK_FALSE(pts[i] == pts[j]);
  for (bool shading : {true, false}) {
    SweepPoint d = default_point();
    d.shading = shading;
    CHECK(std::count(pts.begin(), pts.end(), d) == 1);
  }
  const SweepPoint d = default_point();
  const RenderSettings defaults;
  CHECK(settings_of(d, defaults, 0.8).step_mm == doctest::Approx(effective_step(defaults, VolumeMeta{}) * 0.8));
  CHECK(d.early_termination == defaults.early_termination);
  CHECK(point_label(d) == "0.5 v");
  SweepPoint q = d;
  q.preintegrate = true;
  q.early_termination = 0.9;
  q.skip_empty = false;
  q.step_voxels = 2;
  CHECK(point_label(q) == "2 v pre ert 0.9 no skip");
}

TEST_CASE("errors over the colour channels, float and 8-bit") {
  const Image ref = image({{0.5f, 0.5f, 0.5f, 1.0f}, {0.0f, 0.0f, 0.0f, 0.0f}});
  const Image img = image({{0.5f, 0.5f, 0.5f, 0.3f}, {0.1f, 0.0f, 0.0f, 0.9f}});  // alpha is not compared
  const ImageError e = image_error(img, ref);
  CHECK(e.linear.rmse == doctest::Approx(std::sqrt(0.01 / 6.0)));
  CHECK(e.linear.max_abs == doctest::Approx(0.1));
  CHECK(e.linear.psnr == doctest::Approx(20.0 * std::log10(1.0 / std::sqrt(0.01 / 6.0))));
  CHECK(e.eight.max_abs == 26.0);  // 0.1 -> 26 (rounded), 0 -> 0
  CHECK(e.eight.rmse == doctest::Approx(26.0 / std::sqrt(6.0)));
  const ImageError same = image_error(ref, ref);
  CHECK(same.linear.rmse == 0.0);
  CHECK(std::isinf(same.linear.psnr));
  CHECK_THROWS(image_error(image({{0, 0, 0, 0}}), ref));
}

TEST_CASE("the Pareto front is taken per shading setting on time and float RMSE") {
  std::vector<SweepRow> rows{row(true, 4, 1.0, 0.1), row(true, 2, 2.0, 0.05), row(true, 1, 2.5, 0.08),
                             row(true, 8, 0.5, 0.5), row(true, 3, 2.0, 0.05), row(false, 4, 3.0, 0.2),
                             row(false, 2, 3.5, 0.3)};
  mark_pareto(rows);
  CHECK(rows[0].pareto);
  CHECK(rows[1].pareto);
  CHECK_FALSE(rows[2].pareto);  // beaten by rows[1] in both
  CHECK(rows[3].pareto);
  CHECK(rows[4].pareto);  // a tie in both beats neither
  CHECK(rows[5].pareto);  // shading off is its own front: rows[0] does not count
  CHECK_FALSE(rows[6].pareto);
}

TEST_CASE("the CSV, JSON and SVG carry every row") {
  std::vector<SweepRow> rows{row(true, 1, 0.02, 0.01), row(false, 0.5, 0.04, 0.0)};
  rows[0].is_default = true;
  rows[1].samples = 1000;
  mark_pareto(rows);
  const std::string csv = accuracy_csv(rows);
  std::istringstream lines(csv);
  std::string header, first, second, extra;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  CHECK_FALSE(std::getline(lines, extra));
  CHECK(header.rfind("shading,step_voxels,", 0) == 0);
  CHECK(count(header, ",") == count(first, ","));
  CHECK(first.rfind("on,1,", 0) == 0);
  CHECK(first.find(",yes,yes,") != std::string::npos);  // default, Pareto
  CHECK(second.find(",inf,") != std::string::npos);     // a zero RMSE has an infinite PSNR
  const nlohmann::json j = accuracy_rows_json(rows);
  REQUIRE(j.size() == 2);
  CHECK(j[1]["float"]["psnr_db"].is_null());
  CHECK(j[1]["samples_per_s"] == doctest::Approx(1000 / 0.08));  // over wall time
  CHECK(j[0]["default"] == true);

  const std::string svg = accuracy_svg(rows, "a & b");
  CHECK(svg.rfind("<svg", 0) == 0);
  CHECK(svg.find("</svg>") == svg.size() - 7);
  CHECK(svg.find("a &amp; b") != std::string::npos);
  CHECK(count(svg, "<title>") == rows.size());  // one marker per row
  CHECK(count(svg, ">default<") == 1);
  CHECK(accuracy_text_table(rows).find("pareto, default") != std::string::npos);
}
