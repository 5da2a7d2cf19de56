// The simulation's private parts, shared by its stage files and the checkpoint code.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "integrate/mass_split_bound.h"
#include "integrate/scheme.h"
#include "model/model.h"
#include "parallel/decomposition.h"
#include "pdsfem/simulation.h"
#include "physics/fracture.h"
#include "physics/sphere_contact.h"
#include "state/state.h"

namespace pdsfem {

struct StageSeconds {
  double forces = 0, integrate = 0, contact = 0, fracture = 0, observe = 0, output = 0;
};

struct Simulation::Impl {
  Scene scene;
  SimulationOptions options;
  Mesh mesh;
  MeshStats mesh_stats;
  model::Model model;
  const integrate::SchemeTable* scheme = nullptr;
  double dt = 0, dt_limit = 0, omega_max = 0, omega_regular = 0;
  // The penalty contact's potential at the end of the last step (J); recomputed every step, so a
  // resumed run needs no record of it.
  double contact_stored = 0;
  double sphere_vy_at_start = 0;  // the sphere's vy before this step's contact stages
  // A penalty's stability bound holds while the pushed particles weigh at most this share of the
  // sphere (see penalty_rate).
  static constexpr double kPenaltyMassShare = 0.05;
  double omega_uniform_split = 0;  // the element bound with rho V / 4 per node (engine 0.4's), for reference
  // time.damping's beta = 2 damping / omega_max (s): the damping force is -beta K v (0: none).
  double damping_beta = 0;
  // A damped run's elastic forces -K u at the last sweep's u (damping_forces takes K w from their
  // change; its K is the last sweep's until replace_changed_shares gives the tets the step's
  // breaks changed their new K). Never part of the state: a resumed run sweeps its u for them.
  std::vector<double> elastic_before;
  std::vector<std::pair<std::int64_t, std::size_t>> change_order;  // (tet, its log entry), sorted
  integrate::MassSplitBound stability;  // omega_max's bound; checks every tet a break changes
  Status failure = Status::ok();        // set by a stage that cannot go on; run() returns it
  bool dt_override = false;             // a dt above the stability limit was allowed explicitly
  ImpactGeometry impact;
  std::unique_ptr<physics::SphereContact> contact;
  std::unique_ptr<physics::Fracture> fracture;  // null when scene.fracture.enabled is false
  // A run split over ranks (parallel/decomposition.h); null when this process runs it whole.
  std::unique_ptr<parallel::Decomposition> parts;
  nlohmann::json decomposition_report;  // each rank's share and traffic, gathered when the run ends
  sim::State state;
  StageSeconds seconds;
  double setup_seconds = 0, run_seconds = 0;
  std::string stop_reason;
  std::atomic<bool> stop_requested{false};
  int threads = 1;
  // Each tet's strain energy from the step's last force sweep, written when the step ends with an
  // energy sample, so that the sample costs a sum rather than a second pass over the tets (the
  // same bits). Never part of the state: a step that cannot use it computes the energy afresh.
  std::vector<double> tet_energy;
  bool energy_wanted = false;       // this step ends with an energy sample
  bool at_final_positions = false;  // the step's last drift (and its breaks) are done
  bool tet_energy_ready = false;    // tet_energy is at the current u and gradients
  // Checkpoint bookkeeping (simulation/checkpointing.cpp), never part of the state.
  std::int64_t last_checkpoint_step = -1;
  std::string last_checkpoint_path;
  std::optional<std::array<std::uint32_t, 4>> mesh_crc;  // of x, y, z, tets; computed once

  void initialise_state();
  bool writes_files() const { return !parts || parts->rank() == 0; }
  // A decomposed run's whole u, v and f on every rank (each rank's own nodes from it).
  void gather_state();
  // Whether any rank's `flag` is set (this rank's alone when not decomposed).
  bool any_rank(bool flag) { return parts ? parts->max(flag ? 1.0 : 0.0) > 0 : flag; }
  void report_decomposition();
  void compute_forces();
  void damping_forces();          // state.damping_force, -beta K v at the half-step v (damping ratio > 0)
  void replace_changed_shares();  // in elastic_before, the new K's share of each tet a break changed
  void sweep_elastic_before();    // elastic_before from u, with the gradients now (resume)
  void integrate_stage();
  physics::ContactOutcome touch(physics::Sphere& s);  // the contact on the sphere's inside candidates
  void contact_start_stage();                         // a penalty's first half kick (see contact_stage)
  void contact_stage();
  void break_stage();            // called by the integrator at the end-of-step positions
  double penalty_rate() const;   // k_i / m_i of a penalty contact, 1/s^2 (0: exchange)
  double contact_bound() const;  // what the contact adds to the operator's spectrum at most
  // The largest element eigenvalue (1/s^2) the step dt keeps stable, with the contact's share
  // and the damping (see stable_step).
  double element_limit() const;
  physics::PenaltyLaw penalty_law() const;        // the contact's law for the chosen dt
  void check_stability(std::size_t first_break);  // the tets of breaks first_break.. still within dt's limit
  double broken_tets_omega() const;               // the bound over the tets that hold a broken edge now (0: none)
  // The tets around the edges of breaks first.., each once and in id order (a tet shared by several
  // of them once: its gradient depends on the broken set, not on which break came last). The list
  // is kept between steps, so a step allocates nothing; it holds until the next call.
  const std::vector<std::int64_t>& tets_of_breaks(std::size_t first) const {
    std::vector<std::int64_t>& tets = break_tets_;
    tets.clear();
    for (std::size_t i = first; i < state.break_edge.size(); ++i) {
      const std::int32_t edge = state.break_edge[i];
      for (std::int64_t k = model.edge_facet_begin[edge]; k < model.edge_facet_begin[edge + 1]; ++k)
        tets.push_back(model.edge_facets[k] / 6);
    }
    std::sort(tets.begin(), tets.end());
    tets.erase(std::unique(tets.begin(), tets.end()), tets.end());
    return tets;
  }
  mutable std::vector<std::int64_t> break_tets_;  // tets_of_breaks' list
  std::vector<std::int32_t> my_inside;            // touch's list: this rank's candidates inside the sphere
  void fracture_stage();                          // crack-face collisions
  void observe_stage();
  bool finished();
  // `whole`: every array is whole on every rank (the initial state), so the sample talks to no one.
  void sample_energy(bool whole = false);
  // After a step: the scene's wall-clock interval (or options.checkpoint_every_steps) has passed.
  bool checkpoint_due(double wall_seconds_since_last) const;
  // Writes a checkpoint of the current step into options.out_dir (none if that step has one).
  Status checkpoint();
  physics::Sphere sphere() const;
  void set_sphere(const physics::Sphere& s);
};

}  // namespace pdsfem
