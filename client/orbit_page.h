// report.html: an orbit job's page, beside its files in the output folder
// and readable offline (no network: the frames are its folder's own files,
// the plots inline SVG, the player a few lines of script). It shows the
// frames as a player (scrub, play, step), beside each its ownership image
// with a legend (slave, colour, pixels computed) and its weights image with
// a scale; plots of frame time, each slave's busy and idle time, pixels
// given and received and bricks moved, per frame; Table 1, the imbalance and
// the job's settings. Built from stats.json alone, so `vrc report` makes it
// for any job's folder.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace vrc::cli {

// The page for a job whose stats.json holds `stats`.
std::string orbit_page(const nlohmann::json& stats);
// Reads dir/stats.json and writes dir/report.html; returns its path. Throws
// std::runtime_error, naming the file.
std::filesystem::path write_orbit_page(const std::filesystem::path& dir);

}  // namespace vrc::cli
