#include "orbit_page.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "markup_text.h"
#include "orbit_report.h"
#include "ownership_image.h"

namespace vrc::cli {

namespace {

double number(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

std::string hex(std::array<std::uint8_t, 3> c) { return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]); }

const nlohmann::json& slaves_of(const nlohmann::json& frame) {
  static const nlohmann::json none = nlohmann::json::array();
  const auto it = frame.find("slaves");
  return it != frame.end() && it->is_array() ? *it : none;
}

struct Series {
  std::string name, color;
  std::vector<double> values;  // one a frame
};

// A line plot of `series` over frames 1..n: SVG, axes from 0 to the largest value.
std::string plot(const std::string& title, const std::string& unit, const std::vector<Series>& series) {
  constexpr int w = 420, h = 232, left = 56, right = 12, top = 28, bottom = 46;
  std::size_t n = 0;
  double hi = 0;
  for (const Series& s : series) {
    n = std::max(n, s.values.size());
    for (double v : s.values) hi = std::max(hi, v);
  }
  if (hi <= 0) hi = 1;
  const auto x = [&](std::size_t i) { return left + (n > 1 ? (w - left - right) * double(i) / double(n - 1) : 0.0); };
  const auto y = [&](double v) { return top + (h - top - bottom) * (1 - v / hi); };
  std::string svg = fmt::format(R"(<svg class="plot" width="{}" height="{}" viewBox="0 0 {} {}">)", w, h, w, h);
  svg += fmt::format(R"(<text x="{}" y="16" class="title">{}</text>)", left, markup_escaped(title));
  svg += fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" class="axis"/>)", left, top, left, h - bottom);
  svg +=
      fmt::format(R"(<line x1="{}" y1="{}" x2="{}" y2="{}" class="axis"/>)", left, h - bottom, w - right, h - bottom);
  svg += fmt::format(R"(<text x="{}" y="{}" class="tick" text-anchor="end">{:.3g}</text>)", left - 4, top + 4, hi);
  svg += fmt::format(R"(<text x="{}" y="{}" class="tick" text-anchor="end">0</text>)", left - 4, h - bottom);
  svg += fmt::format(R"(<text x="{}" y="{}" class="tick">{}</text>)", left - 50, top + (h - top - bottom) / 2,
                     markup_escaped(unit));
  svg += fmt::format(R"(<text x="{}" y="{}" class="tick">frame 1</text>)", left, h - bottom + 16);
  svg += fmt::format(R"(<text x="{}" y="{}" class="tick" text-anchor="end">{}</text>)", w - right, h - bottom + 16, n);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    std::string points;
    for (std::size_t i = 0; i < s.values.size(); ++i) points += fmt::format("{:.1f},{:.1f} ", x(i), y(s.values[i]));
    svg += fmt::format(R"(<polyline points="{}" fill="none" stroke="{}" stroke-width="2"><title>{}</title></polyline>)",
                       points, s.color, markup_escaped(s.name));
    if (k < 6)  // the first six named below the plot; every line names itself on hover
      svg += fmt::format(R"(<text x="{}" y="{}" class="key" fill="{}">{}</text>)", left + 120 * (k % 3),
                         h - 16 + 12 * (k / 3), s.color, markup_escaped(s.name));
  }
  return svg + "</svg>";
}

// One series a slave (by its position in frame 1's order), of `key` in its statistics.
std::vector<Series> per_slave(const nlohmann::json& frames, const char* key) {
  std::vector<Series> out;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto& slaves = slaves_of(frames[f]);
    for (std::size_t i = 0; i < slaves.size(); ++i) {
      if (i >= out.size())
        out.push_back({slaves[i].value("name", "slave " + std::to_string(i + 1)),
                       hex(owner_color(static_cast<std::uint32_t>(i))),
                       {}});
      out[i].values.resize(f, 0.0);  // a slave that joined later: 0 before
      out[i].values.push_back(number(slaves[i], key));
    }
  }
  for (auto& s : out) s.values.resize(frames.size(), 0.0);
  return out;
}

// Summed over the slaves, a value a frame.
std::vector<double> summed(const nlohmann::json& frames, std::initializer_list<const char*> keys) {
  std::vector<double> out;
  for (const auto& f : frames) {
    double total = 0;
    for (const auto& s : slaves_of(f))
      for (const char* k : keys) total += number(s, k);
    out.push_back(total);
  }
  return out;
}

// The largest slave's busy time over the mean, per frame from frame 2 (frame 1 deals the bricks).
std::string imbalance_text(const nlohmann::json& frames) {
  std::vector<double> r;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    double sum = 0, most = 0;
    std::size_t n = 0;
    for (const auto& s : slaves_of(frames[i]))
      if (s.contains("busy_s")) sum += number(s, "busy_s"), most = std::max(most, number(s, "busy_s")), ++n;
    if (n > 0 && sum > 0) r.push_back(most / (sum / static_cast<double>(n)));
  }
  if (r.empty()) return "no frame after the first with the slaves' busy times";
  std::sort(r.begin(), r.end());
  return fmt::format("the busiest slave over the mean, frames 2 to {}: median {:.3f}, worst {:.3f} (1 is even)",
                     frames.size(), r[r.size() / 2], r.back());
}

std::string base_name(const nlohmann::json& files, const char* key) {
  const auto it = files.find(key);
  return it != files.end() && it->is_string() ? std::filesystem::path(it->get<std::string>()).filename().string() : "";
}

}  // namespace

std::string orbit_page(const nlohmann::json& stats) {
  static const nlohmann::json no_frames = nlohmann::json::array();
  const auto fit = stats.find("frames");
  const nlohmann::json& frames = fit != stats.end() && fit->is_array() ? *fit : no_frames;
  OrbitReport report = OrbitReport::from_json(stats);

  // What the player shows, frame by frame.
  nlohmann::json player = nlohmann::json::array();
  for (const auto& f : frames) {
    const nlohmann::json files = f.value("files", nlohmann::json::object());
    nlohmann::json legend = nlohmann::json::array();
    const auto& slaves = slaves_of(f);
    for (std::size_t i = 0; i < slaves.size(); ++i)
      legend.push_back({{"name", slaves[i].value("name", "")},
                        {"color", hex(owner_color(static_cast<std::uint32_t>(i)))},
                        {"computed", slaves[i].value("computed", 0)},
                        {"assigned", slaves[i].value("assigned", 0)}});
    player.push_back({{"frame", f.value("frame", 0)},
                      {"azimuth", f.value("azimuth_deg", 0.0)},
                      {"wall_s", f.value("wall_s", 0.0)},
                      {"image", base_name(files, "frame")},
                      {"ownership", base_name(files, "ownership")},
                      {"weights", base_name(files, "weights")},
                      {"weights_max", f.value("weights_max", 0)},
                      {"legend", std::move(legend)}});
  }
  std::vector<double> wall;
  for (const auto& f : frames) wall.push_back(number(f, "wall_s"));

  std::ostringstream page;
  page << R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>vrc job )"
       << report.job << " — " << markup_escaped(report.volume) << R"(</title>
<style>
body { font-family: sans-serif; margin: 16px; color: #222; }
.row { display: flex; gap: 16px; flex-wrap: wrap; align-items: flex-start; }
.row img { image-rendering: pixelated; border: 1px solid #ccc; max-width: 360px; }
figure { margin: 0; } figcaption { font-size: 13px; color: #555; }
.swatch { display: inline-block; width: 12px; height: 12px; margin-right: 6px; vertical-align: middle; }
.scale { width: 200px; height: 12px; background: linear-gradient(to right, #fff, #000); border: 1px solid #999; }
.plot .axis { stroke: #888; } .plot .tick, .plot .key { font-size: 11px; } .plot .title { font-size: 13px; }
table { border-collapse: collapse; font-size: 13px; } td, th { padding: 2px 8px; text-align: right; }
pre { font-size: 12px; background: #f6f6f6; padding: 8px; overflow-x: auto; }
.error { color: #a00; font-weight: bold; }
</style></head><body>
<h1>vrc job )"
       << report.job << "</h1>\n<p>" << markup_escaped(report.volume) << ", " << report.width << "×" << report.height
       << ", " << frames.size() << " frames, by the master at " << markup_escaped(report.master) << "; "
       << fmt::format("{:.2f}", report.total_s) << " s from submission to the last frame.</p>\n";
  if (!report.error.empty()) page << "<p class=\"error\">The job failed: " << markup_escaped(report.error) << "</p>\n";
  page << R"(<div id="player">
<p><button id="prev">&#9664; step</button> <button id="play">play</button> <button id="next">step &#9654;</button>
<input id="scrub" type="range" min="0" value="0" style="width: 300px"> <span id="label"></span></p>
<div class="row">
<figure><img id="image" alt="the frame"><figcaption>the frame</figcaption></figure>
<figure><img id="ownership" alt="which slave computed each pixel"><figcaption>which slave computed each pixel
<table id="legend"></table></figcaption></figure>
<figure><img id="weights" alt="each pixel's cost"><figcaption>each pixel's cost (the paper's weights)
<div class="scale"></div><span>0</span> <span id="weights_max" style="float: right"></span></figcaption></figure>
</div></div>
<h2>Per frame</h2>
<div class="row">
)";
  page << plot("Frame time (first assignment to last pixel)", "s", {{"frame time", "#1f77b4", wall}});
  page << plot("Busy time of each slave", "s", per_slave(frames, "busy_s"));
  page << plot("Idle time of each slave", "s", per_slave(frames, "idle_s"));
  page << plot("Pixels handed between neighbours", "pixels",
               {{"given", "#d62728", summed(frames, {"pixels_given"})},
                {"received", "#2ca02c", summed(frames, {"pixels_received"})}});
  page << plot("Bricks moved", "bricks",
               {{"between slaves", "#9467bd", summed(frames, {"bricks_moved_out", "bricks_copied_out"})},
                {"from the master", "#8c564b", summed(frames, {"bricks_from_master"})}});
  page << "</div>\n<h2>Balance</h2>\n<p>" << markup_escaped(imbalance_text(frames)) << "</p>\n<h2>Table 1</h2>\n<pre>"
       << markup_escaped(report.table()) << "</pre>\n";
  // What was asked for, and what frame 1 saw of the volume.
  nlohmann::json settings{{"submitted", report.settings.is_null() ? nlohmann::json("not recorded") : report.settings}};
  if (!frames.empty()) {
    const nlohmann::json& first = frames.front();
    settings["frame 1"] = {{"camera", first.value("camera", nlohmann::json::object())},
                           {"volume_values", first.value("volume_values", nlohmann::json::array())},
                           {"bricks", first.value("bricks", 0)},
                           {"bricks_transparent", first.value("bricks_transparent", 0)}};
  }
  page << "<h2>Settings</h2>\n<pre>" << markup_escaped(settings.dump(2)) << "</pre>\n";
  // The player: the frames' own files, beside the page. JSON in a script is
  // safe once "</" cannot end it early.
  std::string data = player.dump();
  for (std::size_t at = 0; (at = data.find("</", at)) != std::string::npos; at += 3) data.replace(at, 2, "<\\/");
  page << "<script>\nconst frames = " << data << R"(;
let at = 0, timer = null;
const $ = (id) => document.getElementById(id);
function show(i) {
  if (frames.length === 0) return;
  at = (i + frames.length) % frames.length;
  const f = frames[at];
  $("image").src = f.image;
  $("ownership").src = f.ownership;
  $("weights").src = f.weights;
  $("scrub").value = at;
  $("label").textContent = "frame " + f.frame + " of " + frames.length + ", azimuth " + f.azimuth.toFixed(1) +
                           "°, " + f.wall_s.toFixed(3) + " s";
  $("weights_max").textContent = f.weights_max + " cost units";
  const legend = $("legend");
  legend.replaceChildren();
  for (const s of f.legend) {
    const row = legend.insertRow();
    const name = row.insertCell();
    const swatch = document.createElement("span");
    swatch.className = "swatch";
    swatch.style.background = s.color;
    name.append(swatch, s.name);
    name.style.textAlign = "left";
    row.insertCell().textContent = s.computed + " computed";
    row.insertCell().textContent = s.assigned + " assigned";
  }
}
$("scrub").max = Math.max(0, frames.length - 1);
$("scrub").addEventListener("input", (e) => show(Number(e.target.value)));
$("prev").addEventListener("click", () => show(at - 1));
$("next").addEventListener("click", () => show(at + 1));
$("play").addEventListener("click", () => {
  if (timer) { clearInterval(timer); timer = null; $("play").textContent = "play"; return; }
  timer = setInterval(() => show(at + 1), 1000 / 12);
  $("play").textContent = "pause";
});
show(0);
</script>
</body></html>
)";
  return page.str();
}

std::filesystem::path write_orbit_page(const std::filesystem::path& dir) {
  const std::filesystem::path in = dir / "stats.json", out = dir / "report.html";
  std::ifstream f(in);
  if (!f) throw std::runtime_error(in.string() + ": cannot open (is this the --out folder of a vrc orbit job?)");
  const nlohmann::json stats = nlohmann::json::parse(f, nullptr, false);
  if (stats.is_discarded() || !stats.is_object()) throw std::runtime_error(in.string() + ": not the JSON of a job");
  std::ofstream o(out);
  if (!o || !(o << orbit_page(stats)) || !o.flush()) throw std::runtime_error(out.string() + ": cannot write");
  return out;
}

}  // namespace vrc::cli
