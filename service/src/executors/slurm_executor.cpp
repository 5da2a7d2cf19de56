// The Slurm executor (see slurm_executor.h).
#include "executors/slurm_executor.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "executors/command.h"
#include "executors/slurm_state.h"

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

// Single-quoted for bash: ' becomes '\''.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> split(const std::string& text, char by) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, by)) parts.push_back(part);
  return parts;
}

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

// How long a self-requeue announced in progress.jsonl may take to show in Slurm (slurm_state.h).
constexpr double kRequeueGraceSeconds = 120;

// The newest non-empty line of FOLDER/progress.jsonl and its age in seconds (the file's mtime);
// empty and 0 where there is none.
std::pair<std::string, double> newest_progress_line(const std::string& folder) {
  const fs::path path = fs::path(folder) / "progress.jsonl";
  std::ifstream in(path, std::ios::binary);
  if (!in) return {"", 0};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 4096);
  std::string text(static_cast<std::size_t>(tail), '\0');
  in.seekg(size - tail);
  in.read(text.data(), tail);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::size_t nl = text.rfind('\n');
  std::error_code ec;
  const auto mtime = fs::last_write_time(path, ec);
  const double age = ec ? 0 : std::chrono::duration<double>(fs::file_time_type::clock::now() - mtime).count();
  return {nl == std::string::npos ? text : text.substr(nl + 1), age};
}

// "Key=Value" from `scontrol show job -o ID` (one line, space separated).
std::string scontrol_field(const std::string& line, const std::string& key) {
  for (const std::string& field : split(line, ' ')) {
    if (field.rfind(key + "=", 0) == 0) return field.substr(key.size() + 1);
  }
  return "";
}

void report(const std::string& what, const Result<CommandOutput>& r) {
  if (!r)
    std::fprintf(stderr, "pdsfem serve: slurm: %s: %s\n", what.c_str(), r.status().message().c_str());
  else if (r->exit_code != 0)
    std::fprintf(stderr, "pdsfem serve: slurm: %s: exit %d%s: %s\n", what.c_str(), r->exit_code,
                 r->timed_out ? " (timed out)" : "", trim(r->err).c_str());
}

bool is_job_id(const std::string& handle) {
  return !handle.empty() && handle.find_first_not_of("0123456789_") == std::string::npos;
}

// Slurm's words for a job id it does not hold ("Invalid job id specified").
bool says_unknown_job(const CommandOutput& r) { return r.err.find("nvalid job id") != std::string::npos; }

// A path for sbatch's --output/--error, where % starts a file-name pattern.
std::string slurm_file_name(const std::string& path) {
  std::string out;
  for (char c : path) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

}  // namespace

Status check_slurm_time_limit(const std::string& limit) {
  static const std::regex forms(
      R"(^(\d+|\d+:\d{1,2}|\d+:\d{1,2}:\d{1,2}|\d+-\d+|\d+-\d+:\d{1,2}|\d+-\d+:\d{1,2}:\d{1,2})$)");
  if (limit.empty() || std::regex_match(limit, forms)) return Status::ok();
  return Status::invalid("--time-limit",
                         "'" + limit +
                             "' is not a Slurm time: give MINUTES, MINUTES:SECONDS, HOURS:MINUTES:SECONDS, "
                             "DAYS-HOURS, DAYS-HOURS:MINUTES or DAYS-HOURS:MINUTES:SECONDS");
}

long slurm_time_limit_seconds(const std::string& limit) {
  long days = 0;
  std::string rest = limit;
  const std::size_t dash = limit.find('-');
  if (dash != std::string::npos) days = std::stol(limit.substr(0, dash)), rest = limit.substr(dash + 1);
  std::vector<std::string> p = split(rest, ':');
  std::vector<long> v;
  for (const std::string& s : p) v.push_back(std::stol(s));
  long seconds = 0;
  if (dash != std::string::npos) {  // D-H, D-H:M, D-H:M:S
    seconds = v[0] * 3600 + (v.size() > 1 ? v[1] * 60 : 0) + (v.size() > 2 ? v[2] : 0);
  } else if (v.size() == 1) {
    seconds = v[0] * 60;  // MINUTES
  } else if (v.size() == 2) {
    seconds = v[0] * 60 + v[1];  // M:S
  } else {
    seconds = v[0] * 3600 + v[1] * 60 + v[2];
  }
  return days * 86400 + seconds;
}

std::string SlurmExecutor::batch_script(const AttemptLaunch& l) const {
  const fs::path folder(l.folder);
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "#SBATCH --job-name=" << l.name << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --ntasks=" << std::max(1, l.ranks) << "\n"
    << "#SBATCH --cpus-per-task=" << l.threads << "\n"
    << "#SBATCH --requeue\n";
  if (!config_.partition.empty()) s << "#SBATCH --partition=" << config_.partition << "\n";
  if (!config_.account.empty()) s << "#SBATCH --account=" << config_.account << "\n";
  if (!config_.time_limit.empty()) {
    s << "#SBATCH --time=" << config_.time_limit << "\n"
      << "#SBATCH --signal=B:USR1@" << config_.signal_lead_seconds << "\n";
  }
  s << "# One attempt of a pdsfem job, written by `pdsfem serve --executor slurm`, which submits it\n"
    << "# with --output=progress.jsonl and --error=stderr.log in this folder\n"
    << "# (service/src/executors/slurm_executor.h says what it promises).\n"
    // The traps first: Slurm may send the limit's signal as soon as a requeued job starts, and
    // bash dies of a USR1 that comes before its trap.
    << R"sh(pid=0
at_limit=0
stopping=0
stop_run() { if [ "$pid" -gt 0 ]; then kill -TERM "$pid" 2>/dev/null; fi; }
trap 'stopping=1; stop_run' TERM
trap 'at_limit=1; stopping=1; stop_run' USR1
)sh"
    << "set -u\n";
  if (l.ranks > 1) {
    // One task a rank. srun passes SIGTERM on to every rank, which checkpoint together and exit 3,
    // and srun exits with their status. Its --cpus-per-task is given again: since Slurm 22.05 a
    // step no longer takes it from the job.
    s << "engine=" << quoted(l.mpi_engine) << "\n"
      << "launch=(srun " << quoted("--mpi=" + config_.srun_mpi) << " --ntasks=" << l.ranks
      << " --cpus-per-task=" << l.threads << ")\n";
  } else {
    s << "engine=" << quoted(l.engine) << "\n"
      << "launch=()\n";
  }
  s << "folder=" << quoted(l.folder) << "\n"
    << "threads=" << l.threads << "\n"
    << "cache=(" << (l.cache.empty() ? "" : "--cache " + quoted(l.cache)) << ")\n"
    << R"sh(# Runs the engine in the background so that the traps above can reach it; a trap interrupts
# `wait`, so it waits again until the engine has really ended, and returns its exit status.
run() {
  # Told to stop before the engine started: the newest checkpoint stands, as if it had just been
  # written (a signal in the instant before the engine's handler is set is passed on below).
  if [ "$stopping" -eq 1 ]; then return 3; fi
  "${launch[@]}" "$engine" run "$@" --threads "$threads" --progress json --defer-pictures "${cache[@]}" &
  pid=$!
  if [ "$stopping" -eq 1 ]; then stop_run; fi
  local rc
  while :; do
    wait "$pid"
    rc=$?
    kill -0 "$pid" 2>/dev/null || break
  done
  # A trap that came as the engine ended leaves wait's 128+signal in rc while bash has reaped the
  # engine; asking once more gives its own status (127: there was nothing more to ask).
  if [ "$rc" -gt 128 ]; then
    wait "$pid" 2>/dev/null
    again=$?
    if [ "$again" -ne 127 ]; then rc=$again; fi
  fi
  pid=0
  return "$rc"
}
earlier_files() {
  ls -A "$folder" | grep -qv -e '^scene\.json$' -e '^progress\.jsonl$' -e '^stderr\.log$' -e '^slurm-job\.sh$'
}
# The step of the newest checkpoint the engine announced in progress.jsonl (this script's output),
# -1 where there is none.
newest_checkpoint() {
  local step
  step=$(grep '"event":"checkpoint"' "$folder/progress.jsonl" 2>/dev/null | tail -n 1 |
    sed -n 's/.*"step":\([0-9][0-9]*\).*/\1/p')
  echo "${step:--1}"
}
before=$(newest_checkpoint)
if earlier_files; then
  run --resume "$folder"
  rc=$?
  # 2: no usable checkpoint there; start afresh (unless already told to stop).
  if [ "$rc" -eq 2 ] && [ "$stopping" -eq 0 ]; then
    run "$folder/scene.json" --out "$folder"
    rc=$?
  fi
else
  run "$folder/scene.json" --out "$folder"
  rc=$?
fi
if [ "$at_limit" -eq 1 ] && [ "$rc" -eq 3 ]; then
  # Checkpointed before the time limit: back into the queue, to resume from it. A run whose set-up
  # outlasts the time before the signal stops where it resumed and would be requeued for ever:
  # after two resumes in a row that got no further, a third is not requeued, and the job fails
  # saying why (Slurm may signal a minute early, so one unlucky window is no proof).
  step=$(newest_checkpoint)
  line="{\"event\":\"requeue\",\"reason\":\"time limit\",\"step\":$step}"
  if [ "$step" -le "$before" ] &&
    [ "$(grep -F '"event":"requeue"' "$folder/progress.jsonl" 2>/dev/null | tail -n 3 | grep -cxF "$line")" -eq 3 ]; then
    echo "error: three resumes in a row were stopped by the time limit's signal before they got" \
      "past step $step: the run's set-up takes longer than the time limit less the signal's lead" \
      "(pdsfem serve --time-limit, --signal-lead) leaves; not requeued" >&2
    exit )sh"
    << kExitStalledAtTimeLimit << R"sh(
  fi
  echo "$line"
  scontrol requeue "$SLURM_JOB_ID"
fi
exit "$rc"
)sh";
  return s.str();
}

Result<std::string> SlurmExecutor::start(const AttemptLaunch& launch) {
  const fs::path script = fs::path(launch.folder) / "slurm-job.sh";
  {
    std::ofstream out(script);
    out << batch_script(launch);
    if (!out.flush()) return Status::io("cannot write " + script.string());
  }
  const std::vector<std::string> argv = {
      "sbatch", "--parsable", "--output=" + slurm_file_name((fs::path(launch.folder) / "progress.jsonl").string()),
      "--error=" + slurm_file_name((fs::path(launch.folder) / "stderr.log").string()), script.string()};
  Result<CommandOutput> r = run_command(argv, config_.command_timeout_seconds);
  if (!r) return r.status();
  std::string id = trim(r->out);
  id = id.substr(0, id.find(';'));  // "ID;CLUSTER" on a multi-cluster setup
  if (r->exit_code == 0 && is_job_id(id)) return id;
  // No id: the controller may still have taken the job (sbatch timed out after submitting). A job
  // of this attempt's name is this attempt's; else nothing runs and the start failed.
  Result<std::string> found = find(launch.name);
  if (found && !found->empty()) return *found;
  if (r->exit_code != 0)
    return Status::io(command_text(argv) + " failed (exit " + std::to_string(r->exit_code) + "): " + trim(r->err));
  return Status::io(command_text(argv) + " printed no job id: '" + trim(r->out) + "'");
}

std::optional<RunObservation> SlurmExecutor::ended_job(const WatchedRun& w) const {
  const auto gone = [&] {
    // Nobody knows the job any more: a run that finished leaves its result behind.
    std::error_code ec;
    if (fs::exists(fs::path(w.folder) / "result.json", ec))
      return RunObservation{RunObservation::Phase::kEnded,
                            "UNKNOWN",
                            RunEndKind::kExited,
                            0,
                            "Slurm no longer knows job " + w.handle + "; its result.json is there",
                            ""};
    return RunObservation{RunObservation::Phase::kEnded,
                          "UNKNOWN",
                          RunEndKind::kLost,
                          -1,
                          "Slurm no longer knows job " + w.handle + " and it left no result",
                          ""};
  };
  if (!is_job_id(w.handle)) return gone();  // found by its name after a crash, no longer held
  // The state and exit code of a job that ended: from the controller while it holds the job...
  Result<CommandOutput> c = run_command({"scontrol", "show", "job", "-o", w.handle}, config_.command_timeout_seconds);
  if (!c || c->timed_out) return std::nullopt;
  if (c->exit_code == 0) {
    const std::string state = scontrol_field(c->out, "JobState");
    if (state.empty()) return std::nullopt;
    return slurm_observation(state, is_final_slurm_state(state) ? scontrol_field(c->out, "ExitCode") : "");
  }
  if (!says_unknown_job(*c)) return std::nullopt;  // the controller did not answer: ask again later
  // ...then from accounting, where there is one. Only an answer that the job is unknown there too
  // (or that there is no accounting) makes it gone; any other failure is asked about again.
  Result<CommandOutput> a = run_command(
      {"sacct", "--noheader", "--parsable2", "--allocations", "--jobs=" + w.handle, "--format=State,ExitCode"},
      config_.command_timeout_seconds);
  if (!a || a->timed_out) return std::nullopt;
  if (a->exit_code == 0) {
    std::vector<std::string> f = split(trim(split(a->out + "\n", '\n')[0]), '|');
    if (f.size() == 2 && !f[0].empty()) return slurm_observation(f[0], f[1]);
    return gone();
  }
  if (a->err.find("accounting storage is disabled") != std::string::npos) return gone();
  return std::nullopt;
}

std::map<std::string, RunObservation> SlurmExecutor::watch(const std::vector<WatchedRun>& runs) {
  std::map<std::string, RunObservation> out;
  if (runs.empty()) return out;
  std::string ids;
  for (const WatchedRun& w : runs)
    if (is_job_id(w.handle)) ids += (ids.empty() ? "" : ",") + w.handle;
  // One query for all: id and state. Jobs the controller no longer holds are missing from it
  // (or, for some versions, make it fail with "Invalid job id": then each is asked alone).
  std::map<std::string, std::string> states;
  if (!ids.empty()) {
    std::vector<std::string> argv = {"squeue", "--noheader", "--states=all", "--jobs=" + ids, "--format=%i|%T"};
    Result<CommandOutput> q = run_command(argv, config_.command_timeout_seconds);
    if (!q || q->timed_out || (q->exit_code != 0 && !says_unknown_job(*q))) {
      report(command_text(argv), q);
      return out;  // no answer: every run is asked about again at the next watch
    }
    for (const std::string& line : split(q->out, '\n')) {
      std::vector<std::string> f = split(trim(line), '|');
      if (f.size() == 2) states[f[0]] = f[1];
    }
  }
  for (const WatchedRun& w : runs) {
    auto st = states.find(w.handle);
    if (st != states.end() && !is_final_slurm_state(st->second)) {
      out[w.handle] = slurm_observation(st->second, "");
      continue;
    }
    if (std::optional<RunObservation> o = ended_job(w)) {
      const auto [line, age] = newest_progress_line(w.folder);
      out[w.handle] = requeue_aware(*o, line, age, kRequeueGraceSeconds);
    }
  }
  return out;
}

void SlurmExecutor::cancel(const std::string& handle) {
  const std::vector<std::string> argv = {"scancel", handle};
  report(command_text(argv), run_command(argv, config_.command_timeout_seconds));
}

void SlurmExecutor::kill(const std::string& handle) {
  const std::vector<std::string> argv = {"scancel", "--signal=KILL", handle};
  Result<CommandOutput> r = run_command(argv, config_.command_timeout_seconds);
  if (r && r->exit_code != 0 && r->err.find("already completing or completed") != std::string::npos) return;
  report(command_text(argv), r);
}

Result<std::string> SlurmExecutor::find(const std::string& name) {
  const std::vector<std::string> argv = {"squeue", "--noheader",     "--states=all",
                                         "--me",   "--name=" + name, "--format=%i"};
  Result<CommandOutput> r = run_command(argv, config_.command_timeout_seconds);
  if (!r) return r.status();
  if (r->exit_code != 0 || r->timed_out)
    return Status::io(command_text(argv) + " failed (exit " + std::to_string(r->exit_code) + "): " + trim(r->err));
  return trim(split(r->out + "\n", '\n')[0]);
}

}  // namespace pdsfem::service
