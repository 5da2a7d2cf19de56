// `pdsfem submit CAMPAIGN.json [--wait]`: sends a campaign to the daemon and, with --wait, shows
// its progress until every job has finished. Exit status 0 when all jobs completed.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "client/client_defaults.h"
#include "client/http_client.h"
#include "client/progress_bar.h"
#include "service_commands.h"

namespace pdsfem::service {

// Polls a campaign until it has finished; a bar on one line on a terminal, a line every few
// seconds otherwise. Returns 0 when every job is COMPLETE.
int wait_for_campaign(ApiClient& client, long long id) {
  bool tty = ::isatty(STDOUT_FILENO);
  auto last_line = std::chrono::steady_clock::now() - std::chrono::hours(1);
  while (true) {
    Result<Reply> r = client.get("/api/v1/campaigns/" + std::to_string(id));
    if (!r || r->status != 200) return report_failure(r);
    const nlohmann::json& c = r->body;
    bool finished = c.value("finished", false);
    auto now = std::chrono::steady_clock::now();
    if (tty) {
      std::printf("\r%s", campaign_line(c).c_str());
    } else if (finished || now - last_line > std::chrono::seconds(5)) {
      std::printf("%s\n", campaign_line(c).c_str());
      last_line = now;
    }
    std::fflush(stdout);
    if (finished) {
      if (tty) std::printf("\n");
      return c["counts"].value("COMPLETE", 0LL) == c.value("jobs", 0LL) ? 0 : 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

int submit_command(int argc, char** argv) {
  CLI::App app{"Submit a campaign to the daemon", "pdsfem submit"};
  std::string path, server = kDefaultServer, token_file, key;
  bool wait = false;
  app.add_option("CAMPAIGN", path, "campaign JSON")->required();
  app.add_option("--server", server, "daemon URL")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  app.add_option("--idempotency-key", key, "resending with the same key cannot submit twice");
  app.add_flag("--wait", wait, "show progress until every job has finished");
  CLI11_PARSE(app, argc, argv);

  std::ifstream in(path, std::ios::binary);
  if (!in) return std::fprintf(stderr, "error: cannot read %s\n", path.c_str()), 1;
  std::stringstream text;
  text << in.rdbuf();
  Result<ApiClient> client = ApiClient::connect(server, token_file);
  if (!client) return std::fprintf(stderr, "error: %s\n", client.status().to_string().c_str()), 2;
  Result<Reply> r = client->post("/api/v1/campaigns", text.str(), key);
  if (!r || (r->status != 200 && r->status != 201)) return report_failure(r);
  const nlohmann::json& c = r->body["campaign"];
  long long id = c.value("id", 0LL);
  std::printf("campaign %lld '%s': %lld jobs (%d new, %d already known)%s\n", id,
              c.value("name", std::string()).c_str(), c.value("jobs", 0LL), r->body.value("jobs_new", 0),
              r->body.value("jobs_reused", 0), r->body.value("replayed", false) ? " [replayed]" : "");
  std::fflush(stdout);
  return wait ? wait_for_campaign(*client, id) : 0;
}

}  // namespace pdsfem::service
