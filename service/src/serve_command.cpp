// `pdsfem serve`: the daemon. Start-up order matters: take the data folder's lock (one daemon a
// folder), open the store, stop any run a dead daemon left and requeue its jobs, then start the
// executor and the HTTP server. SIGTERM or SIGINT stops it cleanly: the server stops accepting,
// the runs are asked to checkpoint and stop, and their jobs go back to the queue.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "bearer_token.h"
#include "client_defaults.h"
#include "http_api.h"
#include "job_key.h"
#include "local_executor.h"
#include "service_commands.h"
#include "sqlite_store.h"

namespace pdsfem::service {
namespace {

namespace fs = std::filesystem;

struct ServeOptions {
  std::string data = kDefaultDataDir;
  std::string bind = "127.0.0.1";
  int port = kDefaultPort;
  int jobs = 1;
  int threads_per_job = 1;
  int max_attempts = 3;
  std::string token_file;
  std::string engine;  // the executable that runs scenes; default: this one
  double lease_seconds = 30;
  double cancel_grace = 10;
};

bool is_loopback(const std::string& address) {
  return address == "127.0.0.1" || address == "localhost" || address == "::1";
}

std::string random_owner() {
  std::random_device device;
  return sha256_hex(std::to_string(device()) + std::to_string(::getpid()) + std::to_string(now_seconds()))
      .substr(0, 16);
}

// An exclusive lock on DATA/daemon.lock for the daemon's life; -1 when another daemon holds it.
int lock_data_dir(const fs::path& data) {
  int fd = ::open((data / "daemon.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Stops the runs of a daemon that died (PR_SET_PDEATHSIG normally has) and requeues their jobs.
Status recover(JobStore& store, const std::string& owner) {
  Result<std::vector<StaleAttempt>> stale = store.stale_attempts(owner);
  if (!stale) return stale.status();
  for (const StaleAttempt& a : stale.value()) {
    if (!kill_orphan(static_cast<pid_t>(a.pid), a.pid_start, 10)) {
      return Status::internal("run " + std::to_string(a.pid) + " of a previous daemon does not stop");
    }
  }
  Result<int> requeued = store.requeue_stale(owner);
  if (!requeued) return requeued.status();
  if (requeued.value() > 0)
    std::fprintf(stderr, "pdsfem serve: requeued %d job(s) of a previous daemon\n", requeued.value());
  return Status::ok();
}

std::string self_executable() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : self.string();
}

int serve(const ServeOptions& o) {
  Result<std::string> token = load_token(o.token_file);
  if (!token) return std::fprintf(stderr, "pdsfem serve: %s\n", token.status().message().c_str()), 2;
  if (!is_loopback(o.bind) && token->empty()) {
    std::fprintf(stderr, "pdsfem serve: binding %s needs a bearer token (--token-file or PDSFEM_TOKEN)\n",
                 o.bind.c_str());
    return 2;
  }
  fs::path data = fs::absolute(o.data);
  std::error_code ec;
  fs::create_directories(data, ec);
  int lock = lock_data_dir(data);
  if (lock < 0) return std::fprintf(stderr, "pdsfem serve: another daemon uses %s\n", data.c_str()), 1;
  Result<std::unique_ptr<JobStore>> store = JobStore::open((data / "pdsfem.sqlite").string());
  if (!store) return std::fprintf(stderr, "pdsfem serve: %s\n", store.status().to_string().c_str()), 1;
  std::string owner = random_owner();
  Status s = recover(**store, owner);
  if (!s) return std::fprintf(stderr, "pdsfem serve: %s\n", s.to_string().c_str()), 1;

  // Signals go to one thread that waits for them; the others (and the runs' forks) block them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  ExecutorConfig ec_config{o.engine.empty() ? self_executable() : o.engine,
                           data.string(),
                           o.jobs,
                           o.threads_per_job,
                           owner,
                           o.lease_seconds,
                           2,
                           o.cancel_grace,
                           0.2};
  LocalExecutor executor(**store, ec_config);
  ApiConfig api_config;
  api_config.token = token.value();
  api_config.max_attempts = o.max_attempts;
  HttpApi api(**store, executor.counters(), api_config);
  httplib::Server server;
  server.new_task_queue = [] { return new httplib::ThreadPool(16); };
  api.install(server);
  if (!server.bind_to_port(o.bind, o.port)) {
    std::fprintf(stderr, "pdsfem serve: cannot listen on %s:%d\n", o.bind.c_str(), o.port);
    return 1;
  }
  executor.start();
  std::string url = "http://" + o.bind + ":" + std::to_string(o.port);
  std::ofstream(data / "daemon.json") << nlohmann::json{{"pid", ::getpid()}, {"url", url}}.dump() << "\n";
  std::printf("pdsfem serve: listening on %s, data %s, %d job(s) x %d thread(s)\n", url.c_str(), data.c_str(), o.jobs,
              o.threads_per_job);
  std::fflush(stdout);
  std::thread listener([&server] { server.listen_after_bind(); });
  int signal = 0;
  sigwait(&stop_signals, &signal);
  std::printf("pdsfem serve: stopping (signal %d)\n", signal);
  std::fflush(stdout);
  server.stop();
  listener.join();
  executor.stop();
  fs::remove(data / "daemon.json", ec);
  ::close(lock);
  return 0;
}

}  // namespace

int serve_command(int argc, char** argv) {
  CLI::App app{"Run the job daemon: campaigns over HTTP, a SQLite queue, local engine runs", "pdsfem serve"};
  ServeOptions o;
  app.add_option("--data", o.data, "data folder: database and job folders")->capture_default_str();
  app.add_option("--bind", o.bind, "address to listen on; not loopback needs a token")->capture_default_str();
  app.add_option("--port", o.port, "TCP port")->capture_default_str()->check(CLI::Range(1, 65535));
  app.add_option("--jobs", o.jobs, "runs at once")->capture_default_str()->check(CLI::Range(1, 1024));
  app.add_option("--threads-per-job", o.threads_per_job, "threads of each run")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app.add_option("--max-attempts", o.max_attempts, "attempts before a job fails")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app.add_option("--token-file", o.token_file, "file holding the bearer token (else PDSFEM_TOKEN)");
  app.add_option("--lease-seconds", o.lease_seconds, "lease of a running attempt, renewed every 2 s")
      ->capture_default_str();
  app.add_option("--cancel-grace", o.cancel_grace, "seconds between SIGTERM and SIGKILL")->capture_default_str();
  app.add_option("--engine", o.engine, "executable that runs scenes (tests; default: this pdsfem)")->group("");
  CLI11_PARSE(app, argc, argv);
  return serve(o);
}

}  // namespace pdsfem::service
