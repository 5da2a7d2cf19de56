// Whole runs: a fracture-free sphere impact against Hertz theory, determinism across thread
// counts, the refusal of an unstable dt, and the stopping rules.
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
