// `pdsfem validate CAMPAIGN.json [--expand]`: the engine's validate command hands documents with
// "groups" here. Prints the first error with its JSON pointer in the campaign, or a summary, or
// with --expand every expanded scene as one canonical JSON line (duplicates once).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "campaign_expansion.h"
#include "service_commands.h"

namespace pdsfem::service {

int validate_campaign_command(int argc, char** argv) {
  CLI::App app{"Check a campaign", "pdsfem validate"};
  std::string path;
  bool expand = false;
  app.add_option("FILE", path, "campaign JSON")->required();
  app.add_flag("--expand", expand, "print the campaign's scenes, one canonical JSON a line");
  CLI11_PARSE(app, argc, argv);

  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "error: cannot read %s\n", path.c_str());
    return 1;
  }
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
  if (doc.is_discarded()) {
    std::fprintf(stderr, "%s: error at /: not valid JSON\n", path.c_str());
    return 2;
  }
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
