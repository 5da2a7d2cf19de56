// The local executor (see local_executor.h). Exit statuses follow the engine's contract: 0 done
// (result.json written), 2 bad input, 3 interrupted after a checkpoint, anything else a failure.
#include "local_executor.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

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
  return name == "stdout.log" || name == "stderr.log" || name == "scene.json";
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

void LocalExecutor::start() {
  std::error_code ec;
  fs::create_directories(fs::path(config_.data_dir) / "jobs", ec);
  thread_ = std::thread([this] { loop(); });
}

void LocalExecutor::stop() {
  stopping_ = true;
  if (thread_.joinable()) thread_.join();
}

void LocalExecutor::loop() {
  double last_heartbeat = 0;
  while (!stopping_) {
    double now = steady_seconds();
    if (now - last_heartbeat >= config_.heartbeat_seconds) {
      store_.heartbeat(config_.owner, config_.lease_seconds);
      last_heartbeat = now;
    }
    check_cancels(now);
    claim_and_start();
    std::vector<pollfd> fds;
    for (auto& [pid, run] : running_) fds.push_back({run.process.stdout_fd, POLLIN, 0});
    if (fds.empty()) {
      std::this_thread::sleep_for(std::chrono::duration<double>(config_.poll_seconds));
    } else {
      ::poll(fds.data(), fds.size(), static_cast<int>(config_.poll_seconds * 1000));
    }
    for (auto& [pid, run] : running_) read_output(run);
    reap();
  }
  shut_down_children();
}

void LocalExecutor::claim_and_start() {
  while (static_cast<int>(running_.size()) < config_.jobs && !stopping_) {
    Result<std::optional<Claim>> claim = store_.claim_next(config_.owner, config_.lease_seconds);
    if (!claim) {
      std::fprintf(stderr, "pdsfem serve: cannot claim a job: %s\n", claim.status().to_string().c_str());
      return;
    }
    if (!claim.value()) {
      // No run waits: the free slots draw pictures.
      while (static_cast<int>(running_.size()) < config_.jobs && !stopping_ && start_render()) {
      }
      return;
    }
    start_attempt(**claim);
  }
}

void LocalExecutor::count_running() {
  int runs = 0;
  for (const auto& [pid, run] : running_) runs += !run.render;
  counters_.running = runs;
}

bool LocalExecutor::start_render() {
  Result<std::optional<RenderClaim>> claim = store_.claim_render(config_.owner);
  if (!claim) {
    std::fprintf(stderr, "pdsfem serve: cannot claim a render: %s\n", claim.status().to_string().c_str());
    return false;
  }
  if (!claim.value()) return false;
  Running run;
  run.render = true;
  run.claim.job_id = claim.value()->job_id;
  run.folder = claim.value()->folder;
  run.mode = "render";
  Result<ChildProcess> child =
      start_child({config_.engine, "render", run.folder}, (fs::path(run.folder) / "render.stderr.log").string());
  if (!child) {
    // Not again in this tick: the next claim would pick the same job and spend its tries at once.
    report_store(store_.release_render(run.claim.job_id, kRenderTries, true,
                                       "cannot start the renderer: " + child.status().message()),
                 run.claim.job_id);
    return false;
  }
  run.process = child.value();
  run.started_at = steady_seconds();
  pid_t pid = run.process.pid;
  running_.emplace(pid, std::move(run));
  return true;
}

void LocalExecutor::finish_render(Running& run, int wait_status) {
  const bool exited = WIFEXITED(wait_status);
  const int code = exited ? WEXITSTATUS(wait_status) : -WTERMSIG(wait_status);
  json outcome = json::parse(run.last_line, nullptr, false);
  if (exited && (code == 0 || code == 1) && outcome.is_object() && outcome.contains("status")) {
    report_store(store_.record_pictures(run.claim.job_id, outcome), run.claim.job_id);
    return;
  }
  std::string why =
      exited ? "render exit status " + std::to_string(code) : "render killed by signal " + std::to_string(-code);
  const std::string detail = last_line_of(fs::path(run.folder) / "render.stderr.log");
  if (!detail.empty()) why += ": " + detail;
  if (run.term_sent_at > 0 && !stopping_) why += " (stopped after " + std::to_string(kRenderSeconds) + " s)";
  // Stopped with the daemon: pending again, and the try not counted.
  report_store(store_.release_render(run.claim.job_id, kRenderTries, !stopping_, why), run.claim.job_id);
}

void LocalExecutor::report_store(const Status& s, std::int64_t job_id) {
  if (!s)
    std::fprintf(stderr, "pdsfem serve: job %lld: pictures: %s\n", static_cast<long long>(job_id),
                 s.to_string().c_str());
}

std::string LocalExecutor::prepare_folder(const Claim& claim, bool& can_resume, Status& status) {
  fs::path folder =
      fs::path(config_.data_dir) / "jobs" / claim.key / ("attempt-" + std::to_string(claim.attempt_number));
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
  can_resume = false;
  Result<std::vector<std::string>> earlier = store_.attempt_folders(claim.job_id);
  if (earlier) {
    for (const std::string& f : earlier.value()) {
      if (f != folder.string() && fs::is_directory(f) && copy_tree(f, folder)) {
        can_resume = true;
        break;
      }
    }
  }
  return folder.string();
}

void LocalExecutor::start_attempt(const Claim& claim) {
  Running run;
  run.claim = claim;
  bool can_resume = false;
  Status status;
  run.folder = prepare_folder(claim, can_resume, status);
  if (status) status = launch(run, can_resume);
  if (!status) {
    store_.end_attempt(claim.job_id, claim.attempt_id, AttemptEnd::kSystemError, -1, status.to_string());
    std::fprintf(stderr, "pdsfem serve: job %lld: %s\n", static_cast<long long>(claim.job_id),
                 status.to_string().c_str());
    return;
  }
  counters_.started++;
  pid_t pid = run.process.pid;
  running_.emplace(pid, std::move(run));
  count_running();
}

Status LocalExecutor::launch(Running& run, bool resume) {
  fs::path folder(run.folder);
  std::vector<std::string> argv = {config_.engine, "run"};
  if (resume)
    argv.insert(argv.end(), {"--resume", run.folder});
  else
    argv.insert(argv.end(), {(folder / "scene.json").string(), "--out", run.folder});
  argv.insert(argv.end(),
              {"--threads", std::to_string(config_.threads_per_job), "--progress", "json", "--defer-pictures"});
  Result<ChildProcess> child = start_child(argv, (folder / "stderr.log").string());
  if (!child) return child.status();
  run.process = child.value();
  run.mode = resume ? "resume" : "fresh";
  run.buffer.clear();
  if (resume) counters_.resumed++;
  return store_.mark_running(run.claim.attempt_id, run.process.pid, run.process.start_time, run.folder, run.mode);
}

void LocalExecutor::read_output(Running& run) {
  char chunk[4096];
  while (true) {
    ssize_t n = ::read(run.process.stdout_fd, chunk, sizeof chunk);
    if (n <= 0) return;
    run.buffer.append(chunk, static_cast<std::size_t>(n));
    std::size_t newline;
    while ((newline = run.buffer.find('\n')) != std::string::npos) {
      std::string line = run.buffer.substr(0, newline);
      run.buffer.erase(0, newline + 1);
      handle_line(run, line);
    }
    if (run.buffer.size() > (1 << 20)) run.buffer.clear();  // a run that never ends a line
  }
}

void LocalExecutor::handle_line(Running& run, const std::string& line) {
  if (run.render) {
    if (!line.empty()) run.last_line = line;
    return;
  }
  {
    std::ofstream log(fs::path(run.folder) / "stdout.log", std::ios::app);
    log << line << "\n";
  }
  json event = json::parse(line, nullptr, false);
  if (!event.is_object() || !event.contains("event")) return;  // not a progress line: logged only
  std::string kind = event.value("event", "");
  if (kind == "progress") {
    // At most one write a second per run: progress lines may come much faster.
    double now = steady_seconds();
    if (now - run.last_progress_write < 1.0) return;
    run.last_progress_write = now;
    Progress p;
    p.fraction = number(event, "fraction").value_or(0);
    p.simulated_time = number(event, "simulated_time");
    p.end_time = number(event, "end_time");
    p.steps_per_second = number(event, "steps_per_second");
    p.eta_seconds = number(event, "eta_seconds");
    if (auto step = number(event, "step")) p.step = static_cast<std::int64_t>(*step);
    store_.update_progress(run.claim.job_id, p);
  } else if (kind == "checkpoint" && event.contains("path") && event["path"].is_string()) {
    store_.record_checkpoint(run.claim.attempt_id, event["path"].get<std::string>());
  }
}

void LocalExecutor::check_cancels(double now) {
  Result<std::vector<std::int64_t>> ids = store_.canceling_attempts();
  if (ids) {
    for (auto& [pid, run] : running_) {
      for (std::int64_t id : ids.value()) {
        if (id == run.claim.attempt_id && run.term_sent_at == 0) {
          run.canceling = true;
          run.term_sent_at = now;
          signal_group(pid, SIGTERM);
        }
      }
    }
  }
  // A render that hangs (a stuck renderer) must not hold its slot: stopped after kRenderSeconds.
  for (auto& [pid, run] : running_) {
    if (run.render && run.term_sent_at == 0 && now - run.started_at > kRenderSeconds) {
      run.term_sent_at = now;
      signal_group(pid, SIGTERM);
    }
  }
  for (auto& [pid, run] : running_) {
    if (run.term_sent_at > 0 && now - run.term_sent_at > config_.cancel_grace_seconds) signal_group(pid, SIGKILL);
  }
}

void LocalExecutor::reap() {
  for (auto it = running_.begin(); it != running_.end();) {
    int status = 0;
    pid_t done = ::waitpid(it->first, &status, WNOHANG);
    if (done != it->first) {
      ++it;
      continue;
    }
    read_output(it->second);
    ::close(it->second.process.stdout_fd);
    if (it->second.render) {
      finish_render(it->second, status);
      it = running_.erase(it);
      continue;
    }
    // A resume that the engine refused (exit 2: no usable checkpoint) starts afresh in the same
    // attempt rather than failing the job.
    if (it->second.mode == "resume" && WIFEXITED(status) && WEXITSTATUS(status) == 2 && !it->second.canceling) {
      Running run = std::move(it->second);
      it = running_.erase(it);
      Status s = launch(run, false);
      if (s)
        running_.emplace(run.process.pid, std::move(run));
      else
        store_.end_attempt(run.claim.job_id, run.claim.attempt_id, AttemptEnd::kSystemError, -1, s.to_string());
      continue;
    }
    finish(it->second, status);
    it = running_.erase(it);
  }
  count_running();
}

void LocalExecutor::finish(Running& run, int wait_status) {
  const Claim& c = run.claim;
  fs::path folder(run.folder);
  bool exited = WIFEXITED(wait_status);
  int code = exited ? WEXITSTATUS(wait_status) : -WTERMSIG(wait_status);
  std::string why = exited ? "exit status " + std::to_string(code) : "killed by signal " + std::to_string(-code);
  std::string detail = last_line_of(folder / "stderr.log");
  if (!detail.empty()) why += ": " + detail;
  if (exited && code == 0) {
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
  AttemptEnd end = AttemptEnd::kFailed;
  if (run.canceling)
    end = AttemptEnd::kCanceled;
  else if (stopping_)
    end = AttemptEnd::kInterrupted;
  else if (exited && code == 2 && run.mode == "fresh")
    end = AttemptEnd::kBadInput;
  store_.end_attempt(c.job_id, c.attempt_id, end, code, why);
  (end == AttemptEnd::kCanceled ? counters_.canceled : counters_.failed)++;
}

void LocalExecutor::shut_down_children() {
  for (auto& [pid, run] : running_) signal_group(pid, SIGTERM);
  double deadline = steady_seconds() + config_.cancel_grace_seconds;
  while (!running_.empty() && steady_seconds() < deadline) {
    for (auto& [pid, run] : running_) read_output(run);
    reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (auto& [pid, run] : running_) signal_group(pid, SIGKILL);
  while (!running_.empty()) {
    reap();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace pdsfem::service
