// CSV rendering of results (see results_table.h). Text cells are quoted when they hold a comma,
// quote or newline (RFC 4180); numbers keep full precision.
#include "http/results_table.h"

#include <sstream>

namespace pdsfem::service {
namespace {

using nlohmann::json;

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_number()) return v.dump();
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

}  // namespace

std::vector<std::string> result_columns() {
  return {"job_id",
          "key",
          "impactor.diameter",
          "impactor.edge_distance",
          "impactor.velocity",
          "mesh.fine_spacing",
          "result.nodes",
          "result.steps",
          "result.peak_force",
          "result.hertz_peak_force",
          "result.contact_time",
          "result.broken_facets",
          "result.crack_area",
          "result.morphology.class",
          "result.wall_time",
          "result.state_hash"};
}

json result_cell(const json& row, const std::string& column) {
  if (column.rfind("result.", 0) != 0) return row.value(column, json(nullptr));
  const json* at = &row["result"];
  std::string rest = column.substr(7);
  std::size_t start = 0;
  while (true) {
    std::size_t dot = rest.find('.', start);
    std::string key = rest.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
    if (dot == std::string::npos) return *at;
    start = dot + 1;
  }
}

std::string results_csv(const std::vector<json>& rows) {
  std::ostringstream out;
  std::vector<std::string> columns = result_columns();
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (const json& row : rows) {
    for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << csv_cell(result_cell(row, columns[i]));
    out << "\n";
  }
  return out.str();
}

}  // namespace pdsfem::service
