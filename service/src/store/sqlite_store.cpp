// The store's schema, migrations and state transitions (see sqlite_store.h). The read-only views
// for the HTTP API are in store_queries.cpp. Every transition is one IMMEDIATE transaction, so a
// crash leaves either the old state or the new one, never half of a submission.
#include "store/sqlite_store.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>

#include "store/job_key.h"

namespace pdsfem::service {
namespace {

using nlohmann::json;

// Migration i brings the database from user_version i to i + 1. Append; never edit one.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE campaigns(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL,
  document TEXT NOT NULL,
  created_at REAL NOT NULL,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT);
CREATE TABLE jobs(
  id INTEGER PRIMARY KEY,
  key TEXT NOT NULL UNIQUE,
  scene TEXT NOT NULL,
  parameters TEXT NOT NULL,
  state TEXT NOT NULL,
  impactor_diameter REAL, impactor_velocity REAL, impactor_edge_distance REAL, impactor_density REAL,
  mesh_fine_spacing REAL, mesh_coarse_spacing REAL, plate_x REAL, plate_y REAL, plate_z REAL,
  failures INTEGER NOT NULL DEFAULT 0,
  max_attempts INTEGER NOT NULL,
  reason TEXT,
  progress REAL NOT NULL DEFAULT 0,
  simulated_time REAL, end_time REAL, step INTEGER, steps_per_second REAL, eta_seconds REAL,
  created_at REAL NOT NULL,
  updated_at REAL NOT NULL);
CREATE INDEX jobs_state ON jobs(state, id);
CREATE INDEX jobs_impactor_diameter ON jobs(impactor_diameter);
CREATE INDEX jobs_impactor_velocity ON jobs(impactor_velocity);
CREATE INDEX jobs_impactor_edge_distance ON jobs(impactor_edge_distance);
CREATE TABLE campaign_jobs(
  campaign_id INTEGER NOT NULL REFERENCES campaigns(id),
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  position INTEGER NOT NULL,
  PRIMARY KEY(campaign_id, job_id));
CREATE INDEX campaign_jobs_job ON campaign_jobs(job_id);
CREATE TABLE attempts(
  id INTEGER PRIMARY KEY,
  job_id INTEGER NOT NULL REFERENCES jobs(id),
  number INTEGER NOT NULL,
  state TEXT NOT NULL,
  mode TEXT,
  folder TEXT,
  pid INTEGER, pid_start TEXT,
  started_at REAL NOT NULL, ended_at REAL,
  exit_status INTEGER,
  reason TEXT,
  last_checkpoint TEXT,
  UNIQUE(job_id, number));
CREATE TABLE leases(
  attempt_id INTEGER PRIMARY KEY REFERENCES attempts(id),
  owner TEXT NOT NULL,
  expires_at REAL NOT NULL);
CREATE TABLE results(
  job_id INTEGER PRIMARY KEY REFERENCES jobs(id),
  attempt_id INTEGER NOT NULL REFERENCES attempts(id),
  json TEXT NOT NULL,
  peak_force REAL, hertz_peak_force REAL, contact_time REAL, broken_facets INTEGER, crack_area REAL,
  morphology TEXT, wall_time REAL, nodes INTEGER, steps INTEGER, state_hash TEXT,
  recorded_at REAL NOT NULL);
)sql",
    // 2: a SHA-256 of each stored result's text, checked on every read; and a mark on a CANCELING
    // job that was submitted again, so that it runs again once its canceled attempt has stopped.
    R"sql(
ALTER TABLE results ADD COLUMN checksum TEXT;
ALTER TABLE jobs ADD COLUMN requeue INTEGER NOT NULL DEFAULT 0;
)sql",
    // 3: pictures drawn after the run, off its critical path: NULL (nothing to draw, or drawn by the
    // run itself), PENDING, RENDERING (by pictures_owner), DONE; pictures_tries counts the starts.
    R"sql(
ALTER TABLE results ADD COLUMN pictures_state TEXT;
ALTER TABLE results ADD COLUMN pictures_owner TEXT;
ALTER TABLE results ADD COLUMN pictures_tries INTEGER NOT NULL DEFAULT 0;
CREATE INDEX results_pictures ON results(pictures_state, job_id);
)sql",
    // 4: an attempt is keyed by (executor, handle) instead of a pid: "local" runs by "PID:START",
    // "slurm" runs by their Slurm job id. No two live attempts share a key; executor_state is the
    // executor's own word for where the run stands ("PENDING", "RUNNING", "NODE_FAIL", ...).
    R"sql(
ALTER TABLE attempts ADD COLUMN executor TEXT;
ALTER TABLE attempts ADD COLUMN handle TEXT;
ALTER TABLE attempts ADD COLUMN executor_state TEXT;
UPDATE attempts SET executor='local', handle=CAST(pid AS TEXT) || ':' || coalesce(pid_start, '') WHERE pid IS NOT NULL;
CREATE UNIQUE INDEX attempts_live_handle ON attempts(executor, handle) WHERE ended_at IS NULL AND handle IS NOT NULL;
)sql",
};

// PRAGMA application_id of a pdsfem store ("PDSF"), so that a foreign SQLite file is told apart.
constexpr std::int64_t kApplicationId = 0x50445346;
const char* const kTables[] = {"campaigns", "jobs", "campaign_jobs", "attempts", "leases", "results"};

SqlValue number_or_null(const json& doc, const char* key) {
  if (doc.contains(key) && doc[key].is_number()) return doc[key].get<double>();
  return std::monostate{};
}

SqlValue integer_or_null(const json& doc, const char* key) {
  if (doc.contains(key) && doc[key].is_number()) return static_cast<std::int64_t>(doc[key].get<double>());
  return std::monostate{};
}

SqlValue text_or_null(const json& doc, const char* key) {
  if (doc.contains(key) && doc[key].is_string()) return doc[key].get<std::string>();
  return std::monostate{};
}

SqlValue optional_value(const std::optional<double>& v) {
  if (v) return *v;
  return std::monostate{};
}

}  // namespace

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Result<std::unique_ptr<JobStore>> JobStore::open(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) return Status::corrupt(path + " is not a regular file");
    if (st.st_size == 0) {
      return Status::corrupt(path +
                             " is empty (0 bytes), not a pdsfem database; refusing to start a new store over it" +
                             " (move it away to start afresh)");
    }
    char header[16] = {};
    std::ifstream in(path, std::ios::binary);
    in.read(header, sizeof header);
    if (in.gcount() != sizeof header || std::string(header, sizeof header) != std::string("SQLite format 3\0", 16))
      return Status::corrupt(path + " is not an SQLite database; refusing to use it");
  }
  Result<Database> db = Database::open(path);
  if (!db) return db.status();
  std::unique_ptr<JobStore> store(new JobStore(std::move(db.value())));
  // The change feed hears of every changed row and every commit and rollback, autocommit
  // statements included. The commit hook returns 0: the commit goes on.
  sqlite3_update_hook(
      store->db_.handle(),
      [](void* feed, int, const char*, const char* table, sqlite3_int64) {
        static_cast<ChangeFeed*>(feed)->on_row_changed(table);
      },
      &store->changes_);
  sqlite3_commit_hook(
      store->db_.handle(),
      [](void* feed) {
        static_cast<ChangeFeed*>(feed)->on_commit();
        return 0;
      },
      &store->changes_);
  sqlite3_rollback_hook(
      store->db_.handle(), [](void* feed) { static_cast<ChangeFeed*>(feed)->on_rollback(); }, &store->changes_);
  Status s = store->check_identity(path);
  if (!s) return s;
  // WAL lets readers proceed during a write; FULL syncs the WAL at every commit, so an accepted
  // submission is on disk before the client hears of it.
  s = store->db_.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=FULL; PRAGMA foreign_keys=ON;");
  if (!s) return s;
  if (!(s = store->migrate())) return s;
  if (!(s = store->backfill_checksums())) return s;
  return store;
}

Status JobStore::check_identity(const std::string& path) {
  Result<Statement> check = db_.prepare("PRAGMA quick_check");
  if (!check) return Status::corrupt(path + " cannot be read as a database: " + check.status().message());
  std::string problems;
  int rows = 0;
  while (check->step()) {
    std::string line = check->text(0);
    if (line != "ok" && ++rows <= 3) problems += (problems.empty() ? "" : "; ") + line;
  }
  if (!check->status()) return Status::corrupt(path + " is damaged: " + check->status().message());
  if (!problems.empty()) return Status::corrupt(path + " fails PRAGMA quick_check: " + problems);
  Result<Statement> q = db_.prepare(
      "SELECT (SELECT application_id FROM pragma_application_id), (SELECT user_version FROM pragma_user_version),"
      " (SELECT count(*) FROM sqlite_schema WHERE type='table')");
  if (!q || !q->step()) return Status::corrupt(path + " cannot be read: " + (q ? q->status() : q.status()).message());
  std::int64_t app = q->integer(0), version = q->integer(1), tables = q->integer(2);
  if (app != kApplicationId && app != 0)
    return Status::corrupt(path + " belongs to another application (application_id " + std::to_string(app) + ")");
  if (app == 0 && version == 0 && tables > 0)
    return Status::corrupt(path + " holds tables that are not a pdsfem store's; refusing to use it");
  if (app == 0 && version > 0) {  // a store of an earlier build: its tables must be there
    for (const char* table : kTables) {
      Result<Statement> t = db_.prepare("SELECT 1 FROM sqlite_schema WHERE type='table' AND name=?");
      if (!t) return t.status();
      t->bind(1, std::string(table));
      if (!t->step()) return Status::corrupt(path + " has no table '" + table + "': not a pdsfem store");
    }
  }
  return db_.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
}

Status JobStore::backfill_checksums() {
  Result<Statement> q = db_.prepare("SELECT job_id, json FROM results WHERE checksum IS NULL");
  if (!q) return q.status();
  std::vector<std::pair<std::int64_t, std::string>> rows;
  while (q->step()) rows.emplace_back(q->integer(0), sha256_hex(q->text(1)));
  if (!q->status()) return q->status();
  for (const auto& [id, sum] : rows) {
    Status s = db_.exec("UPDATE results SET checksum=? WHERE job_id=?", {sum, id});
    if (!s) return s;
  }
  return Status::ok();
}

Status JobStore::probe() {
  std::lock_guard lock(mutex_);
  for (const char* table : kTables) {
    Result<Statement> q = db_.prepare(std::string("SELECT count(*) FROM ") + table);
    if (!q) return q.status();
    if (!q->step()) return q->status().is_ok() ? Status::io(std::string("no count of ") + table) : q->status();
  }
  return Status::ok();
}

Status JobStore::migrate() {
  Result<Statement> version = db_.prepare("PRAGMA user_version");
  if (!version || !version->step()) return Status::io("cannot read the database's user_version");
  std::int64_t current = version->integer(0);
  constexpr std::int64_t kLatest = sizeof(kMigrations) / sizeof(kMigrations[0]);
  if (current > kLatest) {
    return Status::io("the database has schema version " + std::to_string(current) + ", newer than this build's " +
                      std::to_string(kLatest));
  }
  for (std::int64_t v = current; v < kLatest; ++v) {
    Transaction tx(db_);
    Status s = tx.begin_status();
    if (s) s = db_.exec(kMigrations[v]);
    if (s) s = db_.exec("PRAGMA user_version = " + std::to_string(v + 1));
    if (s) s = tx.commit();
    if (!s) return Status::io("migration " + std::to_string(v + 1) + ": " + s.message());
  }
  return Status::ok();
}

Result<std::int64_t> JobStore::insert_or_reuse_job(const ExpandedJob& job, int max_attempts, bool& is_new) {
  const Scene& s = job.scene;
  double t = now_seconds();
  Status st = db_.exec(
      "INSERT OR IGNORE INTO jobs(key, scene, parameters, state, impactor_diameter, impactor_velocity,"
      " impactor_edge_distance, impactor_density, mesh_fine_spacing, mesh_coarse_spacing, plate_x, plate_y, plate_z,"
      " max_attempts, created_at, updated_at) VALUES(?,?,?,'QUEUED',?,?,?,?,?,?,?,?,?,?,?,?)",
      {job.key, job.canonical, job.parameters.dump(), s.impactor.diameter, s.impactor.velocity,
       s.impactor.edge_distance, s.impactor.density, s.mesh.fine_spacing, s.mesh.coarse_spacing, s.plate.size[0],
       s.plate.size[1], s.plate.size[2], std::int64_t{max_attempts}, t, t});
  if (!st) return st;
  is_new = db_.changes() > 0;
  // A job that ended without a result (canceled or failed) runs again when submitted again.
  if (!is_new) {
    st = db_.exec(
        "UPDATE jobs SET state='QUEUED', failures=0, reason=NULL, progress=0, max_attempts=?, updated_at=?"
        " WHERE key=? AND state IN ('CANCELED','EXECUTOR_ERROR','SYSTEM_ERROR')",
        {std::int64_t{max_attempts}, t, job.key});
    if (!st) return st;
    is_new = db_.changes() > 0;
  }
  // A job being canceled runs again once its attempt has stopped: the new submission asked for it.
  if (!is_new) {
    st = db_.exec(
        "UPDATE jobs SET requeue=1, failures=0, max_attempts=?, updated_at=? WHERE key=? AND state='CANCELING'",
        {std::int64_t{max_attempts}, t, job.key});
    if (!st) return st;
    is_new = db_.changes() > 0;
  }
  Result<Statement> id = db_.prepare("SELECT id FROM jobs WHERE key=?");
  if (!id) return id.status();
  id->bind(1, job.key);
  if (!id->step()) return Status::io("job vanished after insert");
  return id->integer(0);
}

Result<SubmitOutcome> JobStore::submit(const SubmitRequest& request, const std::vector<ExpandedJob>& jobs) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.begin_status()) return tx.begin_status();
  SubmitOutcome out;
  if (!request.idempotency_key.empty()) {
    Result<Statement> q = db_.prepare("SELECT id, request_hash FROM campaigns WHERE idempotency_key=?");
    if (!q) return q.status();
    q->bind(1, request.idempotency_key);
    if (q->step()) {
      out.campaign_id = q->integer(0);
      std::string stored = q->text(1);
      out.conflict = stored != request.request_hash && stored != request.raw_hash;
      return out;
    }
  }
  SqlValue key = request.idempotency_key.empty() ? SqlValue{} : SqlValue{request.idempotency_key};
  Status s =
      db_.exec("INSERT INTO campaigns(name, document, created_at, idempotency_key, request_hash) VALUES(?,?,?,?,?)",
               {request.name, request.document, now_seconds(), key, request.request_hash});
  if (!s) return s;
  out.campaign_id = db_.last_insert_id();
  out.created = true;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    bool is_new = false;
    Result<std::int64_t> job_id = insert_or_reuse_job(jobs[i], request.max_attempts, is_new);
    if (!job_id) return job_id.status();
    (is_new ? out.jobs_new : out.jobs_reused) += 1;
    s = db_.exec("INSERT OR IGNORE INTO campaign_jobs(campaign_id, job_id, position) VALUES(?,?,?)",
                 {out.campaign_id, job_id.value(), static_cast<std::int64_t>(i)});
    if (!s) return s;
  }
  if (!(s = tx.commit())) return s;
  return out;
}

Result<std::optional<Claim>> JobStore::claim_next(const std::string& owner, double lease_seconds,
                                                  const std::string& executor) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.begin_status()) return tx.begin_status();
  Result<Statement> q = db_.prepare("SELECT id, key, scene FROM jobs WHERE state='QUEUED' ORDER BY id LIMIT 1");
  if (!q) return q.status();
  if (!q->step()) return q->status().is_ok() ? Result<std::optional<Claim>>(std::optional<Claim>{}) : q->status();
  Claim c;
  c.job_id = q->integer(0);
  c.key = q->text(1);
  c.scene = q->text(2);
  Result<Statement> n = db_.prepare("SELECT coalesce(max(number), 0) + 1 FROM attempts WHERE job_id=?");
  if (!n) return n.status();
  n->bind(1, c.job_id);
  n->step();
  c.attempt_number = static_cast<int>(n->integer(0));
  double t = now_seconds();
  Status s = db_.exec("UPDATE jobs SET state='INITIALIZING', updated_at=? WHERE id=?", {t, c.job_id});
  if (s)
    s = db_.exec("INSERT INTO attempts(job_id, number, state, started_at, executor) VALUES(?,?,'INITIALIZING',?,?)",
                 {c.job_id, std::int64_t{c.attempt_number}, t, executor});
  if (s) c.attempt_id = db_.last_insert_id();
  if (s)
    s = db_.exec("INSERT INTO leases(attempt_id, owner, expires_at) VALUES(?,?,?)",
                 {c.attempt_id, owner, t + lease_seconds});
  if (s) s = tx.commit();
  if (!s) return s;
  return std::optional<Claim>(c);
}

Status JobStore::mark_started(std::int64_t attempt_id, const std::string& handle, const std::string& folder,
                              const std::string& mode, bool running, const std::string& executor_state) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  if (s)
    s = db_.exec("UPDATE attempts SET state=?, handle=?, folder=?, mode=?, executor_state=? WHERE id=?",
                 {std::string(running ? "RUNNING" : "INITIALIZING"), handle, folder, mode, executor_state, attempt_id});
  // A cancel that arrived while the attempt was initializing keeps its CANCELING state.
  if (s && running)
    s = db_.exec(
        "UPDATE jobs SET state='RUNNING', updated_at=? WHERE id=(SELECT job_id FROM attempts WHERE id=?)"
        " AND state='INITIALIZING'",
        {now_seconds(), attempt_id});
  if (s) s = tx.commit();
  return s;
}

Status JobStore::set_run_phase(std::int64_t attempt_id, bool running, const std::string& executor_state) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  const std::string state = running ? "RUNNING" : "INITIALIZING";
  if (s)
    s = db_.exec("UPDATE attempts SET state=?, executor_state=? WHERE id=? AND state IN ('INITIALIZING','RUNNING')",
                 {state, executor_state, attempt_id});
  // Waiting again (a scheduler requeued the run) or running: a CANCELING job stays CANCELING.
  if (s)
    s = db_.exec(
        "UPDATE jobs SET state=?, updated_at=? WHERE id=(SELECT job_id FROM attempts WHERE id=?)"
        " AND state IN ('INITIALIZING','RUNNING') AND state != ?",
        {state, now_seconds(), attempt_id, state});
  if (s) s = tx.commit();
  return s;
}

Status JobStore::note_executor_state(std::int64_t attempt_id, const std::string& executor_state) {
  std::lock_guard lock(mutex_);
  return db_.exec("UPDATE attempts SET executor_state=? WHERE id=?", {executor_state, attempt_id});
}

Status JobStore::update_progress(std::int64_t job_id, const Progress& p) {
  std::lock_guard lock(mutex_);
  SqlValue step = p.step ? SqlValue{*p.step} : SqlValue{};
  return db_.exec(
      "UPDATE jobs SET progress=?, simulated_time=?, end_time=?, step=?, steps_per_second=?,"
      " eta_seconds=?, updated_at=? WHERE id=?",
      {p.fraction, optional_value(p.simulated_time), optional_value(p.end_time), step,
       optional_value(p.steps_per_second), optional_value(p.eta_seconds), now_seconds(), job_id});
}

Status JobStore::record_checkpoint(std::int64_t attempt_id, const std::string& path) {
  std::lock_guard lock(mutex_);
  return db_.exec("UPDATE attempts SET last_checkpoint=? WHERE id=?", {path, attempt_id});
}

Status JobStore::heartbeat(const std::string& owner, double lease_seconds) {
  std::lock_guard lock(mutex_);
  return db_.exec("UPDATE leases SET expires_at=? WHERE owner=?", {now_seconds() + lease_seconds, owner});
}

Result<bool> JobStore::record_result(std::int64_t job_id, std::int64_t attempt_id, const json& r) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  if (!tx.begin_status()) return tx.begin_status();
  SqlValue morphology = std::monostate{};
  if (r.contains("morphology") && r["morphology"].is_object()) morphology = text_or_null(r["morphology"], "class");
  double t = now_seconds();
  std::string text = r.dump(-1, ' ', false, json::error_handler_t::replace);
  const bool pending = r.contains("pictures") && r["pictures"].is_object() &&
                       r["pictures"].value("status", "") == std::string("pending");
  SqlValue pictures_state = std::monostate{};
  if (pending) pictures_state = std::string("PENDING");
  Status s = db_.exec(
      "INSERT OR IGNORE INTO results(job_id, attempt_id, json, peak_force, hertz_peak_force, contact_time,"
      " broken_facets, crack_area, morphology, wall_time, nodes, steps, state_hash, recorded_at, checksum,"
      " pictures_state) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
      {job_id, attempt_id, text, number_or_null(r, "peak_force"), number_or_null(r, "hertz_peak_force"),
       number_or_null(r, "contact_time"), integer_or_null(r, "broken_facets"), number_or_null(r, "crack_area"),
       morphology, number_or_null(r, "wall_time"), integer_or_null(r, "nodes"), integer_or_null(r, "steps"),
       text_or_null(r, "state_hash"), t, sha256_hex(text), pictures_state});
  if (!s) return s;
  bool inserted = db_.changes() > 0;
  if (s) s = db_.exec("UPDATE attempts SET state='SUCCEEDED', ended_at=?, exit_status=0 WHERE id=?", {t, attempt_id});
  if (s) s = db_.exec("DELETE FROM leases WHERE attempt_id=?", {attempt_id});
  if (s)
    s = db_.exec(
        "UPDATE jobs SET state='COMPLETE', requeue=0, progress=1, reason=NULL, eta_seconds=0, updated_at=? WHERE id=?",
        {t, job_id});
  if (s) s = tx.commit();
  if (!s) return s;
  return inserted;
}

Status JobStore::end_attempt(std::int64_t job_id, std::int64_t attempt_id, AttemptEnd end, int exit_status,
                             const std::string& reason) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  const char* attempt_state = end == AttemptEnd::kCanceled      ? "CANCELED"
                              : end == AttemptEnd::kInterrupted ? "INTERRUPTED"
                                                                : "FAILED";
  double t = now_seconds();
  if (s)
    s = db_.exec("UPDATE attempts SET state=?, ended_at=?, exit_status=?, reason=? WHERE id=?",
                 {std::string(attempt_state), t, std::int64_t{exit_status}, reason, attempt_id});
  if (s) s = db_.exec("DELETE FROM leases WHERE attempt_id=?", {attempt_id});
  if (s && end == AttemptEnd::kFailed) {
    // Retried while attempts remain; the last failure's reason stays on the job.
    s = db_.exec(
        "UPDATE jobs SET failures=CASE WHEN state='CANCELING' AND requeue=1 THEN 0 ELSE failures+1 END,"
        " requeue=0, reason=?, updated_at=?,"
        " state=CASE WHEN state='CANCELING' AND requeue=1 THEN 'QUEUED' WHEN state='CANCELING' THEN 'CANCELED'"
        " WHEN failures+1 >= max_attempts"
        " THEN 'EXECUTOR_ERROR' ELSE 'QUEUED' END WHERE id=?",
        {reason, t, job_id});
  } else if (s) {
    std::string state = end == AttemptEnd::kCanceled       ? "CANCELED"
                        : end == AttemptEnd::kInterrupted  ? "QUEUED"
                        : end == AttemptEnd::kNotRetryable ? "EXECUTOR_ERROR"
                                                           : "SYSTEM_ERROR";
    s = db_.exec(
        "UPDATE jobs SET state=CASE WHEN state='CANCELING' AND requeue=1 THEN 'QUEUED'"
        " WHEN state='CANCELING' THEN 'CANCELED' ELSE ? END, requeue=0, reason=?,"
        " updated_at=? WHERE id=?",
        {state, end == AttemptEnd::kInterrupted ? SqlValue{} : SqlValue{reason}, t, job_id});
  }
  if (s) s = tx.commit();
  return s;
}

Result<std::vector<std::int64_t>> JobStore::canceling_attempts() {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare(
      "SELECT a.id FROM attempts a JOIN jobs j ON j.id=a.job_id WHERE j.state='CANCELING'"
      " AND a.state IN ('INITIALIZING','RUNNING')");
  if (!q) return q.status();
  std::vector<std::int64_t> ids;
  while (q->step()) ids.push_back(q->integer(0));
  if (!q->status()) return q->status();
  return ids;
}

Result<std::vector<StaleAttempt>> JobStore::stale_attempts(const std::string& owner) {
  std::lock_guard lock(mutex_);
  Result<Statement> q = db_.prepare(
      "SELECT a.id, coalesce(a.executor, 'local'), coalesce(a.handle, ''), a.job_id, j.key, a.number"
      " FROM leases l JOIN attempts a ON a.id=l.attempt_id JOIN jobs j ON j.id=a.job_id"
      " WHERE l.owner != ? OR l.expires_at < ? ORDER BY a.id");
  if (!q) return q.status();
  q->bind(1, owner).bind(2, now_seconds());
  std::vector<StaleAttempt> out;
  while (q->step())
    out.push_back({q->integer(0), q->text(1), q->text(2), q->integer(3), q->text(4), static_cast<int>(q->integer(5))});
  if (!q->status()) return q->status();
  return out;
}

Result<std::vector<AdoptedAttempt>> JobStore::adopt_stale(const std::string& owner, double lease_seconds,
                                                          const std::string& executor) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  if (!s) return s;
  const double t = now_seconds();
  Result<Statement> q = db_.prepare(
      "SELECT a.id, a.job_id, j.key, j.scene, a.number, coalesce(a.folder, ''), coalesce(a.mode, ''), a.handle,"
      " a.state FROM leases l JOIN attempts a ON a.id=l.attempt_id JOIN jobs j ON j.id=a.job_id"
      " WHERE (l.owner != ? OR l.expires_at < ?) AND a.executor=? AND a.handle IS NOT NULL AND a.handle != ''"
      " AND a.state IN ('INITIALIZING','RUNNING') ORDER BY a.id");
  if (!q) return q.status();
  q->bind(1, owner).bind(2, t).bind(3, executor);
  std::vector<AdoptedAttempt> out;
  while (q->step()) {
    AdoptedAttempt a;
    a.claim.attempt_id = q->integer(0);
    a.claim.job_id = q->integer(1);
    a.claim.key = q->text(2);
    a.claim.scene = q->text(3);
    a.claim.attempt_number = static_cast<int>(q->integer(4));
    a.folder = q->text(5);
    a.mode = q->text(6);
    a.handle = q->text(7);
    a.running = q->text(8) == "RUNNING";
    out.push_back(std::move(a));
  }
  if (!q->status()) return q->status();
  for (const AdoptedAttempt& a : out) {
    s = db_.exec("UPDATE leases SET owner=?, expires_at=? WHERE attempt_id=?",
                 {owner, t + lease_seconds, a.claim.attempt_id});
    if (!s) return s;
  }
  if (!(s = tx.commit())) return s;
  return out;
}

Result<int> JobStore::requeue_stale(const std::string& owner) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  double t = now_seconds();
  const std::string stale = "SELECT attempt_id FROM leases WHERE owner != ? OR expires_at < ?";
  // The daemon's death is not the run's fault: the job goes back to the queue without counting a
  // failure and its next attempt resumes from the lost attempt's newest checkpoint.
  if (s)
    s = db_.exec(
        "UPDATE jobs SET state=CASE WHEN state='CANCELING' AND requeue=0 THEN 'CANCELED' ELSE 'QUEUED' END,"
        " requeue=0, updated_at=?"
        " WHERE id IN (SELECT job_id FROM attempts WHERE id IN (" +
            stale + "))",
        {t, owner, t});
  int count = s ? db_.changes() : 0;
  if (s)
    s = db_.exec(
        "UPDATE attempts SET state='LOST', ended_at=?, reason='the daemon running it stopped'"
        " WHERE id IN (" +
            stale + ")",
        {t, owner, t});
  if (s) s = db_.exec("DELETE FROM leases WHERE owner != ? OR expires_at < ?", {owner, t});
  if (s) s = tx.commit();
  if (!s) return s;
  return count;
}

Result<std::optional<RenderClaim>> JobStore::claim_render(const std::string& owner) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  if (!s) return s;
  Result<Statement> q = db_.prepare(
      "SELECT r.job_id, a.folder FROM results r JOIN attempts a ON a.id = r.attempt_id"
      " WHERE r.pictures_state='PENDING' ORDER BY r.job_id LIMIT 1");
  if (!q) return q.status();
  if (!q->step()) {
    if (!q->status()) return q->status();
    return std::optional<RenderClaim>{};
  }
  RenderClaim c{q->integer(0), q->is_null(1) ? std::string() : q->text(1)};
  s = db_.exec(
      "UPDATE results SET pictures_state='RENDERING', pictures_owner=?, pictures_tries=pictures_tries+1"
      " WHERE job_id=?",
      {owner, c.job_id});
  if (s) s = tx.commit();
  if (!s) return s;
  return std::optional<RenderClaim>{c};
}

Status JobStore::record_pictures(std::int64_t job_id, const json& pictures) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  if (!s) return s;
  Result<Statement> q = db_.prepare("SELECT json, checksum FROM results WHERE job_id=?");
  if (!q) return q.status();
  q->bind(1, job_id);
  if (!q->step())
    return q->status().is_ok() ? Status::internal("no result of job " + std::to_string(job_id)) : q->status();
  const std::string text = q->text(0);
  if (!q->is_null(1) && sha256_hex(text) != q->text(1))
    return Status::corrupt("the stored result of job " + std::to_string(job_id) + " fails its checksum");
  json r = json::parse(text, nullptr, false);
  if (!r.is_object()) return Status::corrupt("the stored result of job " + std::to_string(job_id) + " is not JSON");
  r["pictures"] = pictures;
  const std::string updated = r.dump(-1, ' ', false, json::error_handler_t::replace);
  s = db_.exec("UPDATE results SET json=?, checksum=?, pictures_state='DONE', pictures_owner=NULL WHERE job_id=?",
               {updated, sha256_hex(updated), job_id});
  if (s) s = tx.commit();
  return s;
}

Status JobStore::release_render(std::int64_t job_id, int max_tries, bool counts, const std::string& reason) {
  {
    std::lock_guard lock(mutex_);
    if (!counts)
      return db_.exec(
          "UPDATE results SET pictures_state='PENDING', pictures_owner=NULL, pictures_tries=max(0, pictures_tries-1)"
          " WHERE job_id=?",
          {job_id});
    Result<Statement> q = db_.prepare("SELECT pictures_tries FROM results WHERE job_id=?");
    if (!q) return q.status();
    q->bind(1, job_id);
    if (!q->step()) return q->status();
    if (q->integer(0) < max_tries)
      return db_.exec("UPDATE results SET pictures_state='PENDING', pictures_owner=NULL WHERE job_id=?", {job_id});
  }
  return record_pictures(job_id, json{{"status", "failed"},
                                      {"reason", reason + " (" + std::to_string(max_tries) + " tries)"},
                                      {"files", json::array()},
                                      {"script", ""},
                                      {"seconds", 0}});
}

Result<int> JobStore::requeue_stale_renders(const std::string& owner) {
  std::lock_guard lock(mutex_);
  Status s = db_.exec(
      "UPDATE results SET pictures_state='PENDING', pictures_owner=NULL"
      " WHERE pictures_state='RENDERING' AND (pictures_owner IS NULL OR pictures_owner != ?)",
      {owner});
  if (!s) return s;
  return db_.changes();
}

Result<std::vector<std::string>> JobStore::attempt_folders(std::int64_t job_id) {
  std::lock_guard lock(mutex_);
  Result<Statement> q =
      db_.prepare("SELECT folder FROM attempts WHERE job_id=? AND folder IS NOT NULL ORDER BY number DESC");
  if (!q) return q.status();
  q->bind(1, job_id);
  std::vector<std::string> out;
  while (q->step()) out.push_back(q->text(0));
  if (!q->status()) return q->status();
  return out;
}

Result<CancelOutcome> JobStore::cancel_job(std::int64_t job_id) {
  std::lock_guard lock(mutex_);
  Transaction tx(db_);
  Status s = tx.begin_status();
  double t = now_seconds();
  if (s)
    s = db_.exec(
        "UPDATE jobs SET updated_at=?, requeue=0, state=CASE state WHEN 'QUEUED' THEN 'CANCELED'"
        " WHEN 'INITIALIZING' THEN 'CANCELING' WHEN 'RUNNING' THEN 'CANCELING' ELSE state END WHERE id=?",
        {t, job_id});
  Result<Statement> q = db_.prepare("SELECT state FROM jobs WHERE id=?");
  if (!q) return q.status();
  q->bind(1, job_id);
  CancelOutcome out;
  if (q->step()) {
    out.found = true;
    out.state = q->text(0);
  }
  if (s) s = tx.commit();
  if (!s) return s;
  return out;
}

Result<std::optional<json>> JobStore::cancel_campaign(std::int64_t campaign_id) {
  {
    std::lock_guard lock(mutex_);
    Transaction tx(db_);
    Status s = tx.begin_status();
    if (s)
      s = db_.exec(
          "UPDATE jobs SET updated_at=?, requeue=0, state=CASE state WHEN 'QUEUED' THEN 'CANCELED'"
          " WHEN 'INITIALIZING' THEN 'CANCELING' WHEN 'RUNNING' THEN 'CANCELING' ELSE state END"
          " WHERE id IN (SELECT job_id FROM campaign_jobs WHERE campaign_id=?)",
          {now_seconds(), campaign_id});
    if (s) s = tx.commit();
    if (!s) return s;
  }
  return campaign(campaign_id);
}

}  // namespace pdsfem::service
