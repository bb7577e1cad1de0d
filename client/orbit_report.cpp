#include "orbit_report.h"

#include <fmt/format.h>

#include <fstream>
#include <stdexcept>

#include "common/render/blend_modes.h"

namespace vrc::cli {

nlohmann::json OrbitReport::to_json() const {
  nlohmann::json j{{"job", job},       {"master", master}, {"volume", volume},  {"width", width},
                   {"height", height}, {"frames", frames}, {"total_s", total_s}};
  if (!error.empty()) j["error"] = error;
  if (!settings.is_null()) j["settings"] = settings;
  return j;
}

OrbitReport OrbitReport::from_json(const nlohmann::json& j) {
  OrbitReport r;
  r.job = j.value("job", std::uint64_t{0});
  r.master = j.value("master", std::string());
  r.volume = j.value("volume", std::string());
  r.width = j.value("width", 0);
  r.height = j.value("height", 0);
  if (const auto it = j.find("frames"); it != j.end() && it->is_array()) r.frames.assign(it->begin(), it->end());
  r.total_s = j.value("total_s", 0.0);
  r.error = j.value("error", std::string());
  if (const auto it = j.find("settings"); it != j.end()) r.settings = *it;
  return r;
}

void OrbitReport::write(const std::string& path) const {
  std::ofstream f(path);
  if (!f || !(f << to_json().dump(2) << '\n') || !f.flush()) throw std::runtime_error(path + ": cannot write");
}

namespace {

std::string centred(const std::string& s, std::size_t width) {
  if (s.size() >= width) return s.substr(0, width);
  const std::size_t left = (width - s.size()) / 2;
  return std::string(left, ' ') + s + std::string(width - s.size() - left, ' ');
}

template <class T>
T get(const nlohmann::json& j, const char* key, T fallback) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return fallback;
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    return fallback;
  }
}

}  // namespace

std::string OrbitReport::table() const {
  std::vector<std::string> names;
  if (!frames.empty())
    if (const auto it = frames.front().find("slaves"); it != frames.front().end() && it->is_array())
      for (const auto& s : *it)
        names.push_back(get<std::string>(s, "name", "slave " + std::to_string(names.size() + 1)));
  constexpr std::size_t kCell = 17;  // "assigned computed"
  std::string out;
  out += "Table 1. Pixels assigned by the master and computed by each slave, per frame\n";
  out += fmt::format("(job {}: {}x{} = {} pixels, {} slave{}; time: first assignment to last pixel, at the master)\n\n",
                     job, width, height, static_cast<long long>(width) * height, names.size(),
                     names.size() == 1 ? "" : "s");
  std::string h1 = "frame  azimuth", h2 = "              ", rule = "-----  -------";
  for (const auto& n : names) {
    h1 += " | " + centred(n, kCell);
    h2 += " | assigned computed";
    rule += "-+-" + std::string(kCell, '-');
  }
  h1 += " |  time s";
  h2 += " |";
  rule += "-+--------";
  out += h1 + "\n" + h2 + "\n" + rule + "\n";
  double total = 0;
  for (const auto& f : frames) {
    std::string row = fmt::format("{:5}  {:7.2f}", get<int>(f, "frame", 0), get<double>(f, "azimuth_deg", 0.0));
    const auto it = f.find("slaves");
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (it == f.end() || !it->is_array() || i >= it->size()) {
        row += " | " + centred("-", kCell);
        continue;
      }
      const auto& s = (*it)[i];
      row += fmt::format(" | {:8} {:8}", get<long long>(s, "assigned", 0), get<long long>(s, "computed", 0));
    }
    const double t = get<double>(f, "wall_s", 0.0);
    total += t;
    row += fmt::format(" | {:7.3f}", t);
    out += row + "\n";
  }
  out += rule + "\n";
  out += fmt::format("{:<{}} | {:7.3f}\n", fmt::format("{} frames", frames.size()),
                     h1.size() - std::string(" |  time s").size(), total);
  return out;
}

nlohmann::json settings_of(const proto::SubmitJob& job) {
  const auto vec = [](const proto::Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
  const proto::SettingsMsg& s = job.settings;
  std::string tf = "auto (the master picks it from the volume)";
  if (!job.tf_json.empty()) {
    const nlohmann::json t = nlohmann::json::parse(job.tf_json, nullptr, false);
    tf = t.is_object() ? t.value("name", std::string("as given")) : std::string("as given");
  }
  nlohmann::json camera{
      {"azimuths_deg", job.azimuths_deg}, {"fov_deg", job.fov_deg}, {"orthographic", job.orthographic != 0}};
  if (job.explicit_camera) {
    camera["eye"] = vec(job.eye);
    camera["center"] = vec(job.center);
    camera["up"] = vec(job.up);
  } else {
    camera["elevation_deg"] = job.elevation_deg;
    camera["up_axis"] = vec(job.up_axis);
    camera["distance"] = job.distance > 0 ? nlohmann::json(job.distance) : nlohmann::json("fitted");
    camera["fit"] = job.fit_visible ? "visible" : "box";
  }
  return {
      {"volume", job.volume},
      {"size", {job.width, job.height}},
      {"frames", job.azimuths_deg.size()},
      {"transfer_function", tf},
      {"blend", s.blend == 0 ? "the transfer function's" : std::string(blend_name(static_cast<Blend>(s.blend - 1)))},
      {"step_mm", s.step_mm > 0 ? nlohmann::json(s.step_mm) : nlohmann::json("half the smallest spacing")},
      {"early_termination", s.early_termination},
      {"skip_empty", s.skip_empty},
      {"preintegrate", s.preintegrate},
      {"shading", s.shading ? nlohmann::json{{"ambient", s.ambient},
                                             {"diffuse", s.diffuse},
                                             {"specular", s.specular},
                                             {"shininess", s.shininess}}
                            : nlohmann::json("off")},
      {"background", vec(s.background)},
      {"brick_size", job.brick_size},
      {"camera", camera}};
}

std::string frame_list(const std::vector<int>& frames) {
  if (frames.empty()) return "none";
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += j == i ? std::to_string(frames[i]) : std::to_string(frames[i]) + "-" + std::to_string(frames[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace vrc::cli
