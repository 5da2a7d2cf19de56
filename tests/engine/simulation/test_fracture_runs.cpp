// Whole runs with fracture: an impact that cracks the glass closes its energy ledger, its crack
// front never outruns the Rayleigh wave, and it gives the same bits on 1 and 2 threads.
//
// Most of these runs use the energy condition alone on the whole release (no tensile strength,
// the opening test): it breaks thousands of boundaries in 20 ns on this small mesh, enough for
// each check to see what it checks. The default criterion breaks a few hundred here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>

#include "engine/cell_splits.h"
#include "engine/simulation/cracking_scene.h"
#include "engine/simulation/run_scene.h"
#include "model/material.h"
#include "model/model.h"
#include "pdsfem/simulation.h"
#include "physics/elastic_force.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {
namespace {

using testing::cracking_scene;

// The energy condition alone on the whole release (the study's criterion, engine 0.2's breaks).
Scene energy_only(Scene s) {
  s.glass.tensile_strength = 0;
  s.fracture.release = ReleaseMode::kTotal;
  s.fracture.compression_test = CompressionTest::kOpening;
  return s;
}

nlohmann::json run(const Scene& scene, int threads = 0) { return testing::run_scene(scene, threads); }

TEST(RayleighSpeed, TableOneGlassGivesTheKnownRatio) {
  // Viktorov's approximation x = (0.87 + 1.12 nu) / (1 + nu) is within 0.5% for 0 < nu < 0.5.
  const GlassParams glass = Scene{}.glass;
  const double c_s = model::material_of(glass).s_wave_speed(), nu = glass.poisson_ratio;
  const double c_r = rayleigh_speed(glass);
  std::printf("c_R = %.1f m/s (c_S = %.1f m/s)\n", c_r, c_s);
  EXPECT_NEAR(c_r / c_s, (0.87 + 1.12 * nu) / (1 + nu), 0.005);
  EXPECT_NEAR(c_r, 3135, 1);
}

void print_summary(const nlohmann::json& r) {
  const auto& e = r["energy"];
  std::printf("nodes %lld steps %lld broken %lld crack_area %.3e m^2 wall %.1f s\n", r["nodes"].get<long long>(),
              r["steps"].get<long long>(), r["broken_facets"].get<long long>(), r["crack_area"].get<double>(),
              r["wall_time"].get<double>());
  std::printf(
      "energy: initial %.4e kinetic %.4e strain %.4e fracture %.4e contact_loss %.4e break_loss %.4e error %.2e\n",
      e["initial"].get<double>(), e["kinetic"].get<double>(), e["strain"].get<double>(), e["fracture"].get<double>(),
      e["contact_loss"].get<double>(), e["break_loss"].get<double>(), e["relative_error"].get<double>());
  const auto& s = r["stage_seconds"];
  std::printf("stages: forces %.2f integrate %.2f contact %.2f fracture %.2f observe %.2f s\n",
              s["forces"].get<double>(), s["integrate"].get<double>(), s["contact"].get<double>(),
              s["fracture"].get<double>(), s["observe"].get<double>());
  std::printf("crack front: max distance %.2f um, max speed %.0f m/s over %.1f ns\n",
              r["crack_front"]["max_distance"].get<double>() * 1e6, r["crack_front"]["max_speed"].get<double>(),
              r["crack_front"]["speed_window"].get<double>() * 1e9);
}

// The ledger of `scene` run at half the default step closes within 1%, and `default_error` (the
// same scene at the default step) is at least 2.5 times its error: the scheme's O(dt^2), not a
// missing term.
void expect_second_order_ledger(Scene scene, double default_error) {
  scene.time.safety = 0.5 * scene.time.safety;
  const nlohmann::json half = testing::run_scene(scene, 0);
  const double half_error = half["energy"]["relative_error"].get<double>();
  std::printf("ledger error %.3e at the default dt, %.3e at half of it (ratio %.2f)\n", default_error, half_error,
              default_error / half_error);
  EXPECT_LT(half_error, 0.01);
  EXPECT_GT(default_error, 2.5 * half_error);
}

// The ledger: kinetic (glass, sphere) + strain + fracture (G_c A) + contact losses + break loss
// (the frozen-displacement release beyond G_c A, booked at each break) + damping loss (what
// time.damping took; "auto" damps this cracking run at 0.1) against the sphere's
// initial kinetic energy. The ledger must close whichever boundaries may break, up to the time
// scheme's own error, which is second order in dt: at half the default step it closes within 1%,
// and halving the step cuts it at least 2.5 times (a term missing from the account would not
// shrink with dt). At the default step (0.9 of the mass-split bound's limit, engine 0.5) it was
// 1.1% on this impact, 0.42% under engine 0.4's smaller step (README, "accuracy of the step"); under
// engine 0.8's default damping of cracking runs (its own damped step) it is 0.66%, 0.11% at half. The energy
// condition alone breaks enough in 20 ns for the fracture account to exceed the 1% tolerance (the
// default criterion books 0.04% there, too little for the check to see a missing term).
TEST(FractureRuns, EnergyLedgerClosesToTheSchemesOrderInAnImpactThatFractures) {
  const Scene scene = energy_only(cracking_scene());
  sim::State state;
  nlohmann::json r = testing::run_scene(scene, 0, &state);
  print_summary(r);
  const auto& e = r["energy"];
  EXPECT_GT(r["broken_facets"].get<long long>(), 1000);
  EXPECT_GT(e["fracture"].get<double>(), 0.01 * e["initial"].get<double>());
  // The fracture account is G_c times the area of the boundaries the final state has broken,
  // summed here from the model's areas, not from the run's own counter.
  Result<Mesh> mesh = build_mesh(scene);
  ASSERT_TRUE(mesh.is_ok());
  const model::Model m = model::build_model(scene, *mesh);
  double area = 0;
  std::int64_t count = 0;
  for (std::size_t k = 0; k < state.broken.size(); ++k)
    if (state.broken[k]) area += m.edge_area[k], ++count;
  EXPECT_EQ(count, r["broken_facets"].get<std::int64_t>());
  EXPECT_NEAR(r["crack_area"].get<double>(), area, 1e-12 * area);
  EXPECT_NEAR(e["fracture"].get<double>(), scene.glass.fracture_energy * area, 1e-12 * e["fracture"].get<double>());
  expect_second_order_ledger(scene, e["relative_error"].get<double>());
  std::printf("break loss %.1f%% of the initial energy\n",
              100 * e["break_loss"].get<double>() / e["initial"].get<double>());
}

// Both treatments of closed faces keep the ledger closed (as above) while thousands of boundaries
// break: "carry" (the default) books the faces' springs as strain energy and exchanges no
// momentum, "collide" (the study's) books its exchanges as contact loss.
TEST(FractureRuns, EnergyLedgerClosesWhetherClosedFacesCarryOrCollide) {
  for (ClosedFaces faces : {ClosedFaces::kCarry, ClosedFaces::kCollide}) {
    Scene scene = energy_only(cracking_scene());
    scene.fracture.closed_faces = faces;
    nlohmann::json r = run(scene);
    std::printf("closed faces %s: ", closed_faces_name(faces));
    print_summary(r);
    EXPECT_GT(r["broken_facets"].get<long long>(), 1000);
    if (faces == ClosedFaces::kCarry) {
      // The sphere's frictionless e = 1 exchange loses only rounding, and no face collides.
      EXPECT_LT(std::abs(r["energy"]["contact_loss"].get<double>()), 1e-12 * r["energy"]["initial"].get<double>());
    }
    expect_second_order_ledger(scene, r["energy"]["relative_error"].get<double>());
  }
}

// The speed limit, checked break by break from the log, independently of the engine's front:
// each break that some earlier break could have reached (shares a tet with it, or, with
// front_reach "nodes", lies in a tet round either of its particles) broke no sooner than a crack
// running at `speed` from one of them could have got there (midpoint distance / (speed dt),
// rounded up, at least one step); every other break started a crack, inside the nucleation radius.
struct FrontCausality {
  std::int64_t grown = 0, started = 0;
  std::int64_t too_soon = 0;         // grown breaks that beat every crack from an earlier break
  std::int64_t started_outside = 0;  // started cracks beyond the nucleation radius
  double longest_link = 0;           // m: largest midpoint distance from a break to the one that let it grow
  // The largest single step of the farthest break's distance from the impact point, and how many
  // steps that break had been ready for when it broke.
  double largest_jump = 0;
  std::int64_t largest_jump_waited = 0;
};

FrontCausality front_causality(const Scene& scene, const sim::State& state, double dt, double speed) {
  Result<Mesh> mesh = build_mesh(scene);
  EXPECT_TRUE(mesh.is_ok());
  const model::Model m = model::build_model(scene, *mesh);
  const auto mid = [&](std::int32_t e, int i) {
    return 0.5 * (m.position[3 * m.edges[e][0] + i] + m.position[3 * m.edges[e][1] + i]);
  };
  const auto distance = [&](std::int32_t a, std::int32_t b) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (mid(a, i) - mid(b, i)) * (mid(a, i) - mid(b, i));
    return std::sqrt(d2);
  };
  std::vector<std::vector<std::int64_t>> node_tets(m.nodes);
  for (std::size_t t = 0; t < m.tets.size(); ++t)
    for (std::int32_t n : m.tets[t]) node_tets[n].push_back(static_cast<std::int64_t>(t));
  const auto reach = [&](std::int32_t e) {
    std::vector<std::int32_t> out;
    std::vector<std::int64_t> tets;
    if (scene.fracture.front_reach == FrontReach::kNodes) {
      for (std::int32_t n : m.edges[e]) tets.insert(tets.end(), node_tets[n].begin(), node_tets[n].end());
    } else {
      for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k)
        tets.push_back(m.edge_facets[k] / 6);
    }
    for (std::int64_t t : tets)
      for (int k = 0; k < 6; ++k) out.push_back(m.tet_edge[6 * t + k]);
    return out;
  };
  const double R = scene.fracture.nucleation_radius.value_or(scene.mesh.fine_radius);
  const auto origin = impact_geometry(scene).impact_point;
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  std::vector<std::int64_t> ready(m.edges.size(), kNone);  // from the breaks of earlier steps
  std::vector<std::int32_t> parent(m.edges.size(), -1);
  FrontCausality c;
  double farthest = 0;
  const std::size_t n = state.break_edge.size();
  for (std::size_t i = 0; i < n;) {
    std::size_t end = i;  // the breaks of one step
    while (end < n && state.break_step[end] == state.break_step[i]) ++end;
    for (std::size_t k = i; k < end; ++k) {
      const std::int32_t e = state.break_edge[k];
      double d2 = 0;
      for (int j = 0; j < 3; ++j) d2 += (mid(e, j) - origin[j]) * (mid(e, j) - origin[j]);
      if (std::sqrt(d2) - farthest > c.largest_jump) {
        c.largest_jump = std::sqrt(d2) - farthest;
        c.largest_jump_waited = ready[e] == kNone ? -1 : state.break_step[k] - ready[e];
      }
      farthest = std::max(farthest, std::sqrt(d2));
      if (ready[e] == kNone) {
        ++c.started;
        c.started_outside += d2 > R * R ? 1 : 0;  // the engine's own test of the radius
      } else {
        ++c.grown;
        c.too_soon += state.break_step[k] < ready[e] ? 1 : 0;
        c.longest_link = std::max(c.longest_link, distance(e, parent[e]));
      }
    }
    for (std::size_t k = i; k < end; ++k) {
      const std::int32_t p = state.break_edge[k];
      for (std::int32_t e : reach(p)) {
        const std::int64_t at =
            state.break_step[k] +
            std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(distance(p, e) / (speed * dt))));
        if (at < ready[e]) ready[e] = at, parent[e] = p;
      }
    }
    i = end;
  }
  std::printf(
      "causality at %.0f m/s: %lld grown (%lld too soon), %lld started (%lld outside %.1f um), longest link %.2f um, "
      "largest jump of the farthest break %.2f um after %lld ready steps\n",
      speed, static_cast<long long>(c.grown), static_cast<long long>(c.too_soon), static_cast<long long>(c.started),
      static_cast<long long>(c.started_outside), R * 1e6, c.longest_link * 1e6, c.largest_jump * 1e6,
      static_cast<long long>(c.largest_jump_waited));
  return c;
}

// The crack front with cracks allowed to start only within 3 um of the impact point, so that
// everything beyond is growth. With fracture.max_crack_speed at its default (the Rayleigh speed)
// every break obeys the limit, checked break by break from the log, for either front reach;
// without the limit the same runs' breaks beat it by the thousand.
//   The farthest-break measure (result crack_front.max_speed, over 2 ns windows) is reported, not
// asserted: it is not the limit. A boundary that has been ready for many steps and breaks late
// moves the farthest distance by its whole link at once (up to a few um here), so the measure can
// exceed c_R while every break obeys it: here the one-tet front reaches 2,726 m/s and the two-cell
// front 2,870 m/s under engine 0.8's default damping (undamped 3,187 and 2,916 m/s; 2,898 and
// 3,366 m/s with engine 0.3's step order; docs/fracture.md section 11).
TEST(FractureRuns, CrackFrontNeverRunsFasterThanTheRayleighWave) {
  Scene s = energy_only(cracking_scene());
  s.fracture.nucleation_radius = 3e-6;
  const double c_r = rayleigh_speed(s.glass);
  for (FrontReach reach : {FrontReach::kEdge, FrontReach::kNodes}) {
    s.fracture.front_reach = reach;
    s.fracture.max_crack_speed.reset();
    sim::State state;
    nlohmann::json r = testing::run_scene(s, 0, &state);
    print_summary(r);
    const double dt = r["dt"].get<double>();
    const FrontCausality c = front_causality(s, state, dt, c_r);
    EXPECT_GT(r["broken_facets"].get<long long>(), 100);
    EXPECT_GT(c.grown, 10 * c.started);
    EXPECT_EQ(c.too_soon, 0);
    EXPECT_EQ(c.started_outside, 0);
    EXPECT_GT(r["crack_front"]["max_distance"].get<double>(), 8e-6);
    s.fracture.max_crack_speed = 0;
    sim::State fast;
    nlohmann::json unlimited = testing::run_scene(s, 0, &fast);
    print_summary(unlimited);
    EXPECT_GT(front_causality(s, fast, dt, c_r).too_soon, 100) << "the check cannot see a break that beats the limit";
  }
}

// With fracture, on a mesh above every serial cut-off and with a crack front larger than the
// candidate gather's (parallel_paths.h): the force sweep, the kick and drift, the candidates'
// stresses and releases and the energy sums all split their work, and the run must still give
// the 1-thread bits, breaks and ledger included.
TEST(FractureRuns, SameResultBitForBitOnOneAndTwoThreadsWhereTheThreadsSplitTheWork) {
  // The energy condition alone evaluates every boundary each step (the parallel stress cache and
  // releases) and grows a large front; the default criterion runs the parallel nucleation filter.
  Scene by_default = testing::parallel_fracture_scene();
  by_default.glass = Scene{}.glass;
  by_default.fracture = Scene{}.fracture;
  for (const Scene& s : {testing::parallel_fracture_scene(), by_default}) {
    sim::State state;
    nlohmann::json one = run(s, 1);
    // The 2-thread run by hand, to read what its fracture stage actually evaluated: the batch that
    // decides the parallel loops is the front after the opening's sign dropped its closing part.
    SimulationOptions options;
    options.threads = 2;
    Result<std::unique_ptr<Simulation>> twice = Simulation::create(s, options);
    ASSERT_TRUE(twice.is_ok()) << twice.status().to_string();
    ASSERT_TRUE((*twice)->run().is_ok());
    const nlohmann::json two = (*twice)->result();
    const std::string dir = ::testing::TempDir() + "pdsfem_parallel_fracture_" + std::to_string(::getpid());
    std::filesystem::create_directories(dir);
    state = testing::final_state(**twice, dir);
    std::filesystem::remove_all(dir);
    print_summary(two);
    const physics::Fracture& fracture = *(*twice)->internals().fracture;
    const testing::FrontCoverage front = testing::front_coverage(s, state, 0);
    std::printf(
        "largest front %lld candidates; %lld of %lld steps held more than %lld; largest batch evaluated "
        "%lld candidates, largest stress batch %lld tets\n",
        static_cast<long long>(front.largest_front), static_cast<long long>(front.parallel_steps),
        static_cast<long long>(state.step), static_cast<long long>(testing::kParallelCandidates),
        static_cast<long long>(fracture.largest_candidate_batch()),
        static_cast<long long>(fracture.largest_wanted_batch()));
    testing::expect_parallel_model(two["nodes"].get<std::int64_t>(), two["tets"].get<std::int64_t>());
    if (s.glass.tensile_strength == 0) {
      EXPECT_GT(front.parallel_steps, 0);
      EXPECT_GT(fracture.largest_candidate_batch(), testing::kParallelCandidates);
      EXPECT_GT(fracture.largest_wanted_batch(), testing::kParallelCachedTets);
    } else {
      Result<std::unique_ptr<Simulation>> sim = Simulation::create(s, {});
      ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
      const std::int64_t region = (*sim)->internals().fracture->nucleation_tet_count();
      std::printf("nucleation region: %lld tets (the shared pass splits above %lld)\n", static_cast<long long>(region),
                  static_cast<long long>(testing::kParallelPassTets));
      EXPECT_GT(region, testing::kParallelPassTets);
      EXPECT_GE(region, testing::kParallelCollectionTets);
      // Three threads split the region into unequal runs (the collection's runs end at tets k/3),
      // oversubscribed here: still the 1-thread bits.
      const nlohmann::json three = run(s, 3);
      EXPECT_EQ(three["threads"], 3);
      EXPECT_EQ(one["state_hash"], three["state_hash"]);
      EXPECT_EQ(one["broken_facets"], three["broken_facets"]);
    }
    EXPECT_GT(two["broken_facets"].get<long long>(), 10);
    EXPECT_EQ(two["threads"], 2);
    EXPECT_EQ(one["broken_facets"], two["broken_facets"]);
    EXPECT_EQ(one["state_hash"], two["state_hash"]);
    EXPECT_TRUE(testing::comparable_result(one) == testing::comparable_result(two))
        << nlohmann::json::diff(testing::comparable_result(one), testing::comparable_result(two)).dump();
  }
}

// An energy sample reads the strain energy that the step's last force sweep wrote beside its
// forces (simulation.cpp, tet_energy). In a cracking run, on leapfrog and on a scheme of four
// drifts, every sample equals strain_energy at the sample's u with the gradients after that
// step's breaks, plus the closed faces' energy, bit for bit, and every sample took the sweep's
// values (the shortcut ran, also on steps that broke boundaries).
TEST(FractureRuns, EnergySamplesFromTheSweepEqualTheStrainEnergyAtTheirStep) {
  for (Scheme scheme : {Scheme::kLeapfrog, Scheme::kForestRuth}) {
    Scene s = cracking_scene();
    s.time.scheme = scheme;
    s.time.end_time = 8e-9;
    Result<std::unique_ptr<Simulation>> sim = Simulation::create(s, {});
    ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
    Simulation::Impl& in = (*sim)->internals();
    std::size_t seen = in.state.energy_history.size();
    std::int64_t checked = 0, from_sweep = 0, with_breaks = 0;
    while ((*sim)->time() < s.time.end_time * (1 - 1e-12)) {
      const std::int64_t broken_before = in.state.broken_count;
      (*sim)->step();
      if (in.state.energy_history.size() == seen) continue;
      seen = in.state.energy_history.size();
      const double expected =
          physics::strain_energy(in.model, in.state.u.data()) + in.fracture->closure_energy(in.state.u.data());
      EXPECT_EQ(in.state.energy_history.back().strain, expected) << "step " << in.state.step;
      checked += 1;
      from_sweep += in.tet_energy_ready ? 1 : 0;
      with_breaks += in.state.broken_count > broken_before ? 1 : 0;
    }
    std::printf("%s: %lld samples, %lld from the sweep, %lld on steps that broke boundaries\n", scheme_name(scheme),
                static_cast<long long>(checked), static_cast<long long>(from_sweep),
                static_cast<long long>(with_breaks));
    EXPECT_GT(checked, 10);
    EXPECT_EQ(from_sweep, checked);
    EXPECT_GT(with_breaks, 0);
  }
}

// Cracks start only within fracture.nucleation_radius of the impact point; elsewhere they only
// grow from existing fronts. With a radius smaller than any boundary's distance nothing can start.
TEST(FractureRuns, CracksStartOnlyWithinTheNucleationRadius) {
  Scene s = energy_only(cracking_scene());
  s.time.end_time = 6e-9;
  s.fracture.nucleation_radius = 1e-9;
  EXPECT_EQ(run(s)["broken_facets"].get<long long>(), 0);
  s.fracture.nucleation_radius = 3e-6;
  nlohmann::json r = run(s);
  EXPECT_GT(r["broken_facets"].get<long long>(), 0);
}

// glass.interior_strength reaches the fracture stage of a run: with the interior out of reach
// (1e12 Pa) every crack the impact starts (a break with no earlier break sharing a tet with it:
// nucleated_edges, the result's crack_front.nucleations) lies on the top face or the chipping wall, both of its nodes
// on one of them; with one strength the impact starts cracks inside the plate as well.
TEST(FractureRuns, AStrongerInteriorStartsTheImpactsCracksOnlyAtTheFreeFaces) {
  for (bool flawed : {false, true}) {
    Scene s = cracking_scene();
    s.time.end_time = 16e-9;
    if (flawed) s.glass.interior_strength = 1e12;
    Result<std::unique_ptr<Simulation>> sim = Simulation::create(s, {});
    ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
    ASSERT_TRUE((*sim)->run().is_ok());
    const Simulation::Impl& in = (*sim)->internals();
    const model::Model& m = in.model;
    auto on_free_face = [&](std::int32_t edge) {
      for (int axis : {1, 2}) {
        bool both = true;
        for (std::int32_t n : m.edges[edge])
          both = both && std::abs(m.position[3 * n + axis] - m.box[axis]) <= 1e-9 * m.box[axis];
        if (both) return true;
      }
      return false;
    };
    const std::vector<std::int32_t> started_at = physics::nucleated_edges(m, in.state.break_edge);
    const std::int64_t started = static_cast<std::int64_t>(started_at.size());
    const std::int64_t inside =
        std::count_if(started_at.begin(), started_at.end(), [&](std::int32_t e) { return !on_free_face(e); });
    std::printf("%s: %zu breaks, %lld cracks started, %lld of them inside\n", flawed ? "surface flaws" : "one strength",
                in.state.break_edge.size(), static_cast<long long>(started), static_cast<long long>(inside));
    EXPECT_GT(started, 0);
    if (flawed)
      EXPECT_EQ(inside, 0);
    else
      EXPECT_GT(inside, 0) << "one strength should start cracks inside too, or the test tells nothing";
  }
}

// fracture.branching reaches the fracture stage of a run: the small impact at 500 m/s, 2 um from
// the wall, shatters cells under the default (faces with three broken edges, tets with six) leaves none of either under
// "no_junctions" and no shattered tet under "no_shattered_tets", from its own broken set counted
// from the tets' corners. A refused boundary stays on the front, so the run still cracks.
TEST(FractureRuns, BranchingRulesHoldThroughAnImpact) {
  for (Branching rule : {Branching::kFree, Branching::kNoShatteredTets, Branching::kNoJunctions}) {
    Scene s = cracking_scene();
    s.impactor.velocity = 500;  // at 300 m/s, 5 um from the wall, the default shatters no tet by 16 ns
    s.impactor.edge_distance = 2e-6;
    s.time.end_time = 16e-9;
    s.fracture.branching = rule;
    Result<std::unique_ptr<Simulation>> sim = Simulation::create(s, {});
    ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
    ASSERT_TRUE((*sim)->run().is_ok());
    const Simulation::Impl& in = (*sim)->internals();
    const testing::CellSplits split = testing::cell_splits(in.model, in.state.broken);
    std::printf("%s: %zu breaks, %lld closed faces, %lld shattered tets\n", branching_name(rule),
                in.state.break_edge.size(), static_cast<long long>(split.closed_faces),
                static_cast<long long>(split.shattered_tets));
    EXPECT_GT(in.state.break_edge.size(), 20u);
    if (rule == Branching::kFree) {
      EXPECT_GT(split.shattered_tets, 0) << "the impact should shatter cells without a rule, or the test tells nothing";
    } else {
      EXPECT_EQ(split.shattered_tets, 0);
    }
    if (rule == Branching::kNoJunctions) {
      EXPECT_EQ(split.closed_faces, 0);
    }
    if (rule == Branching::kNoShatteredTets) {
      EXPECT_GT(split.closed_faces, 0);
    }
  }
}

// The check after breaks (Simulation::Impl::check_stability) stops a run whose broken tets pass
// the limit of its dt, naming the field to change; it is silent while they stay below. Here the
// step is made 1.2 times the chosen one by hand, so that the tet that sets the bound is past the
// limit, and that tet's edge is handed to the check as a break of this step.
TEST(FractureRuns, ARunWhoseBrokenTetsPassTheLimitOfItsStepStopsSayingWhy) {
  Result<std::unique_ptr<Simulation>> sim = Simulation::create(cracking_scene(), {});
  ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
  Simulation::Impl& s = (*sim)->internals();
  const std::int64_t worst = s.stability.tet();
  ASSERT_GE(worst, 0);
  s.state.break_edge.push_back(s.model.tet_edge[6 * worst]);
  s.check_stability(0);
  EXPECT_TRUE(s.failure.is_ok()) << "the chosen dt is within the limit: " << s.failure.to_string();
  s.dt *= 1.2;
  s.check_stability(0);
  ASSERT_FALSE(s.failure.is_ok());
  EXPECT_EQ(s.failure.field(), "/time/safety");
  EXPECT_EQ(s.failure.exit_code(), 1);  // not 2: the daemon reads 2 from a resume as "no checkpoint"
  EXPECT_NE(s.failure.message().find("tet " + std::to_string(worst)), std::string::npos) << s.failure.message();
  // The scene says nothing of damping; the message names what "auto" chose.
  EXPECT_NE(s.failure.message().find("time.damping 0.1 (\"auto\")"), std::string::npos) << s.failure.message();
  std::printf("%s\n", s.failure.message().c_str());
  const Status run = (*sim)->run();
  EXPECT_EQ(run.field(), "/time/safety");
  EXPECT_EQ((*sim)->steps(), 1);
}

// Under a stiff penalty (kappa 0.45, which sets the step) the check after breaks keeps the
// penalty's share out of the limit: the intact bound passes at the chosen step and fails 5% above
// it, where without the share it would still pass; and at the chosen step the glass keeps 10% room
// in lambda above its intact bound for the breaks' rises (at most 4.5% measured). Undamped, and
// under the default damping of a cracking leapfrog run (time.damping "auto": 0.1), whose limit
// solves (lambda + contact) dt^2 / 4 + beta lambda dt / 2 = 1.
TEST(FractureRuns, AStiffPenaltysStepKeepsRoomForTheContactAndTheBreaks) {
  for (const std::optional<double> damping : {std::optional<double>(0.0), std::optional<double>()}) {
    SCOPED_TRACE(damping ? "time.damping 0" : "time.damping auto");
    Scene scene = cracking_scene();
    scene.impactor.contact_law = ContactLaw::kPenalty;
    scene.impactor.penalty_stiffness = 0.45;
    scene.time.damping = damping;
    Result<std::unique_ptr<Simulation>> sim = Simulation::create(scene, {});
    ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
    Simulation::Impl& s = (*sim)->internals();
    EXPECT_EQ(s.damping_beta, damping ? 0.0 : 2 * kAutoDamping / s.omega_max);
    const double omega2 = s.omega_max * s.omega_max, dt = s.dt, beta = s.damping_beta;
    // The glass's own limit: the positive root of omega^2 dt^2 / 4 + beta omega^2 dt / 2 = 1.
    const double b = beta * omega2 / 2, glass_limit = 2 / (b + std::sqrt(b * b + omega2));
    EXPECT_LT(dt, scene.time.safety * glass_limit);  // the penalty sets it
    const double room = (1 - s.contact_bound() * dt * dt / 4) / (dt * dt / 4 + beta * dt / 2) / omega2;
    EXPECT_NEAR(room, 1.1, 1e-9);
    EXPECT_NEAR(s.element_limit() / omega2, 1.1, 1e-9);  // what the check after breaks holds tets to
    EXPECT_NEAR(s.contact_bound() / omega2, 1.05 * 0.45, 1e-12);
    const std::int64_t worst = s.stability.tet();
    s.state.break_edge.push_back(s.model.tet_edge[6 * worst]);
    const double chosen = s.dt;
    s.check_stability(0);
    EXPECT_TRUE(s.failure.is_ok()) << s.failure.to_string();
    s.dt = 1.05 * chosen;
    s.check_stability(0);
    EXPECT_FALSE(s.failure.is_ok()) << "the check left out the penalty's share";
    EXPECT_NE(s.failure.message().find("penalty_stiffness"), std::string::npos) << s.failure.message();
  }
}

// Breaks leave the cells beside them ringing at the mesh's top frequencies, and the ringing frees
// the debris round the crack (docs/fracture.md section 23). The smoke campaign's 500 m/s case
// (10 um sphere, d = 5 um, 2 um cells), on three mesh seeds, undamped at the step the damped run
// takes (safety 0.8145 = 0.9 (sqrt(1.01) - 0.1), so the step is not what differs) and with
// time.damping 0.1: the damped runs leave less than 0.6 of the debris volume on every seed
// (measured 0.38, 0.27 and 0.29) and fewer fragments in all (11, 7, 7 against 22, 18, 29). On
// these coarse cells the damping takes 7% of the impact energy (1-2% at 0.75 um).
TEST(FractureRuns, DampingTheMeshsTopModesLeavesLessDebrisAtTheSameStep) {
  Scene s;
  s.name = "smoke-500";
  s.plate.size = {40e-6, 30e-6, 20e-6};
  s.impactor.diameter = 10e-6;
  s.impactor.edge_distance = 5e-6;
  s.impactor.velocity = 500;
  s.mesh.fine_spacing = s.mesh.coarse_spacing = 2e-6;
  s.time.end_time = 20e-9;
  int fragments[2] = {0, 0};
  for (std::uint64_t seed : {1, 2, 3}) {
    s.mesh.seed = seed;
    Scene plain = s, damped = s;
    plain.time.safety = 0.9 * (std::sqrt(1.01) - 0.1);
    plain.time.damping = 0;  // "auto" would damp it
    damped.time.damping = 0.1;
    const nlohmann::json a = run(plain), b = run(damped);
    EXPECT_NEAR(b["dt"].get<double>() / a["dt"].get<double>(), 1, 1e-9);
    const double va = a["morphology"]["debris"]["volume"].get<double>();
    const double vb = b["morphology"]["debris"]["volume"].get<double>();
    const int fa = a["morphology"]["fragments"]["count"].get<int>(),
              fb = b["morphology"]["fragments"]["count"].get<int>();
    std::printf(
        "seed %d: undamped %d fragments, %.1f um^3 of debris; damped %d, %.1f um^3 (%.2f of the energy damped)\n",
        static_cast<int>(seed), fa, va * 1e18, fb, vb * 1e18,
        b["energy"]["damping_loss"].get<double>() / b["energy"]["initial"].get<double>());
    EXPECT_GT(va, 0) << "seed " << seed;
    EXPECT_LT(vb, 0.6 * va) << "seed " << seed;
    fragments[0] += fa, fragments[1] += fb;
  }
  EXPECT_LT(fragments[1], fragments[0]);
}

}  // namespace
}  // namespace pdsfem
