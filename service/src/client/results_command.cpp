// `pdsfem results [FILTER...] [--campaign ID] [--csv|--json]`: completed jobs' parameters and
// headline results. Filters use the daemon's grammar (impactor.velocity>=300,result.peak_force<2);
// several FILTER arguments are ANDed.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "client/client_defaults.h"
#include "client/http_client.h"
#include "http/results_table.h"
#include "service_commands.h"

namespace pdsfem::service {
namespace {

// An aligned table of the CSV columns that people read first.
void print_table(const nlohmann::json& rows) {
  const std::vector<std::string> columns = {"job_id",
                                            "impactor.diameter",
                                            "impactor.edge_distance",
                                            "impactor.velocity",
                                            "result.peak_force",
                                            "result.hertz_peak_force",
                                            "result.broken_facets",
                                            "result.morphology.class",
                                            "result.wall_time"};
  const std::vector<std::string> titles = {"job",        "diameter", "edge_dist",  "velocity", "peak_F[N]",
                                           "hertz_F[N]", "broken",   "morphology", "wall[s]"};
  for (const std::string& t : titles) std::printf("%-12s", t.c_str());
  std::printf("\n");
  for (const nlohmann::json& row : rows) {
    for (const std::string& c : columns) {
      nlohmann::json v = result_cell(row, c);
      char cell[64];
      if (v.is_number_float())
        std::snprintf(cell, sizeof cell, "%.4g", v.get<double>());
      else if (v.is_string())
        std::snprintf(cell, sizeof cell, "%s", v.get<std::string>().c_str());
      else
        std::snprintf(cell, sizeof cell, "%s", v.is_null() ? "-" : v.dump().c_str());
      std::printf("%-12s", cell);
    }
    std::printf("\n");
  }
}

}  // namespace

int results_command(int argc, char** argv) {
  CLI::App app{"Query completed jobs' results", "pdsfem results"};
  std::vector<std::string> filters;
  std::string filter, server = kDefaultServer, token_file;
  long long campaign = 0;
  bool csv = false, as_json = false;
  app.add_option("FILTER", filters, "terms such as impactor.velocity>=300 (ANDed)");
  app.add_option("--filter", filter, "comma-separated terms");
  app.add_option("--campaign", campaign, "only this campaign's jobs");
  app.add_flag("--csv", csv, "CSV, one line a job");
  app.add_flag("--json", as_json, "the daemon's JSON, results in full");
  app.add_option("--server", server, "daemon URL")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  CLI11_PARSE(app, argc, argv);
  for (const std::string& f : filters) filter += (filter.empty() ? "" : ",") + f;
  Result<ApiClient> client = ApiClient::connect(server, token_file);
  if (!client) return std::fprintf(stderr, "error: %s\n", client.status().to_string().c_str()), 2;
  std::string path = "/api/v1/results?format=" + std::string(csv ? "csv" : "json") + "&filter=" + url_encode(filter);
  if (campaign > 0) path += "&campaign=" + std::to_string(campaign);
  Result<Reply> r = client->get(path);
  if (!r || r->status != 200) return report_failure(r);
  if (csv)
    std::fputs(r->text.c_str(), stdout);
  else if (as_json)
    std::printf("%s\n", r->body.dump(2).c_str());
  else
    print_table(r->body["results"]);
  return 0;
}

}  // namespace pdsfem::service
