// The daemon's durable state in one SQLite database (WAL, synchronous=FULL, so that whatever a
// client was told is accepted survives a crash): campaigns, jobs keyed by their scene's SHA-256
// with indexed parameter columns, the campaign-job membership, attempts, leases and results.
// All methods are safe to call from any thread (one connection behind a mutex: the daemon's
// writes are small and rare next to a simulation's cost). Schema changes are numbered migrations
// recorded in PRAGMA user_version.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pdsfem/status.h"
#include "store/campaign_expansion.h"
#include "store/change_feed.h"
#include "store/job_state.h"
#include "store/result_filter.h"
#include "store/sqlite_db.h"

namespace pdsfem::service {

struct SubmitRequest {
  std::string name;
  std::string document;         // the campaign as submitted
  std::string idempotency_key;  // empty: none
  std::string request_hash;     // SHA-256 of the parsed body, to tell a replay from a conflicting reuse
  int max_attempts = 3;
  std::string raw_hash;  // SHA-256 of the body's bytes (what earlier versions stored)
};

struct SubmitOutcome {
  std::int64_t campaign_id = 0;
  bool created = false;   // false: an Idempotency-Key replay of an earlier submission
  bool conflict = false;  // the Idempotency-Key was used before with a different body
  int jobs_new = 0;       // jobs created or requeued (after a cancel or failure)
  int jobs_reused = 0;    // jobs that already existed (queued, running or complete)
};

// A job claimed by the executor: its first or next attempt has been created with a lease.
struct Claim {
  std::int64_t job_id = 0;
  std::string key;
  std::string scene;  // canonical scene JSON
  std::int64_t attempt_id = 0;
  int attempt_number = 0;  // 1, 2, ...
};

struct Progress {
  double fraction = 0;
  std::optional<double> simulated_time, end_time, steps_per_second, eta_seconds;
  std::optional<std::int64_t> step;
};

// An attempt whose daemon died: its run may still be alive.
struct StaleAttempt {
  std::int64_t attempt_id = 0;
  std::string executor;  // "local", "slurm"
  std::string handle;    // empty: the daemon died before the run's handle was recorded
  std::int64_t job_id = 0;
  std::string key;
  int attempt_number = 0;
};

// A live attempt of a dead daemon that this one takes over (its executor's runs outlive daemons).
struct AdoptedAttempt {
  Claim claim;
  std::string folder, mode, handle;
  bool running = false;  // else still waiting to run
};

// A finished job whose pictures wait to be drawn (`pdsfem render FOLDER`).
struct RenderClaim {
  std::int64_t job_id = 0;
  std::string folder;  // the folder of the attempt that produced the result
};

struct CancelOutcome {
  bool found = false;
  std::string state;  // the job's state after the request
};

class JobStore {
 public:
  // Opens or creates the store. An existing file must be this daemon's SQLite database, pass
  // PRAGMA quick_check and have a schema version this build knows; a zero-length or foreign file
  // is refused (kCorrupt), never replaced by an empty store.
  static Result<std::unique_ptr<JobStore>> open(const std::string& path);
  // A read of every table: fails when the database can no longer answer (for /health).
  Status probe();

  Result<SubmitOutcome> submit(const SubmitRequest& request, const std::vector<ExpandedJob>& jobs);

  // Executor side.
  // The oldest queued job, now INITIALIZING with a new attempt of `executor` leased to `owner`.
  Result<std::optional<Claim>> claim_next(const std::string& owner, double lease_seconds, const std::string& executor);
  // The attempt's run has started (`running`) or is waiting to (a scheduler's queue), named by
  // `handle`; the job becomes RUNNING with its first running attempt.
  Status mark_started(std::int64_t attempt_id, const std::string& handle, const std::string& folder,
                      const std::string& mode, bool running, const std::string& executor_state);
  // The run now runs, or waits again (requeued); the executor's word for it is kept.
  Status set_run_phase(std::int64_t attempt_id, bool running, const std::string& executor_state);
  // The executor's last word on an attempt that ended ("COMPLETED", "CANCELLED", "EXITED", ...).
  Status note_executor_state(std::int64_t attempt_id, const std::string& executor_state);
  Status update_progress(std::int64_t job_id, const Progress& progress);
  Status record_checkpoint(std::int64_t attempt_id, const std::string& path);
  Status heartbeat(const std::string& owner, double lease_seconds);
  // Records a result; a second call for the same job changes nothing (returns false).
  Result<bool> record_result(std::int64_t job_id, std::int64_t attempt_id, const nlohmann::json& result);
  // Ends an attempt that did not produce a result; `reason` says why for people.
  Status end_attempt(std::int64_t job_id, std::int64_t attempt_id, AttemptEnd end, int exit_status,
                     const std::string& reason);
  // Attempts whose job was asked to cancel.
  Result<std::vector<std::int64_t>> canceling_attempts();
  // Attempts held by other owners (their daemon is gone) or whose lease expired.
  Result<std::vector<StaleAttempt>> stale_attempts(const std::string& owner);
  // Takes over the stale live attempts of `executor` that have a handle: their leases pass to
  // `owner`, and requeue_stale leaves them alone.
  Result<std::vector<AdoptedAttempt>> adopt_stale(const std::string& owner, double lease_seconds,
                                                  const std::string& executor);
  // Ends stale attempts as lost and requeues their jobs (a CANCELING job becomes CANCELED).
  Result<int> requeue_stale(const std::string& owner);
  // Pictures after the run: the oldest result with pictures pending, now RENDERING by `owner`;
  // its outcome (any status) stored into the result document, DONE; an interrupted render back to
  // PENDING, or after `max_tries` starts recorded as failed with `reason`; renders of a daemon that
  // died back to PENDING.
  Result<std::optional<RenderClaim>> claim_render(const std::string& owner);
  Status record_pictures(std::int64_t job_id, const nlohmann::json& pictures);
  // `counts`: false for a render stopped with the daemon, whose start is then not counted.
  Status release_render(std::int64_t job_id, int max_tries, bool counts, const std::string& reason);
  Result<int> requeue_stale_renders(const std::string& owner);
  // Folders of a job's earlier attempts, newest first.
  Result<std::vector<std::string>> attempt_folders(std::int64_t job_id);

  // Client side.
  Result<CancelOutcome> cancel_job(std::int64_t job_id);
  Result<std::optional<nlohmann::json>> cancel_campaign(std::int64_t campaign_id);
  Result<nlohmann::json> list_campaigns(int limit, int offset);
  Result<std::optional<nlohmann::json>> campaign(std::int64_t id);
  // Jobs matching the filter, ids after `after_id`, at most `limit`.
  Result<nlohmann::json> list_jobs(const Filter& filter, std::int64_t after_id, int limit);
  Result<std::optional<nlohmann::json>> job(std::int64_t id);
  // The folder of the attempt that produced the job's result, else of its newest attempt.
  Result<std::optional<std::string>> artifact_folder(std::int64_t job_id);
  // Completed jobs matching the filter: parameters and result, in job order.
  Result<std::vector<nlohmann::json>> results(const Filter& filter, int limit);
  Result<nlohmann::json> state_counts();
  // The jobs that already have these keys, with their states (a dry run shows what a submission
  // would reuse and what it would run again).
  struct KnownJob {
    std::int64_t id = 0;
    std::string state;
  };
  Result<std::map<std::string, KnownJob>> jobs_by_key(const std::vector<std::string>& keys);
  // Moves on every commit (see change_feed.h).
  ChangeFeed& changes() { return changes_; }

 private:
  explicit JobStore(Database db) : db_(std::move(db)) {}
  Status migrate();
  Status check_identity(const std::string& path);
  Status backfill_checksums();
  Result<std::int64_t> insert_or_reuse_job(const ExpandedJob& job, int max_attempts, bool& is_new);
  Result<nlohmann::json> campaign_locked(std::int64_t id);
  Result<nlohmann::json> job_row_locked(Statement& stmt);

  std::mutex mutex_;
  ChangeFeed changes_;  // declared before db_: the commit hook uses it until db_ closes
  Database db_;
};

double now_seconds();  // wall clock, s since the epoch

}  // namespace pdsfem::service
