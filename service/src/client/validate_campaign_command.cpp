// `pdsfem validate CAMPAIGN.json [--expand]`: the engine's validate command hands documents with
// "groups" here. Prints the first error with its JSON pointer in the campaign, or a summary, or
// with --expand every expanded scene as one canonical JSON line (duplicates once).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "pdsfem/json_file.h"
#include "service_commands.h"
#include "store/campaign_expansion.h"

namespace pdsfem::service {

int validate_campaign_command(int argc, char** argv) {
  CLI::App app{"Check a campaign", "pdsfem validate"};
  std::string path;
  bool expand = false;
  app.add_option("FILE", path, "campaign JSON")->required();
  app.add_flag("--expand", expand, "print the campaign's scenes, one canonical JSON a line");
  CLI11_PARSE(app, argc, argv);

  Result<nlohmann::json> read = read_json_file(path);
  if (!read) {
    const Status& e = read.status();
    if (e.field().empty())
      std::fprintf(stderr, "error: %s\n", e.message().c_str());
    else
      std::fprintf(stderr, "%s: error at %s: %s\n", path.c_str(), e.field().c_str(), e.message().c_str());
    return e.exit_code();
  }
  const nlohmann::json& doc = *read;
  Result<ExpandedCampaign> campaign = expand_campaign(doc);
  if (!campaign) {
    const Status& e = campaign.status();
    std::fprintf(stderr, "%s: error at %s: %s\n", path.c_str(), e.field().empty() ? "/" : e.field().c_str(),
                 e.message().c_str());
    return e.exit_code();
  }
  if (expand) {
    for (const ExpandedJob& job : campaign->jobs) std::printf("%s\n", job.canonical.c_str());
  } else {
    std::printf("%s: valid campaign '%s', %zu jobs (%zu points)\n", path.c_str(), campaign->name.c_str(),
                campaign->jobs.size(), campaign->points);
  }
  return 0;
}

}  // namespace pdsfem::service
