// Campaigns: a base scene plus groups, each group with scene overrides and either explicit cases
// or a grid (full product of value lists, optional exclusions). Parameter paths are dotted scene
// keys ("impactor.velocity"). Expansion turns a campaign into validated scenes and their job keys;
// every error carries the JSON pointer of the campaign field that caused it, so a bad velocity in
// a grid is reported as /groups/1/grid/impactor.velocity/3 rather than as a scene field.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pdsfem/scene.h"
#include "pdsfem/status.h"

namespace pdsfem::service {

struct CampaignLimits {
  std::size_t max_jobs = 10000;  // points per campaign, counted before exclusions
  std::size_t max_groups = 1000;
};

struct ExpandedJob {
  std::string key;        // job_key(canonical, engine_version())
  std::string canonical;  // canonical_scene_text(scene)
  Scene scene;
  nlohmann::json parameters;  // the dotted keys this point set (group overrides, then the point)
  std::size_t group = 0;      // index in /groups
};

struct ExpandedCampaign {
  std::string name;
  std::vector<ExpandedJob> jobs;  // unique by key, in document order
  std::size_t points = 0;         // before removing duplicate points
};

Result<ExpandedCampaign> expand_campaign(const nlohmann::json& doc, const CampaignLimits& limits = {});

// Sets `dotted` ("a.b.c") in `scene`, creating objects on the way. Fails when a segment is not
// an identifier or an intermediate value is not an object.
Status apply_dotted(nlohmann::json& scene, const std::string& dotted, const nlohmann::json& value,
                    const std::string& pointer);

}  // namespace pdsfem::service
