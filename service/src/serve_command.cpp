// `pdsfem serve`: the daemon. Start-up order matters: take the data folder's lock (one daemon a
// folder), open the store, stop any run a dead daemon left and requeue its jobs, then start the
// executor and the HTTP server. SIGTERM or SIGINT stops it cleanly: the server stops accepting,
// the runs are asked to checkpoint and stop, and their jobs go back to the queue.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include "client/client_defaults.h"
#include "executors/job_runner.h"
#include "executors/local_executor.h"
#include "executors/slurm_executor.h"
#include "http/bearer_token.h"
#include "http/http_api.h"
#include "http/http_server.h"
#include "service_commands.h"
#include "store/job_key.h"
#include "store/sqlite_store.h"

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

struct ServeOptions {
  std::string data = kDefaultDataDir;
  std::string bind = "127.0.0.1";
  int port = kDefaultPort;
  int jobs = 1;
  int threads_per_job = 1;
  int ranks_per_job = 1;
  std::string mpi_engine;  // default: pdsfem-mpi beside this executable
  int max_attempts = 3;
  std::string token_file;
  std::string engine;  // the executable that runs scenes; default: this one
  double lease_seconds = 30;
  double cancel_grace = 10;
  ConnectionLimits connections;
  std::string executor = "local";
  SlurmConfig slurm;
  double watch_seconds = 0;  // 0: the executor's default (local 0.2 s, slurm 5 s)
  int render_jobs = 0;       // 0: the executor's default (local: the --jobs slots, slurm 1)
};

bool is_loopback(const std::string& address) {
  return address == "127.0.0.1" || address == "localhost" || address == "::1";
}

std::string random_owner() {
  std::random_device device;
  return sha256_hex(std::to_string(device()) + std::to_string(::getpid()) + std::to_string(now_seconds()))
      .substr(0, 16);
}

// The data folder: created when missing; an error that says what is wrong with it otherwise.
Status prepare_data_dir(const fs::path& data) {
  std::error_code ec;
  fs::file_status st = fs::status(data, ec);
  if (fs::exists(st) && !fs::is_directory(st)) return Status::io(data.string() + " is not a directory");
  if (!fs::exists(st)) {
    fs::create_directories(data, ec);
    if (ec) return Status::io("cannot create the data folder " + data.string() + ": " + ec.message());
  }
  if (::access(data.c_str(), R_OK | W_OK | X_OK) != 0)
    return Status::io("cannot use the data folder " + data.string() + ": " + std::strerror(errno));
  return Status::ok();
}

// The pid of the daemon that holds the folder, from its daemon.json, for the message.
std::string holder_of(const fs::path& data) {
  std::ifstream in(data / "daemon.json");
  nlohmann::json info = nlohmann::json::parse(in, nullptr, false);
  if (info.is_object() && info.contains("pid") && info["pid"].is_number_integer())
    return " (pid " + std::to_string(info["pid"].get<long long>()) + ")";
  return "";
}

// Exclusive locks, held for the daemon's life by descriptors that it never closes before it
// exits: one on the data folder itself and one on the database file, so that deleting or
// replacing daemon.lock (still taken, for older tools) cannot let a second daemon in.
struct DataLocks {
  std::vector<int> fds;
  ~DataLocks() {
    for (int fd : fds) ::close(fd);
  }
};

// Takes an exclusive flock on `path` (opened with `flags`) for the daemon's life.
Status lock_path(const fs::path& data, const fs::path& path, int flags, DataLocks& locks) {
  int fd = ::open(path.c_str(), flags | O_CLOEXEC, 0644);
  if (fd < 0) return Status::io("cannot open " + path.string() + ": " + std::strerror(errno));
  locks.fds.push_back(fd);
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return Status::ok();
  if (errno == EWOULDBLOCK)
    return Status::io("another daemon uses " + data.string() + holder_of(data) + " (it holds the lock on " +
                      path.string() + ")");
  return Status::io("cannot lock " + path.string() + ": " + std::strerror(errno));
}

// Room for the connections the server admits: the soft descriptor limit raised towards the hard.
void raise_descriptor_limit(ConnectionLimits& limits) {
  rlimit r{};
  if (::getrlimit(RLIMIT_NOFILE, &r) != 0) return;
  rlim_t want = static_cast<rlim_t>(limits.max_connections) + 256;
  if (r.rlim_cur < want) {
    r.rlim_cur = std::min(want, r.rlim_max);
    ::setrlimit(RLIMIT_NOFILE, &r);
    ::getrlimit(RLIMIT_NOFILE, &r);
  }
  if (r.rlim_cur < want) limits.max_connections = std::max<int>(16, static_cast<int>(r.rlim_cur) - 256);
}

std::string self_executable() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : self.string();
}

// pdsfem-mpi (--mpi-engine, or beside this executable), executable.
Status find_mpi_engine(const ServeOptions& o, std::string& mpi_engine) {
  // Beside the engine the threaded runs use, so that both are the same build.
  mpi_engine = o.mpi_engine.empty() ? (o.engine.empty() ? self_executable() : o.engine) + "-mpi" : o.mpi_engine;
  if (::access(mpi_engine.c_str(), X_OK) != 0)
    return Status::invalid("--ranks-per-job",
                           "runs of " + std::to_string(o.ranks_per_job) + " ranks need pdsfem-mpi, " + "and " +
                               mpi_engine + " is not an executable (build with -DPDSFEM_MPI=ON, or give --mpi-engine)");
  return Status::ok();
}

// mpirun on PATH, for runs over ranks on this machine (the local executor; under Slurm the batch
// script's srun starts the ranks).
Result<std::string> find_mpirun(const ServeOptions& o) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/mpirun";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
      return fs::absolute(candidate).string();
  }
  return Status::invalid("--ranks-per-job", "runs of " + std::to_string(o.ranks_per_job) +
                                                " ranks need mpirun on PATH (Debian's openmpi-bin)");
}

int serve(const ServeOptions& o) {
  Result<std::string> token = load_token(o.token_file);
  if (!token) return std::fprintf(stderr, "pdsfem serve: %s\n", token.status().message().c_str()), 2;
  if (!is_loopback(o.bind) && token->empty()) {
    std::fprintf(stderr, "pdsfem serve: binding %s needs a bearer token (--token-file or PDSFEM_TOKEN)\n",
                 o.bind.c_str());
    return 2;
  }
  fs::path data = fs::absolute(o.data).lexically_normal();
  Status s = prepare_data_dir(data);
  if (!s) return std::fprintf(stderr, "pdsfem serve: %s\n", s.message().c_str()), 1;
  DataLocks locks;
  if (!(s = lock_path(data, data, O_RDONLY | O_DIRECTORY, locks)) ||
      !(s = lock_path(data, data / "daemon.lock", O_RDWR | O_CREAT | O_NOFOLLOW, locks)))
    return std::fprintf(stderr, "pdsfem serve: %s\n", s.message().c_str()), 1;
  const fs::path db = data / "pdsfem.sqlite";
  Result<std::unique_ptr<JobStore>> store = JobStore::open(db.string());
  if (!store) {
    std::fprintf(stderr, "pdsfem serve: refusing to start: %s\n", store.status().message().c_str());
    return 1;
  }
  // The database file too (SQLite itself uses POSIX locks, which flock does not touch; this
  // descriptor is closed only after the store).
  if (!(s = lock_path(data, db, O_RDONLY | O_NOFOLLOW, locks)))
    return std::fprintf(stderr, "pdsfem serve: %s\n", s.message().c_str()), 1;
  std::string owner = random_owner();

  // Signals go to one thread that waits for them; the others (and the runs' forks) block them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  RunnerConfig runner_config;
  runner_config.engine = o.engine.empty() ? self_executable() : o.engine;
  runner_config.data_dir = data.string();
  runner_config.jobs = o.jobs;
  runner_config.threads_per_job = o.threads_per_job;
  runner_config.ranks_per_job = o.ranks_per_job;
  runner_config.owner = owner;
  runner_config.lease_seconds = o.lease_seconds;
  runner_config.cancel_grace_seconds = o.cancel_grace;
  std::unique_ptr<Executor> executor;
  if (o.ranks_per_job > 1) {
    if (Status found = find_mpi_engine(o, runner_config.mpi_engine); !found)
      return std::fprintf(stderr, "pdsfem serve: %s\n", found.to_string().c_str()), 2;
  }
  if (o.executor == "slurm") {
    executor = std::make_unique<SlurmExecutor>(o.slurm);
    runner_config.watch_seconds = o.watch_seconds > 0 ? o.watch_seconds : 5;
    runner_config.render_slots = o.render_jobs > 0 ? o.render_jobs : 1;  // pictures are drawn here
  } else {
    std::string mpirun;
    if (o.ranks_per_job > 1) {
      Result<std::string> found = find_mpirun(o);
      if (!found) return std::fprintf(stderr, "pdsfem serve: %s\n", found.status().to_string().c_str()), 2;
      mpirun = found.value();
    }
    executor = std::make_unique<LocalExecutor>(mpirun);
    if (o.watch_seconds > 0) runner_config.watch_seconds = o.watch_seconds;
    runner_config.render_slots = o.render_jobs;
  }
  JobRunner runner(**store, *executor, runner_config);
  // What a dead daemon left: its Slurm jobs adopted, its local runs stopped and their jobs requeued.
  s = runner.recover();
  if (!s) return std::fprintf(stderr, "pdsfem serve: %s\n", s.to_string().c_str()), 1;
  ApiConfig api_config;
  api_config.token = token.value();
  api_config.max_attempts = o.max_attempts;
  api_config.data_dir = data.string();
  HttpApi api(**store, runner.counters(), api_config);
  ConnectionLimits connections = o.connections;
  connections.max_body_bytes = api_config.limits.max_body_bytes;
  raise_descriptor_limit(connections);
  DaemonServer server(connections);
  api.install(server);
  std::string why;
  if (!server.bind(o.bind, o.port, why)) {
    std::fprintf(stderr, "pdsfem serve: cannot listen on %s:%d: %s\n", o.bind.c_str(), o.port, why.c_str());
    return 1;
  }
  runner.start();
  std::string url = "http://" + o.bind + ":" + std::to_string(o.port);
  std::ofstream(data / "daemon.json") << nlohmann::json{{"pid", ::getpid()}, {"url", url}}.dump() << "\n";
  std::printf("pdsfem serve: listening on %s, data %s, %d job(s) x %d rank(s) x %d thread(s) on the %s executor\n",
              url.c_str(), data.c_str(), o.jobs, o.ranks_per_job, o.threads_per_job, o.executor.c_str());
  std::fflush(stdout);
  std::thread listener([&server] { server.listen_after_bind(); });
  int signal = 0;
  sigwait(&stop_signals, &signal);
  std::printf("pdsfem serve: stopping (signal %d)\n", signal);
  std::fflush(stdout);
  api.stop_watches();
  server.stop();
  listener.join();
  runner.stop();
  std::error_code ec;
  fs::remove(data / "daemon.json", ec);
  return 0;
}

}  // namespace

int serve_command(int argc, char** argv) {
  CLI::App app{"Run the job daemon: campaigns over HTTP, a SQLite queue, engine runs here or on Slurm", "pdsfem serve"};
  ServeOptions o;
  app.add_option("--data", o.data, "data folder: database and job folders")->capture_default_str();
  app.add_option("--bind", o.bind, "address to listen on; not loopback needs a token")->capture_default_str();
  app.add_option("--port", o.port, "TCP port")->capture_default_str()->check(CLI::Range(1, 65535));
  app.add_option("--jobs", o.jobs, "runs at once")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--threads-per-job", o.threads_per_job, "threads of each run")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--ranks-per-job", o.ranks_per_job,
                 "MPI ranks of each run, each with --threads-per-job threads: mpirun of pdsfem-mpi here, srun "
                 "of it under --executor slurm")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--mpi-engine", o.mpi_engine, "pdsfem-mpi for --ranks-per-job (default: beside this pdsfem)");
  app.add_option("--max-attempts", o.max_attempts, "attempts before a job fails")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--token-file", o.token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  app.add_option("--lease-seconds", o.lease_seconds, "lease of a running attempt, renewed every 2 s")
      ->capture_default_str();
  app.add_option("--cancel-grace", o.cancel_grace, "seconds between SIGTERM and SIGKILL")->capture_default_str();
  app.add_option("--request-deadline", o.connections.request_deadline, "s from a request's first byte to its last")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--max-connections", o.connections.max_connections, "open connections at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--max-client-connections", o.connections.max_per_client, "open connections at once from one address")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app.add_option("--executor", o.executor, "where runs run: local child processes, or Slurm batch jobs")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "slurm"}));
  app.add_option("--partition", o.slurm.partition, "Slurm partition of the runs (default: the cluster's)");
  app.add_option("--account", o.slurm.account, "Slurm account of the runs (default: the user's)");
  app.add_option("--time-limit", o.slurm.time_limit,
                 "Slurm time limit of each run (sbatch --time); a run at its limit checkpoints and is requeued");
  app.add_option("--srun-mpi", o.slurm.srun_mpi,
                 "srun --mpi of runs over ranks under Slurm: the cluster's PMI plugin for OpenMPI")
      ->capture_default_str();
  app.add_option("--signal-lead", o.slurm.signal_lead_seconds,
                 "seconds before the time limit at which a Slurm run is told to checkpoint")
      ->capture_default_str()
      ->check(CLI::Range(10, 86400));
  app.add_option("--watch-seconds", o.watch_seconds,
                 "how often runs' states are asked for (default: 0.2 local, 5 slurm)")
      ->check(CLI::Range(0.05, 600.0));
  app.add_option("--render-jobs", o.render_jobs, "pictures drawn at once here (default: --jobs local, 1 slurm)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--engine", o.engine, "executable that runs scenes (tests; default: this pdsfem)")->group("");
  CLI11_PARSE(app, argc, argv);
  const bool slurm_only = !o.slurm.partition.empty() || !o.slurm.account.empty() || !o.slurm.time_limit.empty() ||
                          app.count("--signal-lead") > 0 || app.count("--srun-mpi") > 0;
  if (o.executor != "slurm" && slurm_only) {
    std::fprintf(stderr,
                 "pdsfem serve: --partition, --account, --time-limit, --signal-lead and --srun-mpi need --executor "
                 "slurm\n");
    return 2;
  }
  const std::string& plugin = o.slurm.srun_mpi;
  if (plugin.empty() ||
      !std::all_of(plugin.begin(), plugin.end(), [](unsigned char c) { return std::isalnum(c) || c == '_'; })) {
    std::fprintf(stderr,
                 "pdsfem serve: --srun-mpi must be a plugin name of letters, digits and _ (srun --mpi=list), not "
                 "'%s'\n",
                 plugin.c_str());
    return 2;
  }
  if (Status s = check_slurm_time_limit(o.slurm.time_limit); !s) {
    std::fprintf(stderr, "pdsfem serve: %s\n", s.to_string().c_str());
    return 2;
  }
  if (!o.slurm.time_limit.empty() && slurm_time_limit_seconds(o.slurm.time_limit) <= o.slurm.signal_lead_seconds) {
    std::fprintf(stderr, "pdsfem serve: --signal-lead (%d s) must be shorter than --time-limit %s\n",
                 o.slurm.signal_lead_seconds, o.slurm.time_limit.c_str());
    return 2;
  }
  return serve(o);
}

}  // namespace pdsfem::service
