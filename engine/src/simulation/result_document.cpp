// The result of a run (DESIGN.md "Interfaces") and the state hash used by determinism checks.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "analysis/hertz.h"
#include "analysis/morphology.h"
#include "analysis/resolution_guard.h"
#include "pdsfem/version.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {
namespace {

// Crack front: the farthest broken boundary from the impact point, sampled every 0.25 ns; its
// speed over 2 ns windows (a boundary is about one spacing long, so shorter windows are noise).
constexpr double kCrackFrontSample = 0.25e-9, kCrackFrontWindow = 2e-9;

class Fnv64 {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001b3ull;
  }
  template <typename T>
  void add_vector(const std::vector<T>& v) {
    add(v.data(), v.size() * sizeof(T));
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

// Trailing moving average over `window` samples.
std::vector<double> smooth(const std::vector<double>& raw, std::size_t window) {
  std::vector<double> out(raw.size());
  double sum = 0;
  window = std::max<std::size_t>(1, window);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    sum += raw[i];
    if (i >= window) sum -= raw[i - window];
    out[i] = sum / static_cast<double>(std::min(window, i + 1));
  }
  return out;
}

}  // namespace

std::string Simulation::state_hash() const {
  const sim::State& s = impl_->state;
  Fnv64 h;
  h.add_vector(s.u);
  h.add_vector(s.v);
  h.add_vector(s.broken);
  h.add(s.sphere.position.data(), sizeof s.sphere.position);
  h.add(s.sphere.velocity.data(), sizeof s.sphere.velocity);
  h.add(&s.step, sizeof s.step);
  if (!s.damping_work.empty()) h.add_vector(s.damping_work), h.add_vector(s.damping_force);  // undamped: as before
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.value()));
  return hex;
}

std::vector<double> smoothed_force(const Simulation::Impl& s) {
  return smooth(s.state.force_history, static_cast<std::size_t>(std::llround(s.scene.output.force_window / s.dt)));
}

nlohmann::json Simulation::result() const {
  const Impl& s = *impl_;
  using nlohmann::json;
  const analysis::HertzImpact hertz = analysis::hertz_impact(s.scene);
  std::vector<double> force = smoothed_force(s);
  double peak = 0, peak_raw = 0;
  for (double f : force) peak = std::max(peak, f);
  for (double f : s.state.force_history) peak_raw = std::max(peak_raw, f);
  const sim::EnergySample e = s.state.energy_history.empty() ? sim::EnergySample{} : s.state.energy_history.back();
  const double total =
      e.kinetic_glass + e.kinetic_sphere + e.strain + e.fracture + e.contact_loss + s.state.break_loss + e.damping_loss;
  const physics::CrackFront front = physics::crack_front(s.model, s.state.break_step, s.state.break_edge, s.dt,
                                                         s.impact.impact_point, kCrackFrontSample, kCrackFrontWindow);
  const double contact_time =
      s.state.first_contact_time < 0 ? 0 : s.state.last_contact_time - s.state.first_contact_time + s.dt;
  const double node_steps = static_cast<double>(s.model.nodes) * static_cast<double>(s.state.step);
  json quality = {{"min_dihedral_deg", s.mesh_stats.quality.min_dihedral_deg},
                  {"min_radius_ratio", s.mesh_stats.quality.min_radius_ratio},
                  {"slivers", s.mesh_stats.quality.slivers}};
  json r{
      {"scene", scene_to_json(s.scene)},
      {"engine_version", engine_version()},
      {"nodes", s.model.nodes},
      {"tets", s.model.tets.size()},
      {"facets", s.model.edges.size()},
      {"mesh_quality", quality},
      {"mesh_fine_radius", s.scene.mesh.fine_radius},
      {"scheme", s.scheme->name},
      {"contact_model", contact_model_name(s.scene.contact.model)},
      {"contact_law", contact_law_name(s.scene.impactor.contact_law)},
      {"steps", s.state.step},
      {"dt", s.dt},
      {"dt_limit", s.dt_limit},
      {"dt_override", s.dt_override},
      {"omega_max", s.omega_max},
      {"damping", {{"ratio", damping_ratio(s.scene)}, {"beta", s.damping_beta}}},
      {"omega_uniform_split", s.omega_uniform_split},
      {"omega_broken_tets", s.broken_tets_omega()},
      {"simulated_time", s.state.time},
      {"stop_reason", s.stop_reason},
      {"peak_force", peak},
      {"peak_force_raw", peak_raw},
      {"peak_force_window", s.scene.output.force_window},
      {"hertz_peak_force", hertz.peak_force},
      {"hertz_contact_time", hertz.contact_time},
      {"contact_time", contact_time},
      {"rebound_velocity", s.state.sphere.velocity[1]},
      {"broken_facets", s.state.broken_count},
      {"crack_area", s.state.broken_area},
      {"morphology", analysis::morphology_to_json(
                         analysis::analyse_morphology(s.model, s.state.broken, analysis::impact_frame(s.scene)))},
      {"resolution", analysis::resolution_guard_to_json(
                         analysis::resolution_guard(s.model, s.state.broken, s.scene.mesh.fine_spacing))},
      {"crack_front",
       {{"max_distance", front.distance.empty() ? 0.0 : front.distance.back()},
        {"max_speed", front.max_speed},
        {"speed_window", front.window},
        {"nucleations", physics::count_nucleations(s.model, s.state.break_edge)},
        {"sample_interval", kCrackFrontSample},
        {"time", front.time},
        {"distance", front.distance}}},
      {"energy",
       {{"initial", s.state.initial_energy},
        {"kinetic", e.kinetic_glass + e.kinetic_sphere},
        {"kinetic_glass", e.kinetic_glass},
        {"kinetic_sphere", e.kinetic_sphere},
        {"strain", e.strain},
        {"fracture", e.fracture},
        {"contact_loss", e.contact_loss},
        {"break_loss", s.state.break_loss},
        {"damping_loss", e.damping_loss},
        {"total", total},
        {"relative_error",
         s.state.initial_energy > 0 ? std::abs(total - s.state.initial_energy) / s.state.initial_energy : 0}}},
      {"wall_time", s.setup_seconds + s.run_seconds},
      {"setup_time", s.setup_seconds},
      {"threads", s.threads},
      {"node_steps_per_second", s.run_seconds > 0 ? node_steps / s.run_seconds : 0},
      {"stage_seconds",
       {{"mesh", s.mesh_stats.seconds_points + s.mesh_stats.seconds_delaunay + s.mesh_stats.seconds_renumber},
        {"forces", s.seconds.forces},
        {"integrate", s.seconds.integrate},
        {"contact", s.seconds.contact},
        {"fracture", s.seconds.fracture},
        {"observe", s.seconds.observe},
        {"output", s.seconds.output}}},
      {"state_hash", state_hash()},
  };
  if (!s.decomposition_report.is_null()) r["decomposition"] = s.decomposition_report;
  return r;
}

}  // namespace pdsfem
