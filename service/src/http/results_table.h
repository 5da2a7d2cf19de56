// Result rows as CSV: one line a completed job, the indexed parameters first, then the result's
// headline fields. The same columns serve GET /results?format=csv and `pdsfem results --csv`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pdsfem::service {

std::vector<std::string> result_columns();
// The value of `column` in a row of JobStore::results ("result.x.y" reads the result JSON).
nlohmann::json result_cell(const nlohmann::json& row, const std::string& column);
std::string results_csv(const std::vector<nlohmann::json>& rows);

}  // namespace pdsfem::service
