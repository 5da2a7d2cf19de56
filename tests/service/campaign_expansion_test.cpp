// Campaign expansion: grids, cases, exclusions, duplicates, the job limit, and errors reported at
// the campaign field that supplied the bad value.
#include "store/campaign_expansion.h"

#include <gtest/gtest.h>

#include <ctime>
#include <nlohmann/json.hpp>

#include "pdsfem/version.h"
#include "store/job_key.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;

json small_base() {
  return json::parse(R"({"plate":{"size":[4e-5,3e-5,2e-5]},"mesh":{"fine_spacing":2e-6,"coarse_spacing":4e-6}})");
}

json campaign(json groups) { return json{{"name", "t"}, {"base", small_base()}, {"groups", std::move(groups)}}; }

TEST(CampaignExpansion, GridIsTheFullProductFirstKeySlowestMinusExclusions) {
  json doc = campaign(json::parse(R"([{"overrides":{"impactor.diameter":1e-5},
      "grid":{"impactor.edge_distance":[2e-6,5e-6],"impactor.velocity":[100,200,300]},
      "exclude":[{"impactor.edge_distance":2e-6,"impactor.velocity":300}]}])"));
  Result<ExpandedCampaign> c = expand_campaign(doc);
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->jobs.size(), 5u);
  EXPECT_DOUBLE_EQ(c->jobs[0].scene.impactor.edge_distance, 2e-6);
  EXPECT_DOUBLE_EQ(c->jobs[1].scene.impactor.velocity, 200);
  EXPECT_DOUBLE_EQ(c->jobs[2].scene.impactor.edge_distance, 5e-6);
  EXPECT_DOUBLE_EQ(c->jobs[2].scene.impactor.velocity, 100);
  for (const ExpandedJob& job : c->jobs) {
    EXPECT_DOUBLE_EQ(job.scene.impactor.diameter, 1e-5);
    EXPECT_EQ(job.parameters["impactor.diameter"], 1e-5);
  }
}

TEST(CampaignExpansion, IdenticalPointsShareOneJobKeyedByCanonicalSceneAndEngineVersion) {
  json doc = campaign(json::parse(R"([{"cases":[{"impactor.velocity":100},{"impactor.velocity":100.0}]},
      {"grid":{"impactor.velocity":[100, 200]}}])"));
  Result<ExpandedCampaign> c = expand_campaign(doc);
  ASSERT_TRUE(c) << c.status().to_string();
  EXPECT_EQ(c->points, 4u);
  ASSERT_EQ(c->jobs.size(), 2u);
  EXPECT_EQ(c->jobs[0].key, sha256_hex(c->jobs[0].canonical + "\n" + engine_version()));
  EXPECT_EQ(c->jobs[0].key.size(), 64u);
  EXPECT_NE(c->jobs[0].key, c->jobs[1].key);
}

TEST(CampaignExpansion, BadGridValueIsReportedAtItsCampaignPointer) {
  json doc = campaign(json::parse(R"([{"cases":[{}]},{"grid":{"impactor.velocity":[100,200,300,-4]}}])"));
  Result<ExpandedCampaign> c = expand_campaign(doc);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.status().field(), "/groups/1/grid/impactor.velocity/3");
  EXPECT_EQ(c.status().exit_code(), 2);
}

TEST(CampaignExpansion, ElementOfOverriddenArrayAndBaseErrorsMapToTheirSources) {
  json doc = campaign(json::parse(R"([{"overrides":{"plate.size":[4e-5,"x",2e-5]},"cases":[{}]}])"));
  EXPECT_EQ(expand_campaign(doc).status().field(), "/groups/0/overrides/plate.size/1");
  json base_bad = campaign(json::parse(R"([{"cases":[{}]}])"));
  base_bad["base"]["glass"] = {{"density", -1}};
  EXPECT_EQ(expand_campaign(base_bad).status().field(), "/base/glass/density");
}

TEST(CampaignExpansion, CrossFieldSceneRuleNamesTheGridValueThatBrokeIt) {
  json doc = campaign(json::parse(R"([{"grid":{"impactor.edge_distance":[5e-6,3e-5]}}])"));
  EXPECT_EQ(expand_campaign(doc).status().field(), "/groups/0/grid/impactor.edge_distance/1");
}

TEST(CampaignExpansion, GridLargerThanTheLimitIsRefusedBeforeExpansion) {
  json values = json::array();
  for (int i = 1; i <= 1000; ++i) values.push_back(i);
  json doc = campaign(
      json::array({json{{"grid", {{"impactor.velocity", values}, {"mesh.seed", values}, {"glass.density", values}}}}}));
  Result<ExpandedCampaign> c = expand_campaign(doc, CampaignLimits{});
  ASSERT_FALSE(c);
  EXPECT_EQ(c.status().field(), "/groups/0");
  EXPECT_NE(c.status().message().find("10000"), std::string::npos);
}

// Issue 13 item 8: exclusions used to cost points x rules (a 4 MB campaign: 25 s of CPU before its
// 422). Their cost is now what they remove, and it is bounded before any work starts.
TEST(CampaignExpansion, ManyExclusionsCostWhatTheyRemoveAndAreBoundedBeforeTheWork) {
  json values = json::array();
  for (int i = 1; i <= 100; ++i) values.push_back(i);
  json bad_first = values;
  bad_first[0] = -5;
  auto doc_with = [&](const json& velocities, int rules) {
    json exclude = json::array();
    for (int r = 0; r < rules; ++r) exclude.push_back({{"mesh.seed", 1 + r % 50}});
    return campaign(json::array(
        {json{{"grid", {{"impactor.velocity", velocities}, {"mesh.seed", values}}}, {"exclude", exclude}}}));
  };
  // Process CPU time, not the wall clock: the bound is on the work (a quadratic expansion took 25 s),
  // which a loaded machine does not stretch.
  const std::clock_t t0 = std::clock();
  Result<ExpandedCampaign> over = expand_campaign(doc_with(values, 250000));  // ~25M steps: refused
  ASSERT_FALSE(over);
  EXPECT_EQ(over.status().field(), "/groups/0/grid");
  Result<ExpandedCampaign> bad = expand_campaign(doc_with(bad_first, 50000));  // within the budget
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.status().field(), "/groups/0/grid/impactor.velocity/0");
  const double seconds = static_cast<double>(std::clock() - t0) / CLOCKS_PER_SEC;
  EXPECT_LT(seconds, 3.0);
  // Exclusions still remove exactly the points they name.
  json small = campaign(json::parse(R"([{"grid":{"impactor.velocity":[100,200,300.0],"mesh.seed":[1,2]},
      "exclude":[{"impactor.velocity":300},{"mesh.seed":2,"impactor.velocity":100},{"mesh.seed":7}]}])"));
  Result<ExpandedCampaign> c = expand_campaign(small);
  ASSERT_TRUE(c) << c.status().to_string();
  ASSERT_EQ(c->jobs.size(), 3u);
  EXPECT_DOUBLE_EQ(c->jobs[0].scene.impactor.velocity, 100);
  EXPECT_DOUBLE_EQ(c->jobs[1].scene.impactor.velocity, 200);
  EXPECT_DOUBLE_EQ(c->jobs[2].scene.impactor.velocity, 200);
}

TEST(CampaignExpansion, StructuralErrorsCarryTheirPointer) {
  EXPECT_EQ(expand_campaign(json::parse(R"({"name":"x","groups":[{"cases":[{}],"grid":{}}]})")).status().field(),
            "/groups/0");
  EXPECT_EQ(expand_campaign(json::parse(R"({"name":"x","groups":[{"cases":[{"impactor..v":1}]}]})")).status().field(),
            "/groups/0/cases/0/impactor..v");
  EXPECT_EQ(expand_campaign(json::parse(R"({"name":"x","extra":1,"groups":[{"cases":[{}]}]})")).status().field(),
            "/extra");
  EXPECT_EQ(expand_campaign(json::parse(R"({"name":"x","groups":[{"grid":{"impactor.velocity":[1]},
      "exclude":[{"impactor.diameter":1}]}]})"))
                .status()
                .field(),
            "/groups/0/exclude/0/impactor.diameter");
}

}  // namespace
}  // namespace pdsfem::service
