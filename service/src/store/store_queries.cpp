// The store's read-only views, as the JSON the HTTP API returns: campaigns with counts per state
// and progress, jobs with their progress, attempts and result, and result rows for queries.
#include <cstdio>

#include "store/job_key.h"
#include "store/sqlite_store.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;

json optional_number(const Statement& q, int column) {
  if (q.is_null(column)) return nullptr;
  return q.real(column);
}

// JSON text that the store wrote; text that does not parse, or a result whose checksum does not
// match, means the database was damaged: that is an error, never an invalid or silently empty body.
json stored_json(const std::string& text, const std::string& what, std::string& damage) {
  json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded()) {
    if (damage.empty()) damage = what + " is not valid JSON";
    return nullptr;
  }
  return doc;
}

json stored_result(const Statement& q, int json_column, int checksum_column, std::int64_t job_id, std::string& damage) {
  std::string text = q.text(json_column);
  if (!q.is_null(checksum_column) && sha256_hex(text) != q.text(checksum_column)) {
    if (damage.empty()) damage = "the stored result of job " + std::to_string(job_id) + " fails its checksum";
    return nullptr;
  }
  return stored_json(text, "the stored result of job " + std::to_string(job_id), damage);
}

Status damaged(const std::string& damage) {
  std::fprintf(stderr, "pdsfem serve: the database is damaged: %s\n", damage.c_str());
  return Status::corrupt("the database is damaged: " + damage);
}

constexpr const char* kJobColumns =
    "j.id, j.key, j.state, j.parameters, j.progress, j.simulated_time, j.end_time, j.step, j.steps_per_second,"
    " j.eta_seconds, j.failures, j.max_attempts, j.reason, j.created_at, j.updated_at,"
    " (SELECT count(*) FROM attempts a WHERE a.job_id=j.id),"
    " (SELECT max(a.started_at) FROM attempts a WHERE a.job_id=j.id), r.wall_time,"
    " j.impactor_diameter, j.impactor_edge_distance, j.impactor_velocity, j.mesh_fine_spacing";

json job_from_row(const Statement& q, std::string& damage) {
  json progress = {{"fraction", q.real(4)},
                   {"simulated_time", optional_number(q, 5)},
                   {"end_time", optional_number(q, 6)},
                   {"step", q.is_null(7) ? json(nullptr) : json(q.integer(7))},
                   {"steps_per_second", optional_number(q, 8)},
                   {"eta_seconds", optional_number(q, 9)}};
  return {{"id", q.integer(0)},
          {"key", q.text(1)},
          {"state", q.text(2)},
          {"parameters", stored_json(q.text(3), "the parameters of job " + std::to_string(q.integer(0)), damage)},
          {"progress", progress},
          {"failures", q.integer(10)},
          {"max_attempts", q.integer(11)},
          {"reason", q.is_null(12) ? json(nullptr) : json(q.text(12))},
          {"created_at", q.real(13)},
          {"updated_at", q.real(14)},
          {"attempts_made", q.integer(15)},
          {"last_started_at", optional_number(q, 16)},
          {"wall_time", optional_number(q, 17)},
          // The scene's values of the parameters a campaign grid usually spans, whether the
          // campaign set them or the base scene did: the dashboard lays Table 2 out from these.
          {"point",
           {{"impactor.diameter", optional_number(q, 18)},
            {"impactor.edge_distance", optional_number(q, 19)},
            {"impactor.velocity", optional_number(q, 20)},
            {"mesh.fine_spacing", optional_number(q, 21)}}}};
}

}  // namespace

Result<json> JobStore::campaign_locked(std::int64_t id) {
  Result<Statement> c = db_.prepare("SELECT id, name, created_at FROM campaigns WHERE id=?");
  if (!c) return c.status();
  c->bind(1, id);
  if (!c->step()) return c->status().is_ok() ? Result<json>(json(nullptr)) : c->status();
  json counts = json::object();
  for (const char* state : kJobStates) counts[state] = 0;
  Result<Statement> q = db_.prepare(
      "SELECT j.state, count(*), sum(j.progress) FROM campaign_jobs cj JOIN jobs j ON j.id=cj.job_id"
      " WHERE cj.campaign_id=? GROUP BY j.state");
  if (!q) return q.status();
  q->bind(1, id);
  std::int64_t total = 0, finished = 0;
  double progress = 0;
  while (q->step()) {
    std::string state = q->text(0);
    std::int64_t n = q->integer(1);
    counts[state] = n;
    total += n;
    if (is_terminal_state(state)) finished += n;
    // Finished jobs count as done whatever their last progress line said.
    progress += is_terminal_state(state) ? static_cast<double>(n) : q->real(2);
  }
  if (!q->status()) return q->status();
  // Pictures still to draw: a page showing the campaign hears of each picture as it lands.
  Result<Statement> p = db_.prepare(
      "SELECT count(*) FROM campaign_jobs cj JOIN results r ON r.job_id=cj.job_id"
      " WHERE cj.campaign_id=? AND r.pictures_state IN ('PENDING', 'RENDERING')");
  if (!p) return p.status();
  p->bind(1, id);
  std::int64_t pictures_pending = p->step() ? p->integer(0) : 0;
  if (!p->status()) return p->status();
  return json{{"id", c->integer(0)},
              {"name", c->text(1)},
              {"created_at", c->real(2)},
              {"jobs", total},
              {"counts", counts},
              {"progress", total ? progress / static_cast<double>(total) : 1.0},
              {"finished", finished == total},
              {"pictures_pending", pictures_pending}};
}

Result<json> JobStore::list_campaigns(int limit, int offset) {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare("SELECT id FROM campaigns ORDER BY id DESC LIMIT ? OFFSET ?");
  if (!q) return q.status();
  q->bind(1, std::int64_t{limit}).bind(2, std::int64_t{offset});
  std::vector<std::int64_t> ids;
  while (q->step()) ids.push_back(q->integer(0));
  if (!q->status()) return q->status();
  json list = json::array();
  for (std::int64_t id : ids) {
    Result<json> c = campaign_locked(id);
    if (!c) return c.status();
    list.push_back(std::move(c.value()));
  }
  json out = {{"campaigns", list}};
  out["next_offset"] = static_cast<int>(ids.size()) == limit ? json(offset + limit) : json(nullptr);
  return out;
}

Result<std::optional<json>> JobStore::campaign(std::int64_t id) {
  std::lock_guard lock(mutex_);
  Result<json> c = campaign_locked(id);
  if (!c) return c.status();
  if (c->is_null()) return std::optional<json>{};
  return std::optional<json>(std::move(c.value()));
}

Result<json> JobStore::list_jobs(const Filter& filter, std::int64_t after_id, int limit) {
  std::lock_guard lock(mutex_);
  Result<Statement> q =
      db_.prepare(std::string("SELECT ") + kJobColumns + " FROM jobs j LEFT JOIN results r ON r.job_id=j.id WHERE (" +
                  filter.where + ") AND j.id > ? ORDER BY j.id LIMIT ?");
  if (!q) return q.status();
  q->bind_all(filter.values);
  int n = static_cast<int>(filter.values.size());
  q->bind(n + 1, after_id).bind(n + 2, std::int64_t{limit});
  json jobs = json::array();
  std::string damage;
  while (q->step()) jobs.push_back(job_from_row(*q, damage));
  if (!q->status()) return q->status();
  if (!damage.empty()) return damaged(damage);
  json out = {{"jobs", jobs}};
  out["next_after"] = static_cast<int>(jobs.size()) == limit ? jobs.back()["id"] : json(nullptr);
  return out;
}

Result<std::optional<json>> JobStore::job(std::int64_t id) {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare(std::string("SELECT ") + kJobColumns +
                                    ", j.scene, r.json, r.checksum FROM jobs j"
                                    " LEFT JOIN results r ON r.job_id=j.id WHERE j.id=?");
  if (!q) return q.status();
  q->bind(1, id);
  if (!q->step()) return q->status().is_ok() ? Result<std::optional<json>>(std::optional<json>{}) : q->status();
  std::string damage;
  json job = job_from_row(*q, damage);
  job["scene"] = stored_json(q->text(22), "the scene of job " + std::to_string(id), damage);
  job["result"] = q->is_null(23) ? json(nullptr) : stored_result(*q, 23, 24, id, damage);
  if (!damage.empty()) return damaged(damage);
  Result<Statement> a = db_.prepare(
      "SELECT number, state, mode, started_at, ended_at, exit_status, reason, last_checkpoint, executor, handle,"
      " executor_state FROM attempts WHERE job_id=? ORDER BY number");
  if (!a) return a.status();
  a->bind(1, id);
  json attempts = json::array();
  while (a->step()) {
    attempts.push_back({{"number", a->integer(0)},
                        {"state", a->text(1)},
                        {"mode", a->is_null(2) ? json(nullptr) : json(a->text(2))},
                        {"started_at", a->real(3)},
                        {"ended_at", optional_number(*a, 4)},
                        {"exit_status", a->is_null(5) ? json(nullptr) : json(a->integer(5))},
                        {"reason", a->is_null(6) ? json(nullptr) : json(a->text(6))},
                        {"last_checkpoint", a->is_null(7) ? json(nullptr) : json(a->text(7))},
                        {"executor", a->is_null(8) ? json(nullptr) : json(a->text(8))},
                        {"handle", a->is_null(9) ? json(nullptr) : json(a->text(9))},
                        {"executor_state", a->is_null(10) ? json(nullptr) : json(a->text(10))}});
  }
  job["attempts"] = attempts;
  Result<Statement> c = db_.prepare("SELECT campaign_id FROM campaign_jobs WHERE job_id=? ORDER BY campaign_id");
  if (!c) return c.status();
  c->bind(1, id);
  json campaigns = json::array();
  while (c->step()) campaigns.push_back(c->integer(0));
  job["campaigns"] = campaigns;
  return std::optional<json>(std::move(job));
}

Result<std::optional<std::string>> JobStore::artifact_folder(std::int64_t job_id) {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare(
      "SELECT a.folder FROM attempts a LEFT JOIN results r ON r.attempt_id=a.id WHERE a.job_id=? AND a.folder IS NOT "
      "NULL"
      " ORDER BY (r.job_id IS NOT NULL) DESC, a.number DESC LIMIT 1");
  if (!q) return q.status();
  q->bind(1, job_id);
  if (!q->step())
    return q->status().is_ok() ? Result<std::optional<std::string>>(std::optional<std::string>{}) : q->status();
  return std::optional<std::string>(q->text(0));
}

Result<std::vector<json>> JobStore::results(const Filter& filter, int limit) {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare(
      "SELECT j.id, j.key, j.parameters, j.impactor_diameter, j.impactor_edge_distance, j.impactor_velocity,"
      " j.mesh_fine_spacing, r.json, r.checksum FROM jobs j JOIN results r ON r.job_id=j.id WHERE (" +
      filter.where + ") ORDER BY j.id LIMIT ?");
  if (!q) return q.status();
  q->bind_all(filter.values);
  q->bind(static_cast<int>(filter.values.size()) + 1, std::int64_t{limit});
  std::vector<json> rows;
  std::string damage;
  while (q->step()) {
    std::int64_t id = q->integer(0);
    rows.push_back({{"job_id", id},
                    {"key", q->text(1)},
                    {"parameters", stored_json(q->text(2), "the parameters of job " + std::to_string(id), damage)},
                    {"impactor.diameter", q->real(3)},
                    {"impactor.edge_distance", q->real(4)},
                    {"impactor.velocity", q->real(5)},
                    {"mesh.fine_spacing", q->real(6)},
                    {"result", stored_result(*q, 7, 8, id, damage)}});
  }
  if (!q->status()) return q->status();
  if (!damage.empty()) return damaged(damage);
  return rows;
}

Result<json> JobStore::state_counts() {
  std::lock_guard lock(mutex_);
  json counts = json::object();
  for (const char* state : kJobStates) counts[state] = 0;
  Result<Statement> q = db_.prepare("SELECT state, count(*) FROM jobs GROUP BY state");
  if (!q) return q.status();
  while (q->step()) counts[q->text(0)] = q->integer(1);
  if (!q->status()) return q->status();
  Result<Statement> c = db_.prepare(
      "SELECT (SELECT count(*) FROM campaigns), (SELECT count(*) FROM results),"
      " (SELECT count(*) FROM attempts),"
      " (SELECT count(*) FROM results WHERE pictures_state IN ('PENDING', 'RENDERING'))");
  if (!c) return c.status();
  c->step();
  return json{{"jobs", counts},
              {"campaigns", c->integer(0)},
              {"results", c->integer(1)},
              {"attempts", c->integer(2)},
              {"pictures_pending", c->integer(3)}};
}

Result<std::map<std::string, JobStore::KnownJob>> JobStore::jobs_by_key(const std::vector<std::string>& keys) {
  std::lock_guard lock(mutex_);
  std::map<std::string, KnownJob> known;
  for (const std::string& key : keys) {  // a statement a key: Statement has no reset, and this is not hot
    Result<Statement> one = db_.prepare("SELECT id, state FROM jobs WHERE key=?");
    if (!one) return one.status();
    one->bind(1, key);
    if (one->step()) known[key] = {one->integer(0), one->text(1)};
    if (!one->status()) return one->status();
  }
  return known;
}

}  // namespace pdsfem::service
