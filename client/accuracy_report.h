// The sweep's table as `vrc bench accuracy` writes it: CSV, JSON, and an
// aligned text table for the terminal.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accuracy_sweep.h"

namespace vrc::cli {

// One line per row, a header first; an infinite PSNR is written "inf".
std::string accuracy_csv(const std::vector<SweepRow>& rows);
// The rows as JSON objects (an infinite PSNR is null), for the report's "rows".
nlohmann::json accuracy_rows_json(const std::vector<SweepRow>& rows);
// Columns for a terminal: settings, wall and CPU time, samples/s, RMSE, PSNR and max over 8 bits, marks.
std::string accuracy_text_table(const std::vector<SweepRow>& rows);

}  // namespace vrc::cli
