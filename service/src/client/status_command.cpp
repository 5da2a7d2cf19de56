// `pdsfem status [ID]`: every campaign with a progress bar, or one campaign's jobs with theirs.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "client/client_defaults.h"
#include "client/http_client.h"
#include "client/progress_bar.h"
#include "http/request_text.h"
#include "service_commands.h"

namespace pdsfem::service {
namespace {

std::string number_or_dash(const nlohmann::json& v, const char* format) {
  if (!v.is_number()) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, v.get<double>());
  return buffer;
}

void print_job(const nlohmann::json& job) {
  const nlohmann::json& p = job["parameters"];
  std::string params;
  for (const auto& [k, v] : p.items()) {
    if (k != "plate.size") params += " " + printable(k, 60) + "=" + printable(v.dump(), 60);
  }
  std::printf("  job %-5lld %-15s %s eta %ss%s\n", job.value("id", 0LL), job.value("state", std::string()).c_str(),
              progress_bar(job["progress"].value("fraction", 0.0), 20).c_str(),
              number_or_dash(job["progress"]["eta_seconds"], "%.0f").c_str(), params.c_str());
  if (job["reason"].is_string())
    std::printf("            reason: %s\n", printable(job["reason"].get<std::string>(), 300).c_str());
}

int show_campaign(ApiClient& client, long long id) {
  Result<Reply> c = client.get("/api/v1/campaigns/" + std::to_string(id));
  if (!c || c->status != 200) return report_failure(c);
  std::printf("%s\n", campaign_line(c->body).c_str());
  long long after = 0;
  while (true) {
    Result<Reply> jobs =
        client.get("/api/v1/jobs?limit=1000&campaign=" + std::to_string(id) + "&after=" + std::to_string(after));
    if (!jobs || jobs->status != 200) return report_failure(jobs);
    for (const nlohmann::json& job : jobs->body["jobs"]) print_job(job);
    if (!jobs->body["next_after"].is_number()) return 0;
    after = jobs->body["next_after"].get<long long>();
  }
}

}  // namespace

int status_command(int argc, char** argv) {
  CLI::App app{"Show campaigns and their progress", "pdsfem status"};
  long long id = 0;
  std::string server = kDefaultServer, token_file;
  app.add_option("ID", id, "a campaign: show its jobs");
  app.add_option("--server", server, "daemon URL")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  CLI11_PARSE(app, argc, argv);
  Result<ApiClient> client = ApiClient::connect(server, token_file);
  if (!client) return std::fprintf(stderr, "error: %s\n", client.status().to_string().c_str()), 2;
  if (id > 0) return show_campaign(*client, id);
  Result<Reply> list = client->get("/api/v1/campaigns?limit=1000");
  if (!list || list->status != 200) return report_failure(list);
  if (list->body["campaigns"].empty()) std::printf("no campaigns\n");
  for (const nlohmann::json& c : list->body["campaigns"]) std::printf("%s\n", campaign_line(c).c_str());
  return 0;
}

}  // namespace pdsfem::service
