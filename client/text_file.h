// Writing the files the commands produce, and the run-time figure they report.
#pragma once

#include <string>
#include <vector>

namespace vrc::cli {

// Writes `text` to `path`; throws std::runtime_error naming the path if it cannot.
void write_text_file(const std::string& path, const std::string& text);

// The median of run times (0 for none).
double median(std::vector<double> v);

}  // namespace vrc::cli
