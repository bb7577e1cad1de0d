#include "accuracy_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "markup_text.h"

namespace vrc::cli {

namespace {

constexpr double kWidth = 960, kHeight = 640;
constexpr double kLeft = 90, kRight = 230, kTop = 50, kBottom = 70;
constexpr double kFloor = 1e-9;  // log axes: values at or below 0 sit here

// printf with numbers only (every conversion takes a double).
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
  char buf[128];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// A log10 axis over whole decades covering [lo, hi], mapped onto [from, to] pixels.
struct LogAxis {
  int d0, d1;
  double from, to;
  LogAxis(double lo, double hi, double from_px, double to_px) : from(from_px), to(to_px) {
    d0 = static_cast<int>(std::floor(std::log10(std::max(lo, kFloor))));
    d1 = static_cast<int>(std::ceil(std::log10(std::max(hi, kFloor))));
    if (d1 <= d0) d1 = d0 + 1;
  }
  double operator()(double v) const {
    const double t = (std::log10(std::max(v, kFloor)) - d0) / (d1 - d0);
    return from + t * (to - from);
  }
};

struct Series {
  bool shading;
  const char* color;
  const char* name;
};
constexpr Series kSeries[] = {{true, "#1f5fa8", "shading on"}, {false, "#c8402a", "shading off"}};

}  // namespace

std::string accuracy_svg(const std::vector<SweepRow>& rows, const std::string& title) {
  double tmin = std::numeric_limits<double>::infinity(), tmax = 0.0, emin = tmin, emax = 0.0;
  for (const auto& r : rows) {
    tmin = std::min(tmin, r.cpu_s);
    tmax = std::max(tmax, r.cpu_s);
    emin = std::min(emin, r.error.linear.rmse);
    emax = std::max(emax, r.error.linear.rmse);
  }
  if (rows.empty()) tmin = emin = 1.0, tmax = emax = 10.0;
  const LogAxis x(tmin, tmax, kLeft, kWidth - kRight), y(emin, emax, kHeight - kBottom, kTop);

  std::string s = fmt(R"(<svg xmlns="http://www.w3.org/2000/svg" width="%g" height="%g" viewBox="0 0 %g )", kWidth,
                      kHeight, kWidth) +
                  fmt(R"(%g" font-family="sans-serif" font-size="12">)", kHeight) + "\n";
  s += fmt(R"(<rect width="%g" height="%g" fill="white"/>)", kWidth, kHeight) + "\n";
  s += fmt(R"(<text x="%g" y="28" font-size="15">)", kLeft) + markup_escaped(title) + "</text>\n";

  // Grid: decades dark, 2 and 5 light, with labels at the decades.
  auto line = [&](double x1, double y1, double x2, double y2, bool decade) {
    s += fmt(R"(<line x1="%.1f" y1="%.1f" x2="%.1f" )", x1, y1, x2) + fmt(R"(y2="%.1f" stroke=")", y2) +
         (decade ? "#bbb" : "#eee") + "\"/>\n";
  };
  for (int d = x.d0; d <= x.d1; ++d)
    for (int m : {1, 2, 5}) {
      if (d == x.d1 && m > 1) break;
      const double v = m * std::pow(10.0, d), px = x(v);
      line(px, kTop, px, kHeight - kBottom, m == 1);
      if (m == 1)
        s += fmt(R"(<text x="%.1f" y="%g" text-anchor="middle">%g</text>)", px, kHeight - kBottom + 18, v) + "\n";
    }
  for (int d = y.d0; d <= y.d1; ++d)
    for (int m : {1, 2, 5}) {
      if (d == y.d1 && m > 1) break;
      const double v = m * std::pow(10.0, d), py = y(v);
      line(kLeft, py, kWidth - kRight, py, m == 1);
      if (m == 1) s += fmt(R"(<text x="%g" y="%.1f" text-anchor="end">%g</text>)", kLeft - 6, py + 4, v) + "\n";
    }
  s += fmt(R"(<text x="%g" y="%g" text-anchor="middle">CPU time per frame, s (median)</text>)",
           0.5 * (kLeft + kWidth - kRight), kHeight - 25) +
       "\n";
  s +=
      fmt(R"svg(<text transform="translate(22 %g) rotate(-90)" text-anchor="middle">RMSE against the reference (float RGB)</text>)svg",
          0.5 * (kTop + kHeight - kBottom)) +
      "\n";

  for (const Series& ser : kSeries) {
    std::vector<const SweepRow*> front;
    for (const auto& r : rows)
      if (r.point.shading == ser.shading && r.pareto) front.push_back(&r);
    std::sort(front.begin(), front.end(), [](auto* a, auto* b) { return a->cpu_s < b->cpu_s; });
    if (front.size() > 1) {
      s += R"(<polyline fill="none" stroke-width="1.5" stroke=")" + std::string(ser.color) + R"(" points=")";
      for (auto* r : front) s += fmt("%.1f,%.1f ", x(r->cpu_s), y(r->error.linear.rmse));
      s += "\"/>\n";
    }
    for (const auto& r : rows) {
      if (r.point.shading != ser.shading) continue;
      const double px = x(r.cpu_s), py = y(r.error.linear.rmse);
      s += fmt(R"(<circle cx="%.1f" cy="%.1f" r="%g" stroke-width="1.5" )", px, py, r.pareto ? 5.0 : 4.0) +
           R"(stroke=")" + ser.color + R"(" fill=")" + (r.pareto ? ser.color : "white") + R"("><title>)" +
           markup_escaped(std::string(ser.name) + ", " + point_label(r.point)) +
           fmt(": %.4g s CPU, RMSE %.4g", r.cpu_s, r.error.linear.rmse) + "</title></circle>\n";
      if (r.pareto)
        s += fmt(R"(<text x="%.1f" y="%.1f" font-size="11" fill=")", px + 7, py - 6) + ser.color + "\">" +
             markup_escaped(point_label(r.point)) + "</text>\n";
      if (r.is_default)
        s += fmt(R"(<circle cx="%.1f" cy="%.1f" r="10" fill="none" stroke="black" stroke-width="1.5"/>)", px, py) +
             "\n" +
             fmt(R"(<text x="%.1f" y="%.1f" font-size="11" font-weight="bold">default</text>)", px + 7, py + 16) + "\n";
    }
  }

  // Legend.
  const double lx = kWidth - kRight + 20;
  double ly = kTop + 10;
  for (const Series& ser : kSeries) {
    s += fmt(R"(<circle cx="%g" cy="%g" r="5" )", lx, ly) + R"(fill=")" + ser.color + "\"/>\n";
    s += fmt(R"(<text x="%g" y="%g">)", lx + 12, ly + 4) + ser.name + "</text>\n";
    ly += 22;
  }
  for (const char* line : {"filled, joined: Pareto-optimal", "hollow: beaten in time and error",
                           "ringed: vrc's default", "v: step in voxels (smallest spacing)", "pre: pre-integrated"}) {
    s += fmt(R"(<text x="%g" y="%g" font-size="11">)", lx - 5, ly + 4) + markup_escaped(line) + "</text>\n";
    ly += 18;
  }
  s += "</svg>\n";
  return s;
}

}  // namespace vrc::cli
