// A test fixture that imitates the `pdsfem run` contract for executor and daemon tests while the
// real engine cannot run in a test's time budget: `fake_engine run SCENE --out DIR ...` and
// `fake_engine run --resume DIR ...`, JSON progress lines on stdout, a checkpoint file every two
// steps, DIR/result.json at the end, exit 3 after a checkpoint on SIGTERM, exit 2 on a resume
// without a checkpoint. Its behaviour comes from the scene's name: "fail" exits 1, "slow" takes
// 0.5 s a step instead of 0.05 s, "stall" never gets past its first checkpoint (step 1, at once)
// and waits for SIGTERM, as a run whose set-up outlasts its time limit does. "held" stops after step 3 (its
// progress 0.3 reported, its checkpoint of step 2 written) until the test releases it, so that a test acts on a run
// that is surely mid-way however slow the machine: the release is a file DATA/release, three levels above the
// attempt folder DATA/jobs/KEY/attempt-N; a SIGTERM while held checkpoints and exits 3; unreleased after 120 s it
// exits 4. With --defer-pictures the result's pictures are "pending"; `fake_engine render DIR` then "draws" them
// (0.2 s; a scene named "slowrender" waits for the release first, and a SIGTERM meanwhile stops it with nothing
// drawn), records the draw in DIR/renders (one line a draw, so tests can prove none is
// drawn twice) and in DIR/render-times (when, against the runs' DIR/run-times), rewrites DIR/result.json and prints the
// outcome as one JSON line. It holds an exclusive lock on the job folder (DIR/..) while it runs and exits 99 if another
// run of the same job holds it, so tests can prove no job runs twice at once.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

namespace {

namespace fs = std::filesystem;
volatile std::sig_atomic_t g_stop = 0;

void on_term(int) { g_stop = 1; }

int newest_checkpoint(const fs::path& dir) {
  int best = -1;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string name = e.path().filename().string();
    if (name.rfind("checkpoint-", 0) == 0) best = std::max(best, std::stoi(name.substr(11)));
  }
  return best;
}

void write_checkpoint(const fs::path& dir, int step) {
  std::ofstream(dir / ("checkpoint-" + std::to_string(step))) << step << "\n";
  std::printf("{\"event\":\"checkpoint\",\"step\":%d,\"path\":\"%s\"}\n", step,
              (dir / ("checkpoint-" + std::to_string(step))).c_str());
  std::fflush(stdout);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Waits until the test creates DATA/release (DIR is DATA/jobs/KEY/attempt-N) or a SIGTERM comes: true
// when released, false on SIGTERM. A release that never comes is the test's bug: exit 4 after 120 s.
bool wait_for_release(const fs::path& dir) {
  const fs::path release = dir.parent_path().parent_path().parent_path() / "release";
  const double give_up = wall_seconds() + 120;
  while (!fs::exists(release)) {
    if (g_stop) return false;
    if (wall_seconds() > give_up) {
      std::fprintf(stderr, "fake_engine: held for 120 s and never released (%s)\n", release.c_str());
      std::exit(4);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

int render(const fs::path& dir) {
  std::ifstream in(dir / "result.json");
  nlohmann::json result = nlohmann::json::parse(in, nullptr, false);
  if (!result.is_object()) {
    std::fprintf(stderr, "fake_engine: no result.json in %s\n", dir.c_str());
    return 2;
  }
  if (result["pictures"].value("status", "") == "pending") {
    const double t0 = wall_seconds();
    // A scene named "slowrender" draws once released, and a SIGTERM meanwhile stops it with nothing drawn.
    const bool slow = result["scene"].value("name", "").find("slowrender") != std::string::npos;
    if (slow && !wait_for_release(dir)) return 3;
    for (int i = 0; i < 4; ++i) {
      if (g_stop) return 3;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::ofstream(dir / "renders", std::ios::app) << ::getpid() << "\n";
    std::ofstream(dir / "render-times", std::ios::app)
        << std::to_string(t0) << " " << std::to_string(wall_seconds()) << "\n";
    result["pictures"] = {
        {"status", "written"}, {"reason", ""}, {"files", {"pictures/fake.png"}}, {"script", "fake"}, {"seconds", 0.2}};
    std::ofstream(dir / "result.json") << result.dump(2) << "\n";
  }
  std::printf("%s\n", result["pictures"].dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);
  if (argc == 3 && std::string(argv[1]) == "render") return render(argv[2]);
  std::string scene_path, out, resume;
  bool defer_pictures = false;
  for (int i = 2; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      out = argv[++i];
    else if (a == "--resume" && i + 1 < argc)
      resume = argv[++i];
    else if ((a == "--threads" || a == "--progress" || a == "--cache") && i + 1 < argc)
      ++i;
    else if (a == "--defer-pictures")
      defer_pictures = true;
    else
      scene_path = a;
  }
  fs::path dir = resume.empty() ? fs::path(out) : fs::path(resume);
  if (!resume.empty()) scene_path = (dir / "scene.json").string();
  std::ifstream in(scene_path);
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json scene = nlohmann::json::parse(text.str(), nullptr, false);
  if (!scene.is_object()) {
    std::fprintf(stderr, "fake_engine: cannot read scene %s\n", scene_path.c_str());
    return 2;
  }
  int lock = ::open((dir.parent_path() / "run.lock").c_str(), O_RDWR | O_CREAT, 0644);
  if (::flock(lock, LOCK_EX | LOCK_NB) != 0) {
    std::ofstream(dir.parent_path() / "overlap", std::ios::app) << ::getpid() << "\n";
    return 99;
  }
  int start = 0;
  if (!resume.empty()) {
    start = newest_checkpoint(dir);
    if (start < 0) {
      std::fprintf(stderr, "fake_engine: no checkpoint in %s\n", dir.c_str());
      return 2;
    }
  }
  std::string name = scene.value("name", "");
  if (name.find("fail") != std::string::npos) {
    std::fprintf(stderr, "fake_engine: failing as asked by the scene name\n");
    return 1;
  }
  if (name.find("stall") != std::string::npos) {
    if (start < 1) write_checkpoint(dir, start = 1);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    write_checkpoint(dir, start);
    return 3;
  }
  const double run_started = wall_seconds();
  const int steps = 10;
  auto pause = std::chrono::milliseconds(name.find("slow") != std::string::npos ? 500 : 50);
  const bool held = name.find("held") != std::string::npos;
  for (int step = start; step < steps; ++step) {
    if (held && step == 3 && !wait_for_release(dir)) {
      write_checkpoint(dir, step);
      return 3;
    }
    if (g_stop) {
      write_checkpoint(dir, step);
      return 3;
    }
    std::this_thread::sleep_for(pause);
    if ((step + 1) % 2 == 0) write_checkpoint(dir, step + 1);
    std::printf(
        "{\"event\":\"progress\",\"fraction\":%g,\"step\":%d,\"simulated_time\":%g,\"end_time\":1e-8,"
        "\"steps_per_second\":20,\"eta_seconds\":%g}\n",
        (step + 1) / double(steps), step + 1, (step + 1) * 1e-9, (steps - step - 1) * 0.05);
    std::fflush(stdout);
  }
  double v = scene["impactor"].value("velocity", 0.0);
  nlohmann::json result = {{"scene", scene},
                           {"engine_version", "fake"},
                           {"steps", steps},
                           {"peak_force", v * 0.01},
                           {"state_hash", std::to_string(std::hash<std::string>{}(text.str()))},
                           {"resumed_from", start},
                           {"morphology", {{"class", "fake"}}},
                           {"wall_time", 0.5}};
  const bool pictures = !scene.contains("output") || scene["output"].value("pictures", true);
  result["pictures"] = {
      {"status", pictures && defer_pictures ? "pending" : "skipped"},
      {"reason", pictures ? (defer_pictures ? "to be drawn after the run" : "not drawn by fake_engine")
                          : "scene output.pictures is false"},
      {"files", nlohmann::json::array()},
      {"script", ""},
      {"seconds", 0}};
  std::ofstream(dir / "run-times", std::ios::app)
      << std::to_string(run_started) << " " << std::to_string(wall_seconds()) << "\n";
  std::ofstream(dir / "result.json") << result.dump(2) << "\n";
  std::printf("{\"event\":\"done\",\"stop_reason\":\"end_time\"}\n");
  return 0;
}
