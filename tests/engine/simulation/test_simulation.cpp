// Whole runs: a fracture-free sphere impact against Hertz theory (both contact laws), determinism
// across thread counts, the refusal of an unstable dt, and the stopping rules.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "engine/simulation/run_scene.h"
#include "pdsfem/simulation.h"

namespace pdsfem {
namespace {

// The 25 um sphere at 100 m/s far from every edge of a 120 x 80 x 120 um plate: a half-space for
// the 41 ns of contact except for waves reflected from the supports.
Scene hertz_scene(double fine_spacing) {
  Scene s;
  s.name = "hertz";
  s.plate.size = {120e-6, 80e-6, 120e-6};
  s.impactor.edge_distance = 60e-6;
  s.mesh.fine_spacing = fine_spacing;
  s.mesh.coarse_spacing = 10e-6;
  s.mesh.fine_radius = 6e-6;
  s.mesh.grading = 0.3;
  s.fracture.enabled = false;
  s.time.end_time = 60e-9;
  return s;
}

nlohmann::json run(const Scene& scene, int threads = 0) { return testing::run_scene(scene, threads); }

// A refinement sequence on one sizing rule: fine spacing h, coarse 4 h and grading 0.15 um/um at
// h = 2 um, every spacing divided by the same factor (the grading too), so the mesh at h / 2 is
// the mesh at h with every length of its sizing function halved. The contact time is measured to
// the step, and at the default step (engine 0.5) a step is 0.3-0.5% of it, the size of the change
// under refinement being measured; half the default step keeps that quantisation below it.
Scene hertz_refined_scene(double factor) {
  Scene s = hertz_scene(2.0e-6 / factor);
  s.time.safety = 0.45;
  s.mesh.coarse_spacing = 8e-6 / factor;
  s.mesh.grading = 0.3 / factor;
  return s;
}

// Hertz (the study's Eq. 16) is the quasi-static limit; a dynamic impact also radiates waves,
// so the converged peak force lies a little below it. At h, h / sqrt 2 and h / 2 on one sizing
// rule the test asserts the peak force and the contact time within 5% of Hertz, and that the
// second refinement changes the contact time less than the first (0.0008 against 0.0119, at half the
// default step). The
// peak force has no trend on this sequence (0.970, 0.986, 0.974: the smoothed peak of a force
// carried by a few surface particles), so no trend is asserted for it.
TEST(HertzImpact, PeakForceAndContactTimeAgreeWithHertzAndContactTimeConvergesUnderRefinement) {
  std::vector<double> peak, time;
  std::printf("fine_spacing_um nodes steps F/F_hertz t_c/t_c_hertz energy_error\n");
  for (double factor : {1.0, std::sqrt(2.0), 2.0}) {
    nlohmann::json r = run(hertz_refined_scene(factor));
    double f = r["peak_force"].get<double>() / r["hertz_peak_force"].get<double>();
    double t = r["contact_time"].get<double>() / r["hertz_contact_time"].get<double>();
    std::printf("%.2f %lld %lld %.4f %.4f %.2e\n", 2.0 / factor, r["nodes"].get<long long>(),
                r["steps"].get<long long>(), f, t, r["energy"]["relative_error"].get<double>());
    EXPECT_NEAR(f, 1.0, 0.05) << "factor " << factor;
    EXPECT_NEAR(t, 1.0, 0.05) << "factor " << factor;
    EXPECT_NEAR(r["hertz_peak_force"].get<double>(), 0.582, 0.001);  // the study's quoted value
    peak.push_back(f);
    time.push_back(t);
  }
  std::printf("changes: peak %.4f then %.4f, contact time %.4f then %.4f\n", peak[1] - peak[0], peak[2] - peak[1],
              time[1] - time[0], time[2] - time[1]);
  EXPECT_LT(std::abs(time[2] - time[1]), std::abs(time[1] - time[0]));
}

// The raw force's step-to-step change, rms over the steps where the smoothed force is above a
// tenth of its peak, over that peak: how much the contact rattles.
double force_rattle(const std::vector<double>& raw) {
  double peak = 0;
  for (double f : raw) peak = std::max(peak, f);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 1; i < raw.size(); ++i)
    if (raw[i] > 0.1 * peak && raw[i - 1] > 0.1 * peak) sum += (raw[i] - raw[i - 1]) * (raw[i] - raw[i - 1]), ++n;
  return n > 0 ? std::sqrt(sum / n) / peak : 0;
}

// The largest departure of the ledger's total from the initial energy over the run, relative.
double worst_ledger_error(const sim::State& st) {
  double e0 = 0, worst = 0;
  for (std::size_t k = 0; k < st.energy_history.size(); ++k) {
    const auto& e = st.energy_history[k];
    const double total =
        e.kinetic_glass + e.kinetic_sphere + e.strain + e.fracture + e.contact_loss + e.break_loss + e.damping_loss;
    if (k == 0) e0 = total;
    worst = std::max(worst, std::abs(total - e0));
  }
  return e0 > 0 ? worst / e0 : 0;
}

// The penalty contact (impactor.contact_law "penalty", docs/fracture.md section 22) on the Hertz
// sequence: its compliance, k_i / m_i = 0.1 omega_max^2, costs 15% of the peak force at h = 2 um
// and 8% at 1 um (contact time +16% and +8%), so the test asserts that both errors shrink by at
// least a third when h halves rather than a 5% bound; it does not rattle as the exchange does
// (step-to-step force change 0.4% of the peak against 33%); and its ledger, which books the
// penalty's potential with the strain energy and samples the synchronous velocities (the push is
// two half kicks), closes over the whole contact to 6.5e-6 at safety 0.45 and 1.4e-6 at 0.225: a
// potential left out would not shrink with dt (31% with it left out, a mutant).
TEST(HertzImpact, PenaltyContactConvergesToHertzWithoutTheExchangesRattleAndItsLedgerCloses) {
  Scene coarse = hertz_refined_scene(1.0), fine = hertz_refined_scene(2.0);
  Scene exchange = coarse;
  coarse.impactor.contact_law = fine.impactor.contact_law = ContactLaw::kPenalty;
  sim::State st_coarse, st_fine, st_exchange, st_half;
  nlohmann::json c = testing::run_scene(coarse, 0, &st_coarse), f = testing::run_scene(fine, 0, &st_fine);
  testing::run_scene(exchange, 0, &st_exchange);
  Scene half = coarse;
  half.time.safety = coarse.time.safety / 2;
  testing::run_scene(half, 0, &st_half);
  auto force_error = [](const nlohmann::json& r) {
    return std::abs(r["peak_force"].get<double>() / r["hertz_peak_force"].get<double>() - 1);
  };
  auto time_error = [](const nlohmann::json& r) {
    return std::abs(r["contact_time"].get<double>() / r["hertz_contact_time"].get<double>() - 1);
  };
  std::printf(
      "penalty: |F/F_H - 1| %.4f -> %.4f, |t/t_H - 1| %.4f -> %.4f; rattle %.4f (exchange %.4f); ledger %.2e "
      "-> %.2e at half the step\n",
      force_error(c), force_error(f), time_error(c), time_error(f), force_rattle(st_coarse.force_history),
      force_rattle(st_exchange.force_history), worst_ledger_error(st_coarse), worst_ledger_error(st_half));
  EXPECT_LT(force_error(f), 0.67 * force_error(c));
  EXPECT_LT(time_error(f), 0.67 * time_error(c));
  EXPECT_LT(force_error(f), 0.10);
  EXPECT_LT(force_rattle(st_coarse.force_history), 0.01);
  EXPECT_LT(force_rattle(st_coarse.force_history), 0.1 * force_rattle(st_exchange.force_history));
  EXPECT_LT(worst_ledger_error(st_coarse), 1e-4);
  EXPECT_GT(worst_ledger_error(st_coarse), 2.5 * worst_ledger_error(st_half));
  EXPECT_EQ(c["contact_law"], "penalty");
}

// time.damping (docs/stability.md, docs/fracture.md section 23) on the Hertz sequence (h = 2 and
// 1 um), under both contact laws, with damping 0.1 (beta = 2 damping / omega_max):
// - under the exchange, the peak force and the contact time stay within 5% of Hertz (measured
//   0.984 / 0.990 and 0.971 / 0.996); the penalty's peak moves by less than 1% at 2 um (its own
//   compliance keeps it 15% below Hertz there, see the penalty's test);
// - the ledger, which books the damping force's share of every kick, ends closed to less than a
//   tenth of what the damping took (so a booking left out would fail), and under the penalty,
//   whose ledger is tight all along, departs by less than 1e-4 at any sample (1.3e-5 measured);
// - beta shrinks with h, and the energy the damping takes falls by more than a quarter when h
//   halves (0.47 and 0.63 of it measured): it damps the mesh's modes, not the glass.
TEST(HertzImpact, DampingTheMeshsHighestModesKeepsHertzClosesTheLedgerAndFadesUnderRefinement) {
  std::printf("law fine_spacing_um F/F_hertz t_c/t_c_hertz damping_loss/E0 final_ledger worst_ledger\n");
  for (ContactLaw law : {ContactLaw::kExchange, ContactLaw::kPenalty}) {
    std::vector<double> lost;
    for (double factor : {1.0, 2.0}) {
      Scene s = hertz_refined_scene(factor);
      s.impactor.contact_law = law;
      s.time.damping = 0.1;
      sim::State st;
      nlohmann::json r = testing::run_scene(s, 0, &st);
      const double f = r["peak_force"].get<double>() / r["hertz_peak_force"].get<double>();
      const double t = r["contact_time"].get<double>() / r["hertz_contact_time"].get<double>();
      const double loss = r["energy"]["damping_loss"].get<double>() / r["energy"]["initial"].get<double>();
      const double final_error = r["energy"]["relative_error"].get<double>();
      std::printf("%s %.2f %.4f %.4f %.3e %.2e %.2e\n", r["contact_law"].get<std::string>().c_str(), 2.0 / factor, f, t,
                  loss, final_error, worst_ledger_error(st));
      EXPECT_DOUBLE_EQ(r["damping"]["beta"].get<double>(), 0.2 / r["omega_max"].get<double>());
      EXPECT_LT(final_error, 0.1 * loss) << "factor " << factor;
      if (law == ContactLaw::kExchange) {
        EXPECT_NEAR(f, 1.0, 0.05) << "factor " << factor;
        EXPECT_NEAR(t, 1.0, 0.05) << "factor " << factor;
      } else {
        EXPECT_LT(worst_ledger_error(st), 1e-4) << "factor " << factor;
        if (factor == 1.0) {
          s.time.damping = 0;
          const nlohmann::json plain = run(s);
          EXPECT_NEAR(f / (plain["peak_force"].get<double>() / plain["hertz_peak_force"].get<double>()), 1, 0.01);
        }
      }
      lost.push_back(loss);
    }
    EXPECT_LT(lost[1], 0.75 * lost[0]);
  }
}

// Leapfrog with the damping force of the half-step velocity keeps a positive energy that never
// grows while M - dt C / 2 - dt^2 K / 4 stays positive definite; with C = beta K that is
// (omega dt)^2 + 4 damping (omega dt) <= 4 at omega_max, so the step shortens by
// sqrt(1 + damping^2) - damping, and a time.dt between the two limits is refused naming it.
TEST(StableDt, DampingShortensTheStepToTheDampedLeapfrogLimit) {
  Scene s = hertz_scene(2.0e-6);
  auto plain = Simulation::create(s, {});
  s.time.damping = 0.2;
  auto damped = Simulation::create(s, {});
  ASSERT_TRUE(plain.is_ok() && damped.is_ok());
  const double factor = std::sqrt(1 + 0.2 * 0.2) - 0.2;
  EXPECT_NEAR((*damped)->dt() / (*plain)->dt(), factor, 1e-12);
  const double plain_limit = (*plain)->result()["dt_limit"].get<double>();
  EXPECT_NEAR((*damped)->result()["dt_limit"].get<double>() / plain_limit, factor, 1e-12);
  s.time.dt = 0.95 * plain_limit;
  auto refused = Simulation::create(s, {});
  ASSERT_FALSE(refused.is_ok());
  EXPECT_EQ(refused.status().field(), "/time/dt");
  EXPECT_NE(refused.status().message().find("time.damping"), std::string::npos) << refused.status().message();
  s.time.damping = 0;
  EXPECT_TRUE(Simulation::create(s, {}).is_ok());  // the same dt undamped
  // With a stiff penalty the damped step also keeps the glass 10% room beside the contact: dt is
  // the root of (1.1 omega^2 + contact) dt^2 / 4 + beta 1.1 omega^2 dt / 2 = 1.
  s.time.dt.reset();
  s.time.damping = 0.2;
  s.impactor.contact_law = ContactLaw::kPenalty;
  s.impactor.penalty_stiffness = 1.0;
  auto stiff = Simulation::create(s, {});
  ASSERT_TRUE(stiff.is_ok()) << stiff.status().to_string();
  const nlohmann::json r = (*stiff)->result();
  const double w2 = std::pow(r["omega_max"].get<double>(), 2), beta = r["damping"]["beta"].get<double>();
  const double contact = 1.05 * w2, dt = (*stiff)->dt();
  EXPECT_LT(dt, (*damped)->dt());
  EXPECT_NEAR((1.1 * w2 + contact) * dt * dt / 4 + beta * 1.1 * w2 * dt / 2, 1.0, 1e-12);
  const double limit = r["dt_limit"].get<double>();
  EXPECT_NEAR((w2 + contact) * limit * limit / 4 + beta * w2 * limit / 2, 1.0, 1e-12);
}

// dt keeps 1.1 omega_max^2 + 1.05 penalty_stiffness omega_max^2 below the limit (room for breaks
// and the penalty): a stiff penalty shortens the step, a soft one leaves the safety's step.
TEST(StableDt, APenaltyStifferThanTheSafetysMarginShortensTheStep) {
  Scene s = hertz_scene(2.0e-6);
  auto exchange = Simulation::create(s, {});
  ASSERT_TRUE(exchange.is_ok());
  s.impactor.contact_law = ContactLaw::kPenalty;
  auto soft = Simulation::create(s, {});
  s.impactor.penalty_stiffness = 1.0;
  auto stiff = Simulation::create(s, {});
  ASSERT_TRUE(soft.is_ok() && stiff.is_ok());
  EXPECT_EQ((*soft)->dt(), (*exchange)->dt());
  EXPECT_NEAR((*stiff)->dt() / (*exchange)->dt(), 1 / (s.time.safety * std::sqrt(1.1 + 1.05)), 1e-12);
  // A time.dt stable for the glass alone but not beside the penalty is refused with the limit.
  s.time.dt = 0.8 * (*exchange)->dt() / s.time.safety;
  auto refused = Simulation::create(s, {});
  ASSERT_FALSE(refused.is_ok());
  EXPECT_EQ(refused.status().field(), "/time/dt");
  EXPECT_NE(refused.status().message().find("penalty"), std::string::npos) << refused.status().message();
  s.impactor.contact_law = ContactLaw::kExchange;
  s.impactor.penalty_stiffness = ImpactorParams{}.penalty_stiffness;
  EXPECT_TRUE(Simulation::create(s, {}).is_ok());  // the same dt under the exchange
}

// The penalty's stability bound assumes the pushed particles weigh at most 5% of the sphere. A
// sphere of density 20 kg/m^3 (1.6e-13 kg) pushes 7.1% of its mass at its first contact on this
// mesh, and the run stops saying so rather than running on a step it no longer proves stable; at
// 40 kg/m^3 (3.5%, and less later) the run goes through.
TEST(StableDt, APenaltyRunWhosePushedParticlesOutweighTheBoundsShareStopsSayingWhy) {
  Scene s = hertz_scene(2.0e-6);
  s.impactor.contact_law = ContactLaw::kPenalty;
  s.impactor.density = 20.0;
  auto sim = Simulation::create(s, {});
  ASSERT_TRUE(sim.is_ok()) << sim.status().to_string();
  Status st = (*sim)->run();
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.field(), "/impactor/contact_law") << st.to_string();
  EXPECT_NE(st.message().find("weigh 0.07"), std::string::npos) << st.message();
  s.impactor.density = 40.0;
  auto heavier = Simulation::create(s, {});
  ASSERT_TRUE(heavier.is_ok());
  EXPECT_TRUE((*heavier)->run().is_ok());
}

// On a mesh above every serial cut-off (parallel_paths.h) the force sweep, the kick and drift and
// the energy sums split their work between the threads; the block schedule and the ordered sums
// must still give the 1-thread bits. The whole result document is compared, not only the hash.
TEST(Determinism, SameResultBitForBitOnOneAndTwoThreadsWhereTheThreadsSplitTheWork) {
  const Scene s = testing::parallel_elastic_scene();
  nlohmann::json one = run(s, 1), two = run(s, 2);
  std::printf("nodes %lld tets %lld steps %lld peak force %.4f N\n", one["nodes"].get<long long>(),
              one["tets"].get<long long>(), one["steps"].get<long long>(), one["peak_force"].get<double>());
  testing::expect_parallel_model(one["nodes"].get<std::int64_t>(), one["tets"].get<std::int64_t>());
  EXPECT_EQ(two["threads"], 2);
  EXPECT_GT(one["peak_force"].get<double>(), 0);  // the sphere is in contact
  EXPECT_EQ(one["state_hash"], two["state_hash"]);
  EXPECT_TRUE(testing::comparable_result(one) == testing::comparable_result(two))
      << nlohmann::json::diff(testing::comparable_result(one), testing::comparable_result(two)).dump();
}

// The damping adds a pass that takes K v from the change of the swept K u, and a kick that books
// each dof's work: on the mesh above every serial cut-off, 1 and 2 threads must still agree on
// every bit, the damping loss included.
TEST(Determinism, ADampedRunIsTheSameBitForBitOnOneAndTwoThreads) {
  Scene s = testing::parallel_elastic_scene();
  s.time.damping = 0.1;
  nlohmann::json one = run(s, 1), two = run(s, 2);
  testing::expect_parallel_model(one["nodes"].get<std::int64_t>(), one["tets"].get<std::int64_t>());
  EXPECT_GT(one["energy"]["damping_loss"].get<double>(), 0);
  EXPECT_EQ(one["state_hash"], two["state_hash"]);
  EXPECT_TRUE(testing::comparable_result(one) == testing::comparable_result(two))
      << nlohmann::json::diff(testing::comparable_result(one), testing::comparable_result(two)).dump();
}

TEST(Determinism, RepeatedRunsGiveTheSameHashAndAnotherSeedAnother) {
  Scene s = hertz_scene(2.0e-6);
  s.time.end_time = 10e-9;
  std::string first = run(s, 2)["state_hash"];
  EXPECT_EQ(run(s, 2)["state_hash"], first);
  s.mesh.seed = 2;
  EXPECT_NE(run(s, 2)["state_hash"], first);
}

TEST(StableDt, ADtAboveTheSchemeLimitIsRefusedWithTheLimit) {
  Scene s = hertz_scene(2.0e-6);
  s.time.dt = 1e-9;
  auto sim = Simulation::create(s, {});
  ASSERT_FALSE(sim.is_ok());
  EXPECT_EQ(sim.status().field(), "/time/dt");
  EXPECT_NE(sim.status().message().find("stability limit"), std::string::npos) << sim.status().message();
  s.time.allow_unstable_dt = true;
  auto forced = Simulation::create(s, {});
  ASSERT_TRUE(forced.is_ok());
  EXPECT_TRUE((*forced)->result()["dt_override"].get<bool>());
}

TEST(Stopping, RunEndsWhenQuietAfterTheSphereLeaves) {
  Scene s = hertz_scene(2.0e-6);
  s.time.end_time = 500e-9;
  s.time.quiet_time = 5e-9;
  nlohmann::json r = run(s);
  EXPECT_EQ(r["stop_reason"], "quiet");
  EXPECT_LT(r["simulated_time"].get<double>(), 100e-9);
  EXPECT_GT(r["rebound_velocity"].get<double>(), 0);
}

}  // namespace
}  // namespace pdsfem
