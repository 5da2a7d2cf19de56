#!/usr/bin/env bash
# Mutation check, run by hand (never by CI or scripts/test.sh): each mutant is one changed line
# of the engine or service. It is applied to a scratch tree, the tree is rebuilt incrementally,
# the tests that should see the change are run, and the mutant must make at least one of them
# fail ("caught"). The file is restored before the next mutant. Prints a Markdown table (the one
# in README.md "What the tests prove") and exits 1 if any mutant survived.
#
#   tests/mutation_check.sh                 # scratch worktree + build in $SCRATCH (default
#                                           #   /tmp/pdsfem-mutants; the first build is slow)
#   tests/mutation_check.sh TREE BUILD      # an existing clean checkout and its configured build
#
# TREE must be a git checkout with no uncommitted changes to the mutated files: they are restored
# with `git checkout --`.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
if [[ $# -ge 2 ]]; then
  tree=$(cd "$1" && pwd)
  build=$(cd "$2" && pwd)
else
  scratch=${SCRATCH:-/tmp/pdsfem-mutants}
  tree=$scratch/src
  build=$scratch/build
  if [[ ! -d $tree ]]; then
    git -C "$here" worktree add --detach "$tree" HEAD >/dev/null
  fi
  if [[ ! -f $build/CMakeCache.txt ]]; then
    cmake -S "$tree" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPDSFEM_WERROR=ON >/dev/null
  fi
fi
jobs=${JOBS:-2}
log=${LOG:-$build/mutation_check.log}
: >"$log"

# name | file | exact line fragment | its replacement | ctest regex
mutants=(
  "force kernel: stress not symmetrised (vector lanes)|engine/src/physics/elastic_force.cpp|for (int j = 0; j < 3; ++j) sg[3 * i + j] = m.material.mu * (h[3 * i + j] + h[3 * j + i]);|for (int j = 0; j < 3; ++j) sg[3 * i + j] = m.material.mu * (h[3 * i + j] + h[3 * i + j]);|PatchTest|ElasticForces|ElasticWaves"
  "force sweep: thread 1 changes a force by 1 ulp (parallel branch only)|engine/src/physics/elastic_force.cpp|    for (std::int64_t b = 0; b < blocks; ++b) sweep_block(m, begins[b], begins[b + 1], u, f, energy);|    for (std::int64_t b = 0; b < blocks; ++b) { sweep_block(m, begins[b], begins[b + 1], u, f, energy); if (omp_get_thread_num() == 1 && begins[b] < begins[b + 1]) f[3 * m.tets[begins[b]][0]] *= 1 + 2.3e-16; }|SplitTheWork|ElasticForces"
  "release formula: e:C:e/(2V) term dropped|engine/src/physics/griffith.cpp|  BoundaryRelease r{wss - ece / (2 * m.grad[t].volume), ws, sss,|  BoundaryRelease r{wss + 0 * ece, ws, sss,|GriffithPlate"
  "release formula: e:C:e/(4V) instead of /(2V)|engine/src/physics/griffith.cpp|  BoundaryRelease r{wss - ece / (2 * m.grad[t].volume), ws, sss,|  BoundaryRelease r{wss - ece / (4 * m.grad[t].volume), ws, sss,|Griffith"
  "mixed-mode rule: the larger of the two terms instead of their sum|engine/src/physics/fracture.cpp|      ratio = mode_one / needed + (r.released - mode_one) / (settings_.shear_fracture_energy * area);|      ratio = std::max(mode_one / needed, r.released / (settings_.shear_fracture_energy * area));|MixedMode"
  "release bound: the tets' energies halved (skips boundaries that pass)|engine/src/physics/griffith.cpp|  return energy * (1 + 1e-12) + 1e-13 * magnitude;|  return 0.5 * energy + 1e-13 * magnitude;|StressCache|ReleaseBound"
  "contact exchange: sphere gets 0.9 of the momentum|engine/src/physics/sphere_contact.cpp|    s.velocity[i] -= J[i] / big_m;|    s.velocity[i] -= 0.9 * J[i] / big_m;|HertzImpact"
  "integrator: Forest-Ruth middle drift 1 - 2.1 theta|engine/src/integrate/scheme.cpp|                         {true, 1 - 2 * theta},|                         {true, 1 - 2.1 * theta},|SchemeOrder"
  "block schedule: level-l blocks half as wide as their tets need|engine/src/model/block_schedule.cpp|    block[t] = tets[t][0] >> (block_shift + level[t]);|    block[t] = tets[t][0] >> (block_shift + level[t] - 1);|BlockSchedule|SplitTheWork"
  "daemon: a retried attempt never resumes|service/src/executors/job_runner.cpp|      if (f != folder.string() && fs::is_directory(f) && copy_tree(f, folder)) {|      if (false && f != folder.string() && fs::is_directory(f) && copy_tree(f, folder)) {|service.daemon_e2e"
  "dt bound: balancing moves mass away from the stiff tets|engine/src/integrate/mass_split_bound.cpp|      for (int a = 0; a < 4; ++a) weight[4 * t + a] = w[4 * t + a] * lambda[t];|      for (int a = 0; a < 4; ++a) weight[4 * t + a] = w[4 * t + a] / lambda[t];|MassSplitBound"
  "dt bound: a broken tet's closure springs left out|engine/src/integrate/mass_split_bound.cpp|      if (!(*broken)[edge]) continue;|      continue;|MassSplitBound"
  "dt: the check after breaks never fires|engine/src/simulation/simulation.cpp|  if (worst > limit && failure) {|  if (false && worst > limit && failure) {|PassTheLimit"
  "damping: a kick's share of the damping's work left unbooked|engine/src/integrate/stepper.cpp|        work[i] += 0.5 * c * fd[i] * (before + v[i]);|        work[i] += 0 * c * fd[i] * (before + v[i]);|DampingTheMeshs"
  "damping: dt left at the undamped limit|engine/src/simulation/simulation.cpp|      s.dt = s.scene.time.safety * stable_step(omega2, 0, s.damping_beta);|      s.dt = s.scene.time.safety * stable_step(omega2, 0, 0);|DampingShortens"
  "damping: a resume zeroes the damping force of the last sweep|engine/src/io/checkpoint.cpp|    s.damping_force = read_dataset<double>(h, \"/state\", \"damping_force\", mesh.nodes, 3);|    s.damping_force.assign(3 * mesh.nodes, 0.0);|ADampedRun"
  "slurm: a job cancelled with scancel read as lost (requeued and run again)|service/src/executors/slurm_state.cpp|    o.end = RunEndKind::kCanceled;|    o.end = RunEndKind::kLost;|SlurmState"
  "slurm: a restarted daemon adopts nothing (its jobs are requeued and run twice)|service/src/executors/job_runner.cpp|    adopted = store_.adopt_stale(config_.owner, config_.lease_seconds, executor_.name());|    adopted = std::vector<AdoptedAttempt>{};|service.slurm_executor"
  "criterion: the tension test applied under the opening test too|engine/src/physics/fracture.cpp|  if (settings_.compression_test == CompressionTest::kNormalStress && boundary_tension(m_, edge, stresses_) <= 0)|  if (boundary_tension(m_, edge, stresses_) <= 0)|EveryCriterion"
  "dt bound: the search's last pass takes the last tet that reaches the largest value|engine/src/integrate/mass_split_bound.cpp|    if (exact[i] > out.lambda) out.lambda = exact[i], out.tet = tet_at(i);|    if (exact[i] >= out.lambda) out.lambda = exact[i], out.tet = tet_at(i);|MassSplitBound"
  "dt bound: the certificate proves every tet below|engine/src/integrate/mass_split_bound.cpp|  return llt.info() == Eigen::Success && (llt.matrixLLT().diagonal().array() > 0).all();|  return true;|MassSplitBound"
  "damping: a break's changed tets keep their old K in the kept forces|engine/src/simulation/simulation.cpp|      for (int i = 0; i < 3; ++i) before[3 * tet[a] + i] += f_new[3 * a + i] - f_old[3 * a + i];|      for (int i = 0; i < 3; ++i) before[3 * tet[a] + i] += 0 * (f_new[3 * a + i] - f_old[3 * a + i]);|DampingForce"
  "damping: a tet two breaks changed is corrected from its last entry|engine/src/simulation/simulation.cpp|  std::sort(change_order.begin(), change_order.end());|  std::sort(change_order.begin(), change_order.end(), std::greater<>());|DampingForce"
  "damping: the ghosts' w not exchanged before the breaks' correction|engine/src/simulation/simulation.cpp|  if (parts) parts->exchange_ghosts(state.v.data());|  if (false) parts->exchange_ghosts(state.v.data());|DampingForce"
  "damping: a resume does not sweep its u for the kept forces|engine/src/simulation/checkpointing.cpp|  if (s.damping_beta > 0) s.sweep_elastic_before();|  if (false) s.sweep_elastic_before();|ADampedRun"
  "interior strength: ignored (one strength everywhere)|engine/src/physics/fracture.cpp|      const double median = stronger_inside && !reaches_free_face(m, static_cast<std::int32_t>(e))|      const double median = false && !reaches_free_face(m, static_cast<std::int32_t>(e))|StrongerInterior|InteriorStrength"
  "interior strength: a boundary with one node on a free face counts as reaching it|engine/src/physics/fracture.cpp|    if (std::abs(a[axis] - m.box[axis]) <= tol && std::abs(b[axis] - m.box[axis]) <= tol) return true;|    if (std::abs(a[axis] - m.box[axis]) <= tol || std::abs(b[axis] - m.box[axis]) <= tol) return true;|StrongerInterior|InteriorStrength"
  "interior strength: the run's fracture stage never gets it|engine/src/simulation/simulation.cpp|  f.interior_strength = scene.glass.interior_strength.value_or(0);|  f.interior_strength = 0 * scene.glass.interior_strength.value_or(0);|StrongerInterior"
  "branching: no break refused|engine/src/physics/fracture.cpp|    if (chosen.ratio < settings_.branch_ratio && branches_in_a_cell(edge, broken)) continue;|    if (false && chosen.ratio < settings_.branch_ratio && branches_in_a_cell(edge, broken)) continue;|BranchingRules"
  "branching: a tet with five broken boundaries counts as shattered|engine/src/physics/fracture.cpp|      if (others == 5) return true;|      if (others >= 4) return true;|BranchingRules"
  "branching: only the first of the edge's two faces in a tet is checked|engine/src/physics/fracture.cpp|      if (c != i && c != j && broken[ids[kEdgeOf[i][c]]] && broken[ids[kEdgeOf[j][c]]]) return true;|      if (c != i && c != j && broken[ids[kEdgeOf[i][c]]] && broken[ids[kEdgeOf[j][c]]]) return true; else if (c != i && c != j) break;|BranchingRules"
  "branching: the branch ratio ignored (refused at any ratio)|engine/src/physics/fracture.cpp|    if (chosen.ratio < settings_.branch_ratio && branches_in_a_cell(edge, broken)) continue;|    if (branches_in_a_cell(edge, broken)) continue;|BranchingRules"
  "branching: the run's fracture stage never gets it|engine/src/simulation/simulation.cpp|  f.branching = scene.fracture.branching;|  f.branching = Branching::kFree;|BranchingRulesHold"
)

replace_line() {  # file fragment replacement: exactly one occurrence, else exit 2
  python3 - "$@" <<'EOF'
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
if text.count(old) != 1:
    sys.exit(f"{path}: the fragment occurs {text.count(old)} times: {old}")
open(path, "w").write(text.replace(old, new))
EOF
}

echo "building the unmutated tree" | tee -a "$log"
cmake --build "$build" -j"$jobs" >>"$log" 2>&1

survived=0
rows=()
for entry in "${mutants[@]}"; do
  IFS='|' read -r name file old new regex_rest <<<"$entry"
  regex=${entry#"$name|$file|$old|$new|"}
  echo "== $name" | tee -a "$log"
  if ! replace_line "$tree/$file" "$old" "$new" 2>>"$log"; then
    rows+=("| $name | \`$file\` | \`$regex\` | not applied (line changed) |")
    survived=1
    continue
  fi
  # A mutant that does not build tells nothing about the tests: it counts as not caught.
  if ! cmake --build "$build" -j"$jobs" >>"$log" 2>&1; then
    verdict="NOT RUN (does not build)"
    survived=1
  else
    failed=$(cd "$build" && ctest -R "$regex" 2>&1 | tee -a "$log" | grep -c '\*\*\*Failed\|\*\*\*Timeout\|\*\*\*Exception\|Not Run' || true)
    if [[ $failed -eq 0 ]]; then
      verdict=SURVIVED
      survived=1
    else
      verdict="caught ($failed failed)"
    fi
  fi
  git -C "$tree" checkout -- "$file"
  rows+=("| $name | \`$file\` | \`$regex\` | $verdict |")
done
cmake --build "$build" -j"$jobs" >>"$log" 2>&1

echo
echo "| mutant | file | tests run (ctest -R) | result |"
echo "|---|---|---|---|"
printf '%s\n' "${rows[@]}"
echo
echo "log: $log"
exit $survived
