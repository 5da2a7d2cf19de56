// Campaign parsing and expansion (see campaign_expansion.h). The structural rules here are the
// same as schemas/campaign.schema.json; tests/service/campaign_schema_agreement_test.py keeps the
// two in step. Each expanded scene is validated by the engine's own scene parser, and a scene
// error is mapped back to the campaign field that supplied the value (its provenance).
#include "store/campaign_expansion.h"

#include <cstdio>
#include <map>
#include <set>
#include <unordered_map>
#include <utility>

#include "pdsfem/json_file.h"
#include "pdsfem/version.h"
#include "store/job_key.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;

// scene JSON pointer ("/impactor/velocity") -> campaign JSON pointer of the value that set it.
using Provenance = std::map<std::string, std::string>;

bool is_identifier(const std::string& s) {
  if (s.empty() || !(s[0] == '_' || (s[0] >= 'a' && s[0] <= 'z'))) return false;
  for (char c : s) {
    if (!(c == '_' || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) return false;
  }
  return true;
}

std::vector<std::string> split_dotted(const std::string& dotted) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    std::size_t dot = dotted.find('.', start);
    parts.push_back(dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

std::string scene_pointer(const std::string& dotted) {
  std::string p;
  for (const std::string& part : split_dotted(dotted)) {
    p += '/';  // appended apart: GCC 12 warns falsely (-Wrestrict) on "/" + string here
    p += json_pointer_token(part);
  }
  return p;
}

// Maps a scene error's field to the campaign field that supplied it; values not overridden come
// from the base scene.
std::string campaign_pointer(const Provenance& from, const std::string& field) {
  auto exact = from.find(field);
  if (exact != from.end()) return exact->second;
  for (const auto& [scene, campaign] : from) {
    if (scene.compare(0, field.size(), field) == 0 && scene.size() > field.size() && scene[field.size()] == '/') {
      return campaign;  // the error names an object that an override created
    }
    if (field.compare(0, scene.size(), scene) == 0 && field[scene.size()] == '/') {
      return campaign + field.substr(scene.size());  // an element inside an overridden array
    }
  }
  return "/base" + field;
}

Status check_keys(const json& obj, const std::string& pointer, const std::set<std::string>& allowed) {
  for (const auto& item : obj.items()) {
    if (!allowed.count(item.key())) {
      return Status::invalid(pointer + "/" + json_pointer_token(item.key()), "unknown key '" + item.key() + "'");
    }
  }
  return Status::ok();
}

Status check_dotted_keys(const json& obj, const std::string& pointer) {
  if (!obj.is_object()) return Status::invalid(pointer, "must be an object of dotted scene keys");
  for (const auto& item : obj.items()) {
    for (const std::string& part : split_dotted(item.key())) {
      if (!is_identifier(part)) {
        return Status::invalid(pointer + "/" + json_pointer_token(item.key()),
                               "'" + item.key() + "' is not a dotted scene key such as impactor.velocity");
      }
    }
  }
  return Status::ok();
}

Status check_cases(const json& cases, const std::string& pointer) {
  if (!cases.is_array() || cases.empty()) return Status::invalid(pointer, "must be a non-empty array of cases");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    Status s = check_dotted_keys(cases[i], pointer + "/" + std::to_string(i));
    if (!s) return s;
  }
  return Status::ok();
}

Status check_grid(const json& grid, const std::string& pointer) {
  Status s = check_dotted_keys(grid, pointer);
  if (!s) return s;
  if (grid.empty()) return Status::invalid(pointer, "a grid needs at least one parameter");
  for (const auto& item : grid.items()) {
    if (!item.value().is_array() || item.value().empty()) {
      return Status::invalid(pointer + "/" + json_pointer_token(item.key()), "must be a non-empty array of values");
    }
  }
  return Status::ok();
}

Status check_exclude(const json& exclude, const json& grid, const std::string& pointer) {
  if (!exclude.is_array()) return Status::invalid(pointer, "must be an array of partial grid points");
  for (std::size_t i = 0; i < exclude.size(); ++i) {
    std::string at = pointer + "/" + std::to_string(i);
    Status s = check_dotted_keys(exclude[i], at);
    if (!s) return s;
    if (exclude[i].empty()) return Status::invalid(at, "an exclusion needs at least one parameter");
    for (const auto& item : exclude[i].items()) {
      if (!grid.contains(item.key())) {
        return Status::invalid(at + "/" + json_pointer_token(item.key()),
                               "'" + item.key() + "' is not a grid parameter");
      }
    }
  }
  return Status::ok();
}

Status check_group(const json& group, const std::string& pointer) {
  if (!group.is_object()) return Status::invalid(pointer, "a group must be an object");
  Status s = check_keys(group, pointer, {"name", "description", "overrides", "cases", "grid", "exclude"});
  if (!s) return s;
  for (const char* key : {"name", "description"}) {
    if (group.contains(key) && !group[key].is_string()) return Status::invalid(pointer + "/" + key, "must be a string");
  }
  if (group.contains("overrides") && !(s = check_dotted_keys(group["overrides"], pointer + "/overrides"))) return s;
  bool has_cases = group.contains("cases"), has_grid = group.contains("grid");
  if (has_cases == has_grid) return Status::invalid(pointer, "a group needs exactly one of 'cases' or 'grid'");
  if (has_cases) {
    if (group.contains("exclude")) return Status::invalid(pointer + "/exclude", "'exclude' applies to a grid only");
    return check_cases(group["cases"], pointer + "/cases");
  }
  if (!(s = check_grid(group["grid"], pointer + "/grid"))) return s;
  if (group.contains("exclude")) return check_exclude(group["exclude"], group["grid"], pointer + "/exclude");
  return Status::ok();
}

// Length in code points, as JSON Schema's maxLength counts (the text is valid UTF-8 once parsed).
std::size_t code_points(const std::string& s) {
  std::size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

Status check_campaign(const json& doc) {
  if (!doc.is_object()) return Status::invalid("", "a campaign must be a JSON object");
  Status s = check_keys(doc, "", {"name", "description", "base", "groups"});
  if (!s) return s;
  if (!doc.contains("name") || !doc["name"].is_string() || doc["name"].get<std::string>().empty() ||
      code_points(doc["name"].get<std::string>()) > 200) {
    return Status::invalid("/name", "a campaign needs a name: a string of 1 to 200 characters");
  }
  if (doc.contains("description") && !doc["description"].is_string()) {
    return Status::invalid("/description", "must be a string");
  }
  if (doc.contains("base") && !doc["base"].is_object()) return Status::invalid("/base", "must be a scene object");
  if (!doc.contains("groups") || !doc["groups"].is_array() || doc["groups"].empty()) {
    return Status::invalid("/groups", "must be a non-empty array of groups");
  }
  for (std::size_t i = 0; i < doc["groups"].size(); ++i) {
    if (!(s = check_group(doc["groups"][i], "/groups/" + std::to_string(i)))) return s;
  }
  return Status::ok();
}

// The number of points a group produces before exclusions, capped at `cap` + 1.
std::size_t group_points(const json& group, std::size_t cap) {
  if (group.contains("cases")) return group["cases"].size();
  std::size_t n = 1;
  for (const auto& item : group["grid"].items()) {
    n *= item.value().size();
    if (n > cap) return cap + 1;
  }
  return n;
}

// One point: the dotted keys it sets and where in the campaign each value came from.
struct Point {
  json values = json::object();
  std::map<std::string, std::string> origin;  // dotted key -> campaign pointer
};

void add_values(Point& point, const json& obj, const std::string& pointer) {
  for (const auto& item : obj.items()) {
    point.values[item.key()] = item.value();
    point.origin[item.key()] = pointer + "/" + json_pointer_token(item.key());
  }
}

// A key for JSON equality as nlohmann's == has it (numbers compare by value: 300 == 300.0).
std::string value_key(const json& v) {
  if (v.is_number()) {
    double d = v.get<double>();
    if (d == 0) d = 0;  // -0.0 == 0.0
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "n%a", d);
    return buffer;
  }
  std::string key = v.dump();
  key.insert(key.begin(), 'v');
  return key;
}

// The work a campaign's grids and exclusions may cost (points x parameters plus the points each
// exclusion removes, counted before any is done), so that a small document cannot make the
// daemon spin: far above what a real campaign needs (Table 2: about 500).
constexpr std::size_t kExpansionBudget = 20'000'000;

// The grid's points in row-major order of its keys as written (first key varies slowest), less
// the excluded ones. Each exclusion marks the points it matches directly (the product of its
// matching indices), so the cost is what it removes, not points x exclusions.
Result<std::vector<Point>> grid_points(const json& grid, const json& exclude, const std::string& pointer,
                                       std::size_t& budget) {
  std::vector<std::pair<std::string, const json*>> axes;
  for (const auto& item : grid.items()) axes.emplace_back(item.key(), &item.value());
  std::size_t total = 1;
  for (const auto& axis : axes) total *= axis.second->size();
  auto spend = [&](std::size_t cost) {
    if (cost > budget) return false;
    budget -= cost;
    return true;
  };
  auto too_costly = [&] {
    return Status::invalid(pointer, "expanding this grid and its exclusions would take more than " +
                                        std::to_string(kExpansionBudget) +
                                        " steps; use fewer parameters or exclusions");
  };
  if (!spend(total * (axes.size() + 1))) return too_costly();
  std::vector<std::size_t> stride(axes.size(), 1);
  for (std::size_t a = axes.size(); a-- > 1;) stride[a - 1] = stride[a] * axes[a].second->size();
  std::vector<std::unordered_map<std::string, std::vector<std::size_t>>> where(axes.size());
  std::map<std::string, std::size_t> axis_of;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    axis_of[axes[a].first] = a;
    for (std::size_t i = 0; i < axes[a].second->size(); ++i) where[a][value_key((*axes[a].second)[i])].push_back(i);
  }
  std::vector<char> dropped(total, 0);
  for (const json& rule : exclude) {
    // The indices each axis may take under this rule: its matches, or every index.
    std::vector<const std::vector<std::size_t>*> fixed(axes.size(), nullptr);
    std::size_t cost = axes.size() + 1;
    bool matches = true;
    for (const auto& item : rule.items()) {
      std::size_t a = axis_of.at(item.key());
      auto it = where[a].find(value_key(item.value()));
      if (it == where[a].end()) {
        matches = false;
        break;
      }
      fixed[a] = &it->second;
    }
    std::size_t removes = matches ? 1 : 0;
    for (std::size_t a = 0; a < axes.size() && matches; ++a)
      removes *= fixed[a] ? fixed[a]->size() : axes[a].second->size();
    if (!spend(cost + removes)) return too_costly();
    if (!matches) continue;
    std::vector<std::size_t> at(axes.size(), 0);
    while (true) {
      std::size_t index = 0;
      for (std::size_t a = 0; a < axes.size(); ++a) index += stride[a] * (fixed[a] ? (*fixed[a])[at[a]] : at[a]);
      dropped[index] = 1;
      std::size_t a = axes.size();
      while (a > 0) {
        --a;
        std::size_t size = fixed[a] ? fixed[a]->size() : axes[a].second->size();
        if (++at[a] < size) break;
        at[a] = 0;
        if (a == 0) {
          a = axes.size() + 1;
          break;
        }
      }
      if (a == axes.size() + 1 || axes.empty()) break;
    }
  }
  std::vector<Point> points;
  for (std::size_t index = 0; index < total; ++index) {
    if (dropped[index]) continue;
    Point p;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      std::size_t i = (index / stride[a]) % axes[a].second->size();
      p.values[axes[a].first] = (*axes[a].second)[i];
      p.origin[axes[a].first] = pointer + "/" + json_pointer_token(axes[a].first) + "/" + std::to_string(i);
    }
    points.push_back(std::move(p));
  }
  return points;
}

Result<std::vector<Point>> group_point_list(const json& group, const std::string& pointer, std::size_t& budget) {
  if (group.contains("grid")) {
    return grid_points(group["grid"], group.value("exclude", json::array()), pointer + "/grid", budget);
  }
  std::vector<Point> points;
  for (std::size_t i = 0; i < group["cases"].size(); ++i) {
    Point p;
    add_values(p, group["cases"][i], pointer + "/cases/" + std::to_string(i));
    points.push_back(std::move(p));
  }
  return points;
}

Result<ExpandedJob> expand_point(const json& base, const Point& overrides, const Point& point,
                                 std::size_t group_index) {
  json scene = base;
  Provenance provenance;
  json parameters = json::object();
  for (const Point* layer : {&overrides, &point}) {
    for (const auto& item : layer->values.items()) {
      const std::string& origin = layer->origin.at(item.key());
      Status s = apply_dotted(scene, item.key(), item.value(), origin);
      if (!s) return s;
      provenance[scene_pointer(item.key())] = origin;
      parameters[item.key()] = item.value();
    }
  }
  Result<Scene> parsed = scene_from_json(scene);
  if (!parsed) {
    const Status& e = parsed.status();
    return Status(e.code(), e.message(), campaign_pointer(provenance, e.field()));
  }
  ExpandedJob job;
  job.canonical = canonical_scene_text(*parsed);
  job.key = job_key(job.canonical, engine_version());
  job.scene = std::move(parsed.value());
  job.parameters = std::move(parameters);
  job.group = group_index;
  return job;
}

}  // namespace

Status apply_dotted(json& scene, const std::string& dotted, const json& value, const std::string& pointer) {
  std::vector<std::string> parts = split_dotted(dotted);
  json* at = &scene;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!at->contains(parts[i])) (*at)[parts[i]] = json::object();
    at = &(*at)[parts[i]];
    if (!at->is_object()) {
      return Status::invalid(pointer, "'" + dotted + "' passes through '" + parts[i] + "', which is not an object");
    }
  }
  (*at)[parts.back()] = value;
  return Status::ok();
}

Result<ExpandedCampaign> expand_campaign(const json& doc, const CampaignLimits& limits) {
  Status s = check_campaign(doc);
  if (!s) return s;
  const json& groups = doc["groups"];
  if (groups.size() > limits.max_groups) {
    return Status::invalid("/groups", "a campaign holds at most " + std::to_string(limits.max_groups) + " groups");
  }
  std::size_t total = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    total += group_points(groups[g], limits.max_jobs);
    if (total > limits.max_jobs) {
      return Status::invalid("/groups/" + std::to_string(g), "the campaign would have more than " +
                                                                 std::to_string(limits.max_jobs) +
                                                                 " jobs (grids count before exclusions)");
    }
  }
  ExpandedCampaign out;
  std::size_t budget = kExpansionBudget;
  out.name = doc["name"].get<std::string>();
  json base = doc.value("base", json::object());
  std::set<std::string> seen;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::string pointer = "/groups/" + std::to_string(g);
    Point overrides;
    if (groups[g].contains("overrides")) add_values(overrides, groups[g]["overrides"], pointer + "/overrides");
    Result<std::vector<Point>> points = group_point_list(groups[g], pointer, budget);
    if (!points) return points.status();
    for (const Point& point : points.value()) {
      Result<ExpandedJob> job = expand_point(base, overrides, point, g);
      if (!job) return job.status();
      ++out.points;
      if (seen.insert(job->key).second) out.jobs.push_back(std::move(job.value()));
    }
  }
  return out;
}

}  // namespace pdsfem::service
