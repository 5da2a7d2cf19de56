// `pdsfem run SCENE.json --out DIR` and `pdsfem run --resume DIR`: one scene, from the start or
// from the newest checkpoint in DIR. SIGTERM and SIGINT stop the run at the next step boundary.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "cli/commands.h"
#include "cli/progress_printer.h"
#include "io/atomic_file.h"
#include "pdsfem/simulation.h"

namespace pdsfem::cli {
namespace {

Simulation* g_running = nullptr;

extern "C" void on_stop_signal(int) {
  if (g_running) g_running->request_stop();
}

int report(const Status& s) {
  std::fprintf(stderr, "error%s%s: %s\n", s.field().empty() ? "" : " at ", s.field().c_str(), s.message().c_str());
  return s.exit_code();
}

}  // namespace

int run_command(int argc, char** argv) {
  CLI::App app{"Run one scene", "pdsfem run"};
  std::string scene_path, out_dir, resume_dir, progress = isatty(STDERR_FILENO) ? "bar" : "none";
  int threads = 0;
  app.add_option("SCENE", scene_path, "scene JSON");
  app.add_option("--out", out_dir, "run folder for result.json, checkpoints and pictures");
  app.add_option("--resume", resume_dir, "continue the run in this folder from its newest valid checkpoint");
  app.add_option("--threads", threads, "OpenMP threads (0: default)")->check(CLI::Range(0, 1024));
  app.add_option("--progress", progress, "bar, json or none")->check(CLI::IsMember({"bar", "json", "none"}));
  CLI11_PARSE(app, argc, argv);
  if (!resume_dir.empty()) {
    return report(Status::invalid("--resume", "this build cannot resume yet: checkpoints are not written"));
  }
  if (scene_path.empty() || out_dir.empty()) return report(Status::invalid("SCENE", "give SCENE.json and --out DIR"));

  Result<Scene> scene = scene_from_file(scene_path);
  if (!scene) return report(scene.status());
  ProgressPrinter printer(progress == "json" ? ProgressMode::kJson : progress == "bar" ? ProgressMode::kBar : ProgressMode::kNone);
  SimulationOptions options;
  options.threads = threads;
  options.out_dir = out_dir;
  options.on_progress = [&](const Progress& p) { printer.progress(p); };
  options.on_event = [&](const nlohmann::json& e) { printer.event(e); };
  Status st = io::make_directories(out_dir);
  if (st) st = io::write_file_atomically(out_dir + "/scene.json", scene_to_json(*scene).dump(2) + "\n");
  if (!st) return report(st);

  auto sim = Simulation::create(*scene, options);
  if (!sim) return report(sim.status());
  g_running = sim->get();
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
  st = (*sim)->run();
  g_running = nullptr;
  printer.finish();
  if (!st) return report(st);
  if (progress != "json") std::printf("%s/result.json\n", out_dir.c_str());
  return 0;
}

}  // namespace pdsfem::cli
