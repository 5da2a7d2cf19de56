// `pdsfem run SCENE.json --out DIR` and `pdsfem run --resume DIR`: one scene, from the start or
// from the newest checkpoint in DIR. SIGTERM and SIGINT stop the run at the next step boundary.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>

#include "commands.h"
#include "progress_printer.h"
#include "pdsfem/run_folder.h"
#include "pdsfem/simulation.h"

namespace pdsfem::cli {
namespace {

std::atomic<Simulation*> g_running{nullptr};  // lock-free: read by the signal handler
volatile std::sig_atomic_t g_stop_before_run = 0;  // a stop asked for while the mesh was being built

extern "C" void on_stop_signal(int) {
  if (Simulation* sim = g_running.load())
    sim->request_stop();
  else
    g_stop_before_run = 1;
}

}  // namespace

void install_stop_signals(bool over_ranks) {
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
  // mpirun passes SIGUSR1 on to every rank and keeps their exit status; a SIGTERM or SIGINT it
  // answers by killing them itself. The daemon stops a run over ranks with SIGUSR1.
  if (over_ranks) std::signal(SIGUSR1, on_stop_signal);
}

int run_command(int argc, char** argv, std::shared_ptr<Ranks> ranks) {
  CLI::App app{"Run one scene", "pdsfem run"};
  std::string scene_path, out_dir, resume_dir, progress = isatty(STDERR_FILENO) ? "bar" : "none";
  int threads = 0;
  app.add_option("SCENE", scene_path, "scene JSON");
  app.add_option("--out", out_dir, "run folder for result.json, checkpoints and pictures");
  app.add_option("--resume", resume_dir, "continue the run in this folder from its newest valid checkpoint");
  app.add_option("--threads", threads, "OpenMP threads (0: default)")->check(CLI::Range(0, 1024));
  app.add_option("--progress", progress, "bar, json or none")->check(CLI::IsMember({"bar", "json", "none"}));
  bool defer_pictures = false;
  app.add_flag("--defer-pictures", defer_pictures,
               "leave the pictures \"pending\" in result.json for `pdsfem render DIR` (the daemon's way)");
  std::string cache_dir;
  app.add_option("--cache", cache_dir,
                 "folder of set-up results shared by runs (the dt bound's mass split, by mesh; created if missing): "
                 "the runs of one mesh balance it once, with the same bits");
  std::int64_t checkpoint_every_steps = 0;
  app.add_option("--checkpoint-every-steps", checkpoint_every_steps, "also checkpoint every N steps (tests)")
      ->check(CLI::NonNegativeNumber)
      ->group("");
  const bool root = !ranks || ranks->rank() == 0;
  if (!root) progress = "none";
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return root ? app.exit(e) : e.get_exit_code();
  }
  // Every rank reaches each of the checks below with the same arguments and files; only rank 0
  // says why it stops.
  auto fail = [&](const Status& st) { return root ? report_error(st) : st.exit_code(); };
  if (!resume_dir.empty() && (!scene_path.empty() || !out_dir.empty()))
    return fail(Status::invalid("--resume", "--resume DIR takes neither SCENE nor --out: the run folder holds both"));
  if (resume_dir.empty() && (scene_path.empty() || out_dir.empty()))
    return fail(Status::invalid("SCENE", "give SCENE.json and --out DIR, or --resume DIR"));

  ProgressPrinter printer(progress == "json"  ? ProgressMode::kJson
                          : progress == "bar" ? ProgressMode::kBar
                                              : ProgressMode::kNone);
  SimulationOptions options;
  options.threads = threads;
  options.out_dir = resume_dir.empty() ? out_dir : resume_dir;
  options.checkpoint_every_steps = checkpoint_every_steps;
  options.defer_pictures = defer_pictures;
  options.cache_dir = cache_dir;
  options.ranks = ranks;
  if (root) options.on_progress = [&](const Progress& p) { printer.progress(p); };
  if (root) options.on_event = [&](const nlohmann::json& e) {
    printer.event(e);
    // People see what resume skipped, and a cache that did not serve, even without --progress json.
    const std::string name = progress == "json" ? "" : e.value("event", "");
    if (name == "checkpoint_skipped")
      std::fprintf(stderr, "skipped %s: %s\n", e.value("path", "").c_str(), e.value("reason", "").c_str());
    if (name == "mass_split_rejected" || name == "mass_split_not_stored")
      std::fprintf(stderr, "%s: %s\n", name == "mass_split_rejected" ? "cache entry refused" : "cache not written",
                   e.value("reason", "").c_str());
  };
  // From here on: a stop asked for during the set-up (a scheduler's signal comes whenever it
  // comes) is kept, and the run stops at its first step with a checkpoint, as it would later.
  install_stop_signals(ranks != nullptr);
  Result<std::unique_ptr<Simulation>> sim = Status::internal("no simulation");
  if (!resume_dir.empty()) {
    sim = Simulation::resume(resume_dir, options);
  } else {
    Result<Scene> scene = scene_from_file(scene_path);
    // A file that only some ranks could read (another machine's view of it) stops them all.
    if (ranks && ranks->all_max(scene ? 0 : 1) > 0 && scene)
      scene = Status::io("another rank could not read " + scene_path);
    if (!scene) return fail(scene.status());
    Status st = root ? write_run_scene(out_dir, *scene) : Status::ok();
    // The ranks step together from here: none starts unless all have their simulation.
    if (ranks && ranks->all_max(st ? 0 : 1) > 0 && st) st = Status::io("rank 0 could not write the run's scene");
    if (!st) return fail(st);
    sim = Simulation::create(*scene, options);
  }
  if (ranks && ranks->all_max(sim ? 0 : 1) > 0 && sim) sim = Status::internal("another rank could not set the run up");
  if (!sim) return fail(sim.status());
  // Every rank resumed the same checkpoint (each reads the folder itself).
  if (ranks) {
    const auto step = static_cast<double>((*sim)->steps());
    if (ranks->all_max(step) != -ranks->all_max(-step))
      return fail(Status::corrupt("the ranks resumed from different checkpoints of " + options.out_dir +
                                  " (is the folder the same file system on every rank?)"));
  }
  out_dir = options.out_dir;
  Status st;
  g_running.store(sim->get());  // sequentially consistent: not reordered past the load below
  if (g_stop_before_run) (*sim)->request_stop();
  st = (*sim)->run();
  g_running = nullptr;
  printer.finish();
  if (!st) return fail(st);
  if (root && progress != "json") std::printf("%s/result.json\n", out_dir.c_str());
  return 0;
}

}  // namespace pdsfem::cli
