// The job runner (see job_runner.h).
#include "executors/job_runner.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "executors/local_executor.h"
#include "store/job_key.h"

namespace pdsfem::service {
namespace {

constexpr int kRenderTries = 3;      // starts of one job's render before its pictures are recorded as failed
constexpr int kRenderSeconds = 600;  // a render still going after this long is stopped (and counts as a try)

namespace fs = std::filesystem;
using nlohmann::json;

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Files of ours in an attempt folder, not the run's: not carried to the next attempt.
bool is_attempt_log(const fs::path& name) {
  return name == "progress.jsonl" || name == "stderr.log" || name == "scene.json" || name == "slurm-job.sh" ||
         name == "stdout.log";
}

// Copies the previous attempt's regular files into `to`, sub-folders too. Symbolic links (to
// files or folders) and anything else that is not a plain file or folder are skipped, never
// followed; files with other hard links are skipped, so nothing from outside the job folder can
// be carried into a new attempt and served from there.
bool copy_tree(const fs::path& from, const fs::path& to, int depth = 0) {
  bool any = false;
  std::error_code ec;
  if (depth > 8) return false;
  for (const fs::directory_entry& e : fs::directory_iterator(from, ec)) {
    fs::path target = to / e.path().filename();
    fs::file_status st = e.symlink_status(ec);
    if (ec || fs::is_symlink(st)) continue;
    if (fs::is_directory(st)) {
      fs::create_directories(target, ec);
      any = copy_tree(e.path(), target, depth + 1) || any;
    } else if (fs::is_regular_file(st) && !is_attempt_log(e.path().filename())) {
      if (fs::hard_link_count(e.path(), ec) != 1 || ec) continue;
      fs::copy_file(e.path(), target, fs::copy_options::overwrite_existing, ec);
      any = any || !ec;
    }
  }
  return any;
}

std::string last_line_of(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last.size() > 300 ? last.substr(0, 300) : last;
}

std::optional<double> number(const json& j, const char* key) {
  if (j.contains(key) && j[key].is_number()) return j[key].get<double>();
  return std::nullopt;
}

}  // namespace

std::string JobRunner::attempt_name(const Claim& claim) const {
  // The data folder's digest too: attempt ids are unique within one store only.
  return "pdsfem-" + claim.key.substr(0, 8) + "-" + sha256_hex(config_.data_dir).substr(0, 6) + "-a" +
         std::to_string(claim.attempt_id);
}

std::string JobRunner::attempt_folder(const std::string& key, int number) const {
  return (fs::path(config_.data_dir) / "jobs" / key / ("attempt-" + std::to_string(number))).string();
}

Status JobRunner::recover() {
  Result<std::vector<StaleAttempt>> stale = store_.stale_attempts(config_.owner);
  if (!stale) return stale.status();
  LocalExecutor local;  // stops the children of a dead local daemon, whatever this one runs on
  for (const StaleAttempt& a : stale.value()) {
    if (a.executor == executor_.name() && executor_.runs_outlive_daemon()) {
      if (!a.handle.empty()) continue;  // adopted below
      // The daemon died while starting the run: find it by its name, or requeue the job.
      Claim c;
      c.attempt_id = a.attempt_id, c.key = a.key;
      Result<std::string> found = executor_.find(attempt_name(c));
      if (!found) return found.status();
      std::string handle = *found;
      const std::string folder = attempt_folder(a.key, a.attempt_number);
      std::error_code ec;
      // Gone from the scheduler's memory but finished: adopted under its name, and watch reads the
      // result from the folder.
      if (handle.empty() && fs::exists(fs::path(folder) / "result.json", ec)) handle = attempt_name(c);
      if (!handle.empty()) {
        Status s = store_.mark_started(a.attempt_id, handle, folder, "fresh", false, "FOUND");
        if (!s) return s;
      }
      continue;
    }
    if (a.executor == "local") {
      if (!local.stop_orphan(a.handle))
        return Status::internal("run " + a.handle + " of a previous daemon does not stop");
      continue;
    }
    // Another executor's run may be alive whether or not its handle was recorded: running the job
    // here too could run it twice.
    return Status::invalid("--executor", "job " + std::to_string(a.job_id) + " has a live " + a.executor + " run" +
                                             (a.handle.empty() ? "" : " (" + a.handle + ")") +
                                             " from a previous daemon; start the daemon with --executor " + a.executor +
                                             " until it ends, or cancel it there");
  }
  Result<std::vector<AdoptedAttempt>> adopted = std::vector<AdoptedAttempt>{};
  if (executor_.runs_outlive_daemon())
    adopted = store_.adopt_stale(config_.owner, config_.lease_seconds, executor_.name());
  if (!adopted) return adopted.status();
  for (AdoptedAttempt& a : adopted.value()) {
    Run run;
    run.claim = a.claim;
    run.handle = a.handle;
    run.folder = a.folder.empty() ? attempt_folder(a.claim.key, a.claim.attempt_number) : a.folder;
    run.mode = a.mode;
    run.running = a.running;
    run.progress = ProgressFile((fs::path(run.folder) / "progress.jsonl").string());
    runs_.emplace(a.handle, std::move(run));
  }
  if (!adopted->empty())
    std::fprintf(stderr, "pdsfem serve: adopted %zu %s run(s) of a previous daemon\n", adopted->size(),
                 executor_.name().c_str());
  Result<int> requeued = store_.requeue_stale(config_.owner);
  if (!requeued) return requeued.status();
  if (requeued.value() > 0)
    std::fprintf(stderr, "pdsfem serve: requeued %d job(s) of a previous daemon\n", requeued.value());
  Result<int> renders = store_.requeue_stale_renders(config_.owner);
  if (!renders) return renders.status();
  if (renders.value() > 0)
    std::fprintf(stderr, "pdsfem serve: %d picture render(s) of a previous daemon pending again\n", renders.value());
  return Status::ok();
}

void JobRunner::start() {
  std::error_code ec;
  fs::create_directories(fs::path(config_.data_dir) / "jobs", ec);
  counters_.running = static_cast<int>(runs_.size());
  thread_ = std::thread([this] { loop(); });
}

void JobRunner::stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

void JobRunner::loop() {
  double last_heartbeat = 0, last_watch = 0;
  while (!stopping_) {
    double now = steady_seconds();
    if (now - last_heartbeat >= config_.heartbeat_seconds) {
      store_.heartbeat(config_.owner, config_.lease_seconds);
      last_heartbeat = now;
    }
    check_cancels(now);
    claim_and_start();
    std::this_thread::sleep_for(std::chrono::duration<double>(config_.poll_seconds));
    for (auto& [handle, run] : runs_) read_progress(run);
    if (steady_seconds() - last_watch >= config_.watch_seconds) {
      watch_runs();
      last_watch = steady_seconds();
    }
    reap_renders();
  }
  shut_down();
}

void JobRunner::claim_and_start() {
  const bool shared = config_.render_slots == 0;  // runs and renders share this machine's slots
  if (steady_seconds() < claim_paused_until_) return;
  auto run_slot_free = [&] {
    return static_cast<int>(runs_.size() + (shared ? renders_.size() : 0)) < config_.jobs && !stopping_;
  };
  while (run_slot_free()) {
    Result<std::optional<Claim>> claim = store_.claim_next(config_.owner, config_.lease_seconds, executor_.name());
    if (!claim) {
      std::fprintf(stderr, "pdsfem serve: cannot claim a job: %s\n", claim.status().to_string().c_str());
      return;
    }
    if (!claim.value()) break;
    start_attempt(**claim);
  }
  // No run waits for a slot: the free ones draw pictures.
  while (!stopping_ && static_cast<int>(renders_.size()) < render_slots() &&
         (!shared || static_cast<int>(runs_.size() + renders_.size()) < config_.jobs) && start_render()) {
  }
}

bool JobRunner::start_render() {
  Result<std::optional<RenderClaim>> claim = store_.claim_render(config_.owner);
  if (!claim) {
    std::fprintf(stderr, "pdsfem serve: cannot claim a render: %s\n", claim.status().to_string().c_str());
    return false;
  }
  if (!claim.value()) return false;
  Render render;
  render.job_id = claim.value()->job_id;
  render.folder = claim.value()->folder;
  const fs::path folder(render.folder);
  std::error_code ec;
  fs::remove(folder / "render.stdout.log", ec);  // its last line is the outcome of this try
  Result<ChildProcess> child =
      start_child({config_.engine, "render", render.folder}, (folder / "render.stdout.log").string(),
                  (folder / "render.stderr.log").string());
  if (!child) {
    // Not again in this tick: the next claim would pick the same job and spend its tries at once.
    report_store(store_.release_render(render.job_id, kRenderTries, true,
                                       "cannot start the renderer: " + child.status().message()),
                 render.job_id);
    return false;
  }
  render.process = child.value();
  render.started_at = steady_seconds();
  renders_.emplace(render.process.pid, std::move(render));
  return true;
}

void JobRunner::reap_renders() {
  for (auto it = renders_.begin(); it != renders_.end();) {
    int status = 0;
    if (::waitpid(it->first, &status, WNOHANG) != it->first) {
      ++it;
      continue;
    }
    finish_render(it->second, status);
    it = renders_.erase(it);
  }
}

void JobRunner::finish_render(Render& render, int wait_status) {
  const bool exited = WIFEXITED(wait_status);
  const int code = exited ? WEXITSTATUS(wait_status) : -WTERMSIG(wait_status);
  const fs::path folder(render.folder);
  json outcome = json::parse(last_line_of(folder / "render.stdout.log"), nullptr, false);
  if (exited && (code == 0 || code == 1) && outcome.is_object() && outcome.contains("status")) {
    report_store(store_.record_pictures(render.job_id, outcome), render.job_id);
    return;
  }
  std::string why =
      exited ? "render exit status " + std::to_string(code) : "render killed by signal " + std::to_string(-code);
  const std::string detail = last_line_of(folder / "render.stderr.log");
  if (!detail.empty()) why += ": " + detail;
  if (render.term_sent_at > 0 && !stopping_) why += " (stopped after " + std::to_string(kRenderSeconds) + " s)";
  // Stopped with the daemon: pending again, and the try not counted.
  report_store(store_.release_render(render.job_id, kRenderTries, !stopping_, why), render.job_id);
}

void JobRunner::report_store(const Status& s, std::int64_t job_id) {
  if (!s)
    std::fprintf(stderr, "pdsfem serve: job %lld: pictures: %s\n", static_cast<long long>(job_id),
                 s.to_string().c_str());
}

std::string JobRunner::prepare_folder(const Claim& claim, bool& copied, Status& status) {
  fs::path folder = attempt_folder(claim.key, claim.attempt_number);
  std::error_code ec;
  fs::remove_all(folder, ec);  // a folder left by an attempt that never reached the database
  fs::create_directories(folder, ec);
  if (ec) {
    status = Status::io("cannot create " + folder.string() + ": " + ec.message());
    return {};
  }
  std::ofstream scene(folder / "scene.json");
  scene << claim.scene << "\n";
  if (!scene.flush()) status = Status::io("cannot write " + (folder / "scene.json").string());
  copied = false;
  Result<std::vector<std::string>> earlier = store_.attempt_folders(claim.job_id);
  if (earlier) {
    for (const std::string& f : earlier.value()) {
      if (f != folder.string() && fs::is_directory(f) && copy_tree(f, folder)) {
        copied = true;
        break;
      }
    }
  }
  return folder.string();
}

void JobRunner::start_attempt(const Claim& claim) {
  Run run;
  run.claim = claim;
  bool copied = false;
  Status status;
  run.folder = prepare_folder(claim, copied, status);
  Result<std::string> handle = status;
  bool executor_refused = false;  // the executor could not start it (as opposed to the service)
  if (status) {
    AttemptLaunch launch{run.folder,
                         config_.engine,
                         config_.threads_per_job,
                         attempt_name(claim),
                         config_.ranks_per_job,
                         config_.mpi_engine,
                         (fs::path(config_.data_dir) / "cache").string()};
    handle = executor_.start(launch);
    executor_refused = !handle;
  }
  if (handle) {
    run.handle = handle.value();
    run.mode = copied ? "resume" : "fresh";
    // A local run runs at once; a scheduler's waits until watch says otherwise.
    run.running = !executor_.runs_outlive_daemon();
    run.executor_state = run.running ? "RUNNING" : "SUBMITTED";
    status = store_.mark_started(claim.attempt_id, run.handle, run.folder, run.mode, run.running, run.executor_state);
    if (!status) stop_unrecorded(run);  // unrecorded, it must not go on
  } else {
    status = handle.status();
  }
  if (!status) {
    // A scheduler that does not answer (its controller restarting) is not the job's fault: the
    // job goes back to the queue and no job is claimed for a while. Elsewhere it is the service's.
    const bool transient = executor_refused && executor_.start_failures_are_transient();
    store_.end_attempt(claim.job_id, claim.attempt_id, transient ? AttemptEnd::kInterrupted : AttemptEnd::kSystemError,
                       -1, status.to_string());
    std::fprintf(stderr, "pdsfem serve: job %lld: %s%s\n", static_cast<long long>(claim.job_id),
                 status.to_string().c_str(), transient ? " (requeued; claiming again in 10 s)" : "");
    if (transient) claim_paused_until_ = steady_seconds() + 10;
    return;
  }
  counters_.started++;
  if (copied) counters_.resumed++;
  run.progress = ProgressFile((fs::path(run.folder) / "progress.jsonl").string());
  runs_.emplace(run.handle, std::move(run));
  counters_.running = static_cast<int>(runs_.size());
}

void JobRunner::read_progress(Run& run) {
  for (const std::string& line : run.progress.new_lines()) handle_line(run, line);
  // At most one write a second per run, of the newest line: progress lines may come much faster.
  const double now = steady_seconds();
  if (run.pending_progress && now - run.last_progress_write >= 1.0) {
    store_.update_progress(run.claim.job_id, *run.pending_progress);
    run.pending_progress.reset();
    run.last_progress_write = now;
  }
}

void JobRunner::stop_unrecorded(Run& run) {
  executor_.cancel(run.handle);
  executor_.kill(run.handle);
  if (executor_.runs_outlive_daemon()) return;  // a scheduler's job ends on its own
  // A local child is reaped here, so that it leaves no zombie.
  for (int i = 0; i < 100; ++i) {
    auto seen = executor_.watch({{run.handle, run.folder}});
    auto o = seen.find(run.handle);
    if (o == seen.end() || o->second.phase == RunObservation::Phase::kEnded) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void JobRunner::handle_line(Run& run, const std::string& line) {
  json event = json::parse(line, nullptr, false);
  if (!event.is_object() || !event.contains("event")) return;  // not a progress line
  std::string kind = event.value("event", "");
  if (kind == "progress") {
    Progress p;
    p.fraction = number(event, "fraction").value_or(0);
    p.simulated_time = number(event, "simulated_time");
    p.end_time = number(event, "end_time");
    p.steps_per_second = number(event, "steps_per_second");
    p.eta_seconds = number(event, "eta_seconds");
    if (auto step = number(event, "step")) p.step = static_cast<std::int64_t>(*step);
    run.pending_progress = p;  // written by read_progress
  } else if (kind == "checkpoint" && event.contains("path") && event["path"].is_string()) {
    store_.record_checkpoint(run.claim.attempt_id, event["path"].get<std::string>());
  }
}

void JobRunner::check_cancels(double now) {
  Result<std::vector<std::int64_t>> ids = store_.canceling_attempts();
  if (ids) {
    for (auto& [handle, run] : runs_) {
      for (std::int64_t id : ids.value()) {
        if (id == run.claim.attempt_id && run.term_sent_at == 0) {
          run.canceling = true;
          run.term_sent_at = now;
          executor_.cancel(handle);
        }
      }
    }
  }
  for (auto& [handle, run] : runs_) {
    if (run.term_sent_at > 0 && !run.kill_sent && now - run.term_sent_at > config_.cancel_grace_seconds) {
      executor_.kill(handle);
      run.kill_sent = true;
    }
  }
  // A render that hangs (a stuck renderer) must not hold its slot: stopped after kRenderSeconds.
  for (auto& [pid, render] : renders_) {
    if (render.term_sent_at == 0 && now - render.started_at > kRenderSeconds) {
      render.term_sent_at = now;
      signal_group(pid, SIGTERM);
    }
    if (render.term_sent_at > 0 && now - render.term_sent_at > config_.cancel_grace_seconds) signal_group(pid, SIGKILL);
  }
}

void JobRunner::watch_runs() {
  if (runs_.empty()) return;
  std::vector<WatchedRun> watched;
  for (const auto& [handle, run] : runs_) watched.push_back({handle, run.folder});
  std::map<std::string, RunObservation> seen = executor_.watch(watched);
  for (auto it = runs_.begin(); it != runs_.end();) {
    auto o = seen.find(it->first);
    if (o == seen.end()) {  // not known this time: asked again at the next watch
      ++it;
      continue;
    }
    Run& run = it->second;
    if (o->second.phase == RunObservation::Phase::kEnded) {
      read_progress(run);  // the lines written before it ended
      if (run.pending_progress) store_.update_progress(run.claim.job_id, *run.pending_progress);
      finish(run, o->second);
      it = runs_.erase(it);
      continue;
    }
    if (!o->second.new_handle.empty()) {
      // The executor runs the attempt under a new handle now (a local resume refused, started
      // afresh): the store and this map follow it.
      Run moved = std::move(run);
      it = runs_.erase(it);
      moved.handle = o->second.new_handle;
      moved.mode = "fresh";
      store_.mark_started(moved.claim.attempt_id, moved.handle, moved.folder, moved.mode, true, "RUNNING");
      runs_.emplace(moved.handle, std::move(moved));
      continue;
    }
    const bool running = o->second.phase == RunObservation::Phase::kRunning;
    if (running != run.running || o->second.executor_state != run.executor_state) {
      run.running = running;
      run.executor_state = o->second.executor_state;
      store_.set_run_phase(run.claim.attempt_id, running, run.executor_state);
    }
    ++it;
  }
  counters_.running = static_cast<int>(runs_.size());
}

void JobRunner::finish(Run& run, const RunObservation& end) {
  const Claim& c = run.claim;
  store_.note_executor_state(c.attempt_id, end.executor_state);
  fs::path folder(run.folder);
  std::string why = end.detail.empty() ? end.executor_state : end.detail;
  std::string detail = last_line_of(folder / "stderr.log");
  if (!detail.empty()) why += ": " + detail;
  if (end.end == RunEndKind::kExited && end.exit_code == 0) {
    std::ifstream in(folder / "result.json");
    std::stringstream text;
    text << in.rdbuf();
    json result = json::parse(text.str(), nullptr, false);
    if (result.is_object()) {
      store_.record_result(c.job_id, c.attempt_id, result);
      counters_.succeeded++;
      return;
    }
    why = "exit status 0 but no readable result.json in the attempt folder";
  }
  AttemptEnd outcome = AttemptEnd::kFailed;
  if (run.canceling) {
    outcome = AttemptEnd::kCanceled;
  } else if (stopping_ || end.end == RunEndKind::kLost) {
    // Stopped with the daemon, or lost by the executor: requeued without counting a failure. A lost
    // scheduler job is cancelled first, so that a requeue by the scheduler cannot run it beside
    // the next attempt.
    if (end.end == RunEndKind::kLost) executor_.cancel(run.handle);
    outcome = AttemptEnd::kInterrupted;
  } else if (end.end == RunEndKind::kCanceled) {
    outcome = AttemptEnd::kCanceled;  // by someone else: recorded as such
    why = "canceled outside the daemon (" + end.executor_state + ")";
  } else if (end.end == RunEndKind::kExited &&
             ((end.exit_code == 2 && run.mode == "fresh") || end.exit_code == kExitStalledAtTimeLimit)) {
    outcome = AttemptEnd::kNotRetryable;
  }
  store_.end_attempt(c.job_id, c.attempt_id, outcome, end.exit_code, why);
  (outcome == AttemptEnd::kCanceled ? counters_.canceled : counters_.failed)++;
}

void JobRunner::shut_down() {
  for (auto& [pid, render] : renders_) signal_group(pid, SIGTERM);
  // Runs that outlive the daemon go on: the next daemon adopts them. Local ones checkpoint and stop.
  if (!executor_.runs_outlive_daemon())
    for (auto& [handle, run] : runs_) executor_.cancel(handle);
  double deadline = steady_seconds() + config_.cancel_grace_seconds;
  auto local_left = [&] { return !renders_.empty() || (!executor_.runs_outlive_daemon() && !runs_.empty()); };
  while (local_left() && steady_seconds() < deadline) {
    for (auto& [handle, run] : runs_) read_progress(run);
    if (!executor_.runs_outlive_daemon()) watch_runs();
    reap_renders();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& [pid, render] : renders_) signal_group(pid, SIGKILL);
  if (!executor_.runs_outlive_daemon())
    for (auto& [handle, run] : runs_) executor_.kill(handle);
  while (local_left()) {
    if (!executor_.runs_outlive_daemon()) watch_runs();
    reap_renders();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace pdsfem::service
