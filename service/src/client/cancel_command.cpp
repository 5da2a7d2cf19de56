// `pdsfem cancel ID [--job]`: cancels a campaign's unfinished jobs, or one job. Queued jobs are
// canceled at once; running ones get SIGTERM (a checkpoint), then SIGKILL after the grace period.
// Canceling a finished job changes nothing.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "client/client_defaults.h"
#include "client/http_client.h"
#include "client/progress_bar.h"
#include "service_commands.h"

namespace pdsfem::service {

int cancel_command(int argc, char** argv) {
  CLI::App app{"Cancel a campaign or a job", "pdsfem cancel"};
  long long id = 0;
  bool job = false;
  std::string server = kDefaultServer, token_file;
  app.add_option("ID", id, "campaign id (or job id with --job)")->required();
  app.add_flag("--job", job, "ID names a job");
  app.add_option("--server", server, "daemon URL")->capture_default_str();
  app.add_option("--token-file", token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  CLI11_PARSE(app, argc, argv);
  Result<ApiClient> client = ApiClient::connect(server, token_file);
  if (!client) return std::fprintf(stderr, "error: %s\n", client.status().to_string().c_str()), 2;
  std::string path = std::string(job ? "/api/v1/jobs/" : "/api/v1/campaigns/") + std::to_string(id) + "/cancel";
  Result<Reply> r = client->post(path, "");
  if (!r || r->status != 200) return report_failure(r);
  if (job)
    std::printf("job %lld: %s\n", id, r->body.value("state", std::string()).c_str());
  else
    std::printf("%s\n", campaign_line(r->body).c_str());
  return 0;
}

}  // namespace pdsfem::service
