// Crack files, result document and pictures of a finished run (see the header).
#include "analysis/run_artifacts.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "analysis/crack_facets.h"
#include "io/atomic_file.h"
#include "io/crack_surface.h"

extern char** environ;

namespace pdsfem::analysis {
namespace {

namespace fs = std::filesystem;

const char* const kPictureFiles[] = {"crack_perspective.png", "crack_front.png", "crack_side.png",
                                     "crack_top.png",         "force.png",       "energy.png"};
constexpr int kRendererMissingPackage = 3;  // render_run.py's exit status for a missing package

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

bool is_file(const std::string& p) {
  std::error_code ec;
  return !p.empty() && fs::is_regular_file(p, ec);
}

// The last non-empty lines of the renderer's log: its reason, in its own words.
std::string log_tail(const std::string& path, int lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) all.push_back(line);
  std::string out;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0; i < all.size(); ++i)
    out += (out.empty() ? "" : " | ") + all[i];
  return out;
}

// Runs argv with stdout and stderr appended to `log`; returns the exit status, or -1 if it could
// not start (errno_out holds why), or 128 + signal.
int run_child(const std::vector<std::string>& args, const std::string& log, int& errno_out) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    errno_out = rc;
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

nlohmann::json pictures_to_json(const PicturesOutcome& p) {
  return {{"status", p.status}, {"reason", p.reason}, {"files", p.files}, {"script", p.script}, {"seconds", p.seconds}};
}

std::string render_script_path() {
  if (const char* env = std::getenv("PDSFEM_RENDER_SCRIPT"); env && *env) return env;
  const std::string exe = executable_dir();
  std::vector<std::string> candidates;
  if (!exe.empty()) candidates.push_back(exe + "/../share/pdsfem/render_run.py");
#ifdef PDSFEM_RENDER_SCRIPT_BUILD
  candidates.push_back(PDSFEM_RENDER_SCRIPT_BUILD);
#endif
#ifdef PDSFEM_RENDER_SCRIPT_INSTALL
  candidates.push_back(PDSFEM_RENDER_SCRIPT_INSTALL);
#endif
  for (const std::string& c : candidates)
    if (is_file(c)) return fs::weakly_canonical(c).string();
  return {};
}

PicturesOutcome render_pictures(const std::string& run_dir) {
  const auto start = std::chrono::steady_clock::now();
  PicturesOutcome out;
  const char* env_python = std::getenv("PDSFEM_PYTHON");
  const std::string python = env_python && *env_python ? env_python : "/usr/bin/python3";
  out.script = render_script_path();
  std::error_code ec;
  fs::create_directories(run_dir + "/pictures", ec);
  if (out.script.empty()) {
    out.status = "skipped", out.reason = "renderer render_run.py not found (set PDSFEM_RENDER_SCRIPT)";
  } else if (ec) {
    out.status = "failed", out.reason = "cannot create " + run_dir + "/pictures: " + ec.message();
  } else if (::access(python.c_str(), X_OK) != 0) {
    out.status = "skipped", out.reason = python + " not found or not executable";
  } else {
    const std::string log = run_dir + "/pictures/render.log";
    int err = 0;
    const int rc = run_child({python, out.script, run_dir}, log, err);
    if (rc == 0) {
      out.status = "written";
      for (const char* f : kPictureFiles) out.files.push_back(std::string("pictures/") + f);
    } else if (rc == kRendererMissingPackage) {
      out.status = "skipped", out.reason = log_tail(log, 1);
    } else if (rc < 0) {
      out.status = "skipped", out.reason = "cannot start " + python + ": " + std::strerror(err);
    } else {
      out.status = "failed", out.reason = "render_run.py exit status " + std::to_string(rc) + ": " + log_tail(log, 3);
    }
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

Status write_run_artifacts(const std::string& dir, const model::Model& model, const std::vector<std::uint8_t>& broken,
                           const Scene& scene, nlohmann::json result, bool defer_pictures) {
  Status st = io::write_crack_surface(dir, crack_surface(model, broken, impact_frame(scene)));
  if (!st) return st;
  PicturesOutcome pictures;
  pictures.status = scene.output.pictures && defer_pictures ? "pending" : "skipped";
  pictures.reason = !scene.output.pictures ? "scene output.pictures is false"
                    : defer_pictures       ? "to be drawn after the run (pdsfem render " + dir + ")"
                                           : "not drawn yet";
  result["pictures"] = pictures_to_json(pictures);
  st = io::write_file_atomically(dir + "/result.json", result.dump(2) + "\n");
  if (!st || !scene.output.pictures || defer_pictures) return st;
  result["pictures"] = pictures_to_json(render_pictures(dir));  // reads result.json for its captions
  return io::write_file_atomically(dir + "/result.json", result.dump(2) + "\n");
}

Result<nlohmann::json> draw_pending_pictures(const std::string& dir) {
  const std::string path = dir + "/result.json";
  std::ifstream in(path);
  if (!in) return Status::invalid("RUN_DIR", path + " cannot be read: not a finished run's folder");
  nlohmann::json result = nlohmann::json::parse(in, nullptr, false);
  if (!result.is_object() || !result.contains("pictures") || !result["pictures"].is_object())
    return Status::corrupt(path + " is not a run's result document (no \"pictures\" object)");
  if (result["pictures"].value("status", "") != "pending") return result["pictures"];
  result["pictures"] = pictures_to_json(render_pictures(dir));
  Status st = io::write_file_atomically(path, result.dump(2) + "\n");
  if (!st) return st;
  return result["pictures"];
}

}  // namespace pdsfem::analysis
