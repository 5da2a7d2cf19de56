// Checkpoints of a running simulation and resuming from them. A checkpoint is the State plus the
// gradients that breaks changed (io/checkpoint.h); resuming rebuilds the mesh and model from the
// stored scene, proves the mesh is the same one (content CRCs) and the time step the same bits,
// then puts the state and the patched gradients back. Writing reads the state only, so a run that
// checkpoints ends with the same bits as one that does not.
#include <algorithm>
#include <filesystem>
#include <utility>

#include "io/atomic_file.h"
#include "io/checkpoint.h"
#include "io/damping_words.h"
#include "pdsfem/version.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {
namespace {

using Clock = std::chrono::steady_clock;

// The timed stages, by the names a checkpoint stores them under (and result.json reports them by).
constexpr std::pair<const char*, double StageSeconds::*> kStages[] = {
    {"forces", &StageSeconds::forces},     {"integrate", &StageSeconds::integrate}, {"contact", &StageSeconds::contact},
    {"fracture", &StageSeconds::fracture}, {"observe", &StageSeconds::observe},     {"output", &StageSeconds::output}};

io::WallAccounts wall_accounts(const Simulation::Impl& s) {
  io::WallAccounts w{s.run_seconds, {}};
  for (const auto& [name, member] : kStages) w.stage_seconds.emplace_back(name, s.seconds.*member);
  return w;
}

// Every stage by its name, each once; anything else is not what this engine wrote.
Status check_stage_names(const io::WallAccounts& w, const std::string& path) {
  std::vector<std::string> expected, found;
  for (const auto& [name, member] : kStages) expected.emplace_back(name);
  for (const auto& [name, seconds] : w.stage_seconds) found.push_back(name);
  std::sort(expected.begin(), expected.end());
  std::sort(found.begin(), found.end());
  if (expected == found) return Status::ok();
  std::string list;
  for (const std::string& n : found) list += (list.empty() ? "" : ", ") + n;
  return Status::corrupt(path + ": /wall/stage_seconds holds the stages {" + list + "}, not this engine's six");
}

void restore_wall(Simulation::Impl& s, const io::WallAccounts& w) {
  s.run_seconds = w.run_seconds;
  for (const auto& [name, seconds] : w.stage_seconds)
    for (const auto& [known, member] : kStages)
      if (name == known) s.seconds.*member = seconds;
}

io::MeshDigest digest(Simulation::Impl& s) {
  if (!s.mesh_crc) s.mesh_crc = io::mesh_digest(s.mesh, static_cast<std::int64_t>(s.model.edges.size())).crc32;
  return {s.mesh.node_count(), s.mesh.tet_count(), static_cast<std::int64_t>(s.model.edges.size()), *s.mesh_crc};
}

void emit(const SimulationOptions& o, const nlohmann::json& e) {
  if (o.on_event) o.on_event(e);
}

// The rebuilt simulation must be the one the checkpoint was taken of.
Status check_same_run(Simulation::Impl& s, const io::CheckpointMeta& c, const std::string& path) {
  if (c.engine_version != engine_version())
    return Status(ErrorCode::kUnsupported, path + " was written by engine " + c.engine_version + ", this is engine " +
                                               engine_version() + ": a resumed run would not be bit-identical");
  if (!(digest(s) == c.mesh))
    return Status(ErrorCode::kUnsupported, path + ": the mesh rebuilt from its scene differs from the checkpoint's (" +
                                               std::to_string(s.mesh.node_count()) + " nodes now, " +
                                               std::to_string(c.mesh.nodes) + " then, or different coordinates)");
  if (s.dt != c.dt)
    return Status(ErrorCode::kUnsupported, path + ": the rederived time step differs from the checkpoint's");
  return check_stage_names(c.wall, path);
}

// Fracture::restore rebuilds what derives from the broken set (gradients, front, collision list);
// the stored gradients then overwrite the rebuilt ones, so model.grad has the run's exact bits even
// if rebuilding them in another order rounded differently.
void restore(Simulation::Impl& s, io::Checkpoint&& c) {
  if (s.fracture) s.fracture->restore(c.state.broken, c.state.break_step, c.state.break_edge);
  const io::GradPatch& g = c.meta.grad;
  for (std::size_t i = 0; i < g.tets.size(); ++i) s.model.grad[g.tets[i]] = g.grad[i];
  s.state = std::move(c.state);
  restore_wall(s, c.meta.wall);
  // Not stored: it follows from u and the sphere (a run resumed at its last step samples it).
  s.contact_stored = s.contact->potential(s.state.u.data(), s.sphere());
  // Nor this: the last sweep's elastic forces, the same bits swept again from the same u and
  // gradients (u is whole on every rank here).
  if (s.damping_beta > 0) s.sweep_elastic_before();
}

std::string no_checkpoint_message(const std::string& dir) {
  const bool has_scene = std::filesystem::exists(dir + "/scene.json");
  return dir + " holds no checkpoint (ckpt-<step>.h5)" +
         (has_scene ? "; its run never reached one: start it afresh with pdsfem run " + dir + "/scene.json --out " + dir
                    : "");
}

}  // namespace

bool Simulation::Impl::checkpoint_due(double wall_seconds_since_last) const {
  if (options.out_dir.empty()) return false;
  const double interval = scene.output.checkpoint_interval;
  if (interval > 0 && wall_seconds_since_last >= interval) return true;
  return options.checkpoint_every_steps > 0 && state.step % options.checkpoint_every_steps == 0;
}

Status Simulation::Impl::checkpoint() {
  if (state.step == last_checkpoint_step) return Status::ok();
  const auto t0 = Clock::now();
  io::CheckpointMeta c;
  c.engine_version = engine_version();
  c.scene_json = canonical_scene_text(scene);
  c.dt = dt;
  c.mesh = digest(*this);
  c.grad = io::grad_patch(model, state.broken);
  c.wall = wall_accounts(*this);
  const std::string path = options.out_dir + "/" + io::checkpoint_file_name(state.step);
  // A decomposed run's checkpoint is the whole run's, written by rank 0 (the same file as an
  // undivided run's, so a resume may take any number of ranks).
  gather_state();
  Status st = Status::ok();
  if (writes_files()) {
    st = io::make_directories(options.out_dir);
    if (st) st = io::write_checkpoint_file(path, c, state);
  }
  if (any_rank(!st) && st) st = Status::io("rank 0 could not write " + path);
  if (!st) {
    return Status(st.code(), st.message() + (last_checkpoint_path.empty()
                                                 ? std::string("; no earlier checkpoint of this run")
                                                 : "; the newest good checkpoint is still " + last_checkpoint_path));
  }
  last_checkpoint_step = state.step;
  last_checkpoint_path = path;
  if (writes_files()) st = io::prune_checkpoints(options.out_dir, scene.output.keep_checkpoints);
  // The ranks go on, or stop, together.
  if (any_rank(!st) && st) st = Status::io("rank 0 could not prune the checkpoints of " + options.out_dir);
  seconds.output += std::chrono::duration<double>(Clock::now() - t0).count();
  if (writes_files()) emit(options, {{"event", "checkpoint"}, {"step", state.step}, {"path", path}});
  return st;
}

Status Simulation::write_checkpoint(const std::string& dir) {
  Impl& s = *impl_;
  const std::string saved = s.options.out_dir;
  s.options.out_dir = dir;
  if (dir != saved) s.last_checkpoint_step = -1;
  Status st = s.checkpoint();
  s.options.out_dir = saved;
  return st;
}

Result<std::unique_ptr<Simulation>> Simulation::resume(const std::string& dir, const SimulationOptions& options) {
  if (!std::filesystem::is_directory(dir)) return Status::invalid("--resume", "no run folder " + dir);
  io::CheckpointListing listing = io::list_checkpoints(dir);
  for (const std::string& p : listing.partial)
    emit(options, {{"event", "checkpoint_skipped"}, {"path", p}, {"reason", "partial write (never completed)"}});
  if (listing.files.empty()) return Status::invalid("--resume", no_checkpoint_message(dir));
  std::string reasons;
  for (const auto& [step, path] : listing.files) {
    Result<io::Checkpoint> c = io::read_checkpoint_file(path);
    Result<Scene> scene = c ? scene_from_text(c->meta.scene_json) : Result<Scene>(c.status());
    if (!scene) {
      const std::string why = scene.status().to_string();
      emit(options, {{"event", "checkpoint_skipped"}, {"path", path}, {"reason", why}});
      reasons += "\n  " + path + ": " + why;
      continue;
    }
    SimulationOptions o = options;
    o.out_dir = dir;
    auto sim = create(*scene, o);
    if (!sim) return sim.status();
    Impl& s = *(*sim)->impl_;
    Status same = check_same_run(s, c->meta, path);
    if (!same) return same;
    if ((s.damping_beta > 0) != !c->state.damping_work.empty())
      return Status::corrupt(
          path + (s.damping_beta > 0
                      ? ": its run is damped (" + damping_words(s.scene) + ") but it holds no /state/damping_work"
                      : ": it holds /state/damping_work but its run is undamped (" + damping_words(s.scene) + ")"));
    restore(s, std::move(c).value());
    s.last_checkpoint_step = step;
    s.last_checkpoint_path = path;
    emit(options, {{"event", "resumed"}, {"step", step}, {"path", path}});
    return sim;
  }
  return Status::corrupt("no usable checkpoint in " + dir + " (all " + std::to_string(listing.files.size()) +
                         " failed verification; not restarting from zero):" + reasons);
}

}  // namespace pdsfem
