// The simulation: set-up (mesh, model, stable dt, initial state) and the time step as one short
// sequence of named, timed stages. Breaks happen at one fixed point of the step: right after the
// scheme's last drift, at the end-of-step positions, before the force sweep there (which then
// serves the step's last kick with the new gradients, and the next step's first: one sweep, not
// two). The sphere contact and the crack-face collisions follow the last kick.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "integrate/stable_dt.h"
#include "integrate/stepper.h"
#include "io/damping_words.h"
#include "io/mass_split_cache.h"
#include "physics/elastic_force.h"
#include "physics/ordered_sum.h"
#include "simulation/simulation_impl.h"

namespace pdsfem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// What dt can be taken from: a finite, positive omega_max (a degenerate tet or a massless node
// gives neither).
bool finite_frequency(double omega) { return std::isfinite(omega) && omega > 0; }

// Under a penalty contact the glass's elements keep at least this much room (in lambda) above the
// intact bound for the rises breaks cause, at most 4.5% as measured (docs/stability.md).
constexpr double kBreakRoom = 1.1;

// The longest leapfrog step that keeps M - dt C / 2 - dt^2 K / 4 positive definite, the condition
// under which leapfrog with the damping force -C v of the half-step velocity keeps a positive
// energy that never grows (docs/stability.md), for glass elements up to `lambda` (1/s^2), damped
// with C = beta K, and a contact that adds up to `contact` undamped: the positive root of
// (lambda + contact) dt^2 / 4 + beta lambda dt / 2 = 1. Without damping it is 2 / sqrt(lambda +
// contact), the undamped limit.
double stable_step(double lambda, double contact, double beta) {
  const double a = 0.25 * (lambda + contact), b = 0.5 * beta * lambda;
  return 2 / (b + std::sqrt(b * b + 4 * a));
}

// The balanced mass split of the dt bound: from options.cache_dir where a run of this model
// stored it, else balanced here (and stored there, by rank 0 of a run over ranks). A cache that
// cannot be read or written costs the set-up its time, never the run.
integrate::MassSplitBound mass_split(Simulation::Impl& s) {
  const std::string& dir = s.options.cache_dir;
  if (dir.empty()) return integrate::MassSplitBound::balanced(s.model);
  auto event = [&](nlohmann::json e) {
    if (s.options.on_event) s.options.on_event(e);
  };
  const std::string key = io::mass_split_key(s.model, integrate::MassSplitBound::kRounds);
  if (key.empty()) {
    event({{"event", "mass_split_not_stored"}, {"path", dir}, {"reason", "OpenSSL could not hash the model"}});
    return integrate::MassSplitBound::balanced(s.model);
  }
  const std::string path = io::mass_split_path(dir, key);
  std::string rejected;
  if (auto cached = io::load_mass_split(dir, key, static_cast<std::int64_t>(s.model.tets.size()), &rejected)) {
    // Proven a bound of this model, whatever wrote it: each node's shares within its mass, and
    // omega_max the exact evaluation of the stored split (the bits balanced ended with).
    if (cached->split_fits(s.model) && cached->evaluated(s.model) == cached->omega_max()) {
      event({{"event", "mass_split_cached"}, {"path", path}});
      return std::move(*cached);
    }
    rejected = path +
               " holds a split that is not a bound of this model (shares above a node's mass, or another "
               "omega_max)";
  }
  if (!rejected.empty()) event({{"event", "mass_split_rejected"}, {"path", path}, {"reason", rejected}});
  integrate::MassSplitBound bound = integrate::MassSplitBound::balanced(s.model);
  // A bound that is not a finite frequency stops the set-up (choose_dt) and is not kept.
  if (finite_frequency(bound.omega_max()) && (!s.options.ranks || s.options.ranks->rank() == 0)) {
    const Status st = io::store_mass_split(dir, key, bound);
    if (st)
      event({{"event", "mass_split_stored"}, {"path", path}});
    else
      event({{"event", "mass_split_not_stored"}, {"path", path}, {"reason", st.to_string()}});
  }
  return bound;
}

// Chooses dt: the scene's, if it respects the scheme's limit (or the override allows it), or
// safety times the limit (under a penalty contact, no more than the step that leaves the glass
// kBreakRoom beside the contact's share). The limit comes from the balanced mass-split bound of
// omega_max (integrate/mass_split_bound.h), a guaranteed upper bound of the assembled one, and
// the penalty's share.
Status choose_dt(Simulation::Impl& s) {
  integrate::ElementFrequency freq = integrate::element_frequency(s.model);
  s.stability = mass_split(s);
  s.omega_max = s.stability.omega_max();
  if (!finite_frequency(s.omega_max)) {
    char msg[240];
    std::snprintf(msg, sizeof msg,
                  "the dt bound of this mesh is not a finite positive frequency (omega_max = %g rad/s, tet %lld): a "
                  "degenerate tet or a node without mass",
                  s.omega_max, static_cast<long long>(s.stability.tet()));
    return Status::internal(msg);
  }
  s.omega_uniform_split = freq.omega_max;
  s.omega_regular = freq.omega_regular;
  // A penalty contact adds up to contact_bound() to the operator's spectrum (penalty_rate): the
  // limit is that of the glass and the contact together.
  const double omega2 = s.omega_max * s.omega_max;
  s.damping_beta = 2 * damping_ratio(s.scene) / s.omega_max;
  if (s.damping_beta > 0) {
    // Leapfrog only (validate_scene): its limit 2 is inside stable_step.
    s.dt_limit = stable_step(omega2, s.contact_bound(), s.damping_beta);
    if (!s.scene.time.dt) {
      s.dt = s.scene.time.safety * stable_step(omega2, 0, s.damping_beta);
      if (s.contact_bound() > 0)
        s.dt = std::min(s.dt, stable_step(kBreakRoom * omega2, s.contact_bound(), s.damping_beta));
      return Status::ok();
    }
  } else {
    s.dt_limit = s.scheme->stability_limit / std::sqrt(omega2 + s.contact_bound());
  }
  if (!s.scene.time.dt) {
    s.dt = s.scene.time.safety * (s.scheme->stability_limit / s.omega_max);  // engine 0.5's bits
    // With a penalty, dt also leaves the glass room for breaks above its intact bound.
    if (s.contact_bound() > 0)
      s.dt = std::min(s.dt, s.scheme->stability_limit / std::sqrt(kBreakRoom * omega2 + s.contact_bound()));
    return Status::ok();
  }
  s.dt = *s.scene.time.dt;
  if (s.dt > s.dt_limit) {
    if (!s.scene.time.allow_unstable_dt) {
      char msg[320];
      std::snprintf(
          msg, sizeof msg,
          "dt = %.6g s exceeds the stability limit %.6g s of scheme %s on this mesh (omega_max = %.6g rad/s%s%s, "
          "limit omega*dt < %.4f); set time.allow_unstable_dt to run it anyway",
          s.dt, s.dt_limit, s.scheme->name, s.omega_max,
          s.contact_bound() > 0 ? ", with the penalty contact's share" : "",
          s.damping_beta > 0 ? (", shortened by " + damping_words(s.scene)).c_str() : "",
          s.damping_beta > 0 ? s.omega_max * stable_step(omega2, 0, s.damping_beta) : s.scheme->stability_limit);
      return Status::invalid("/time/dt", msg);
    }
    s.dt_override = true;
  }
  return Status::ok();
}

// The fracture stage's settings from the scene (defaults resolved: nucleation radius, crack speed).
physics::FractureSettings fracture_settings(const Scene& scene, const Simulation::Impl& s) {
  physics::FractureSettings f;
  f.fracture_energy = scene.glass.fracture_energy;
  f.shear_fracture_energy = scene.glass.shear_fracture_energy.value_or(0);
  f.release = scene.fracture.release;
  f.compression_test = scene.fracture.compression_test;
  f.tensile_strength = scene.glass.tensile_strength;
  f.weibull_modulus = scene.fracture.weibull_modulus;
  f.interior_strength = scene.glass.interior_strength.value_or(0);
  f.front_reach = scene.fracture.front_reach;
  f.branching = scene.fracture.branching;
  f.branch_ratio = scene.fracture.branch_ratio.value_or(std::numeric_limits<double>::infinity());
  f.closed_faces = scene.fracture.closed_faces;
  f.seed = scene.mesh.seed;
  f.max_crack_speed = scene.fracture.max_crack_speed.value_or(rayleigh_speed(scene.glass));
  f.dt = s.dt;
  f.collision_model = scene.contact.model;
  f.friction = scene.contact.friction;
  f.restitution = scene.contact.glass_restitution;
  f.impact_point = s.impact.impact_point;
  f.nucleation_radius = scene.fracture.nucleation_radius.value_or(scene.mesh.fine_radius);
  return f;
}

}  // namespace

Simulation::Simulation(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Simulation::~Simulation() = default;

Result<std::unique_ptr<Simulation>> Simulation::create(const Scene& given, const SimulationOptions& options) {
  Scene scene = given;
  resolve_auto_fields(scene);
  Status valid = validate_scene(scene);
  if (!valid) return valid;
  auto impl = std::make_unique<Impl>();
  impl->scene = scene;
  impl->options = options;
  if (options.threads > 0) omp_set_num_threads(options.threads);
  impl->threads = omp_get_max_threads();
  const auto t0 = Clock::now();
  Result<Mesh> mesh = build_mesh(scene, &impl->mesh_stats);
  if (!mesh) return mesh.status();
  impl->mesh = std::move(mesh).value();
  impl->model = model::build_model(scene, impl->mesh);
  impl->scheme = &integrate::scheme_table(scene.time.scheme);
  impl->impact = impact_geometry(scene);
  Status dt = choose_dt(*impl);
  if (!dt) return dt;
  impl->contact = std::make_unique<physics::SphereContact>(impl->model, scene.contact.model, scene.impactor.restitution,
                                                           scene.contact.friction, impl->penalty_law());
  if (scene.fracture.enabled)
    impl->fracture = std::make_unique<physics::Fracture>(impl->model, fracture_settings(scene, *impl));
  if (impl->fracture && impl->damping_beta > 0) impl->fracture->record_gradient_changes(true);
  if (options.ranks && options.ranks->size() > 1) {
    if (options.ranks->size() > impl->model.nodes)
      return Status::invalid("ranks", "more ranks (" + std::to_string(options.ranks->size()) + ") than nodes (" +
                                          std::to_string(impl->model.nodes) + ")");
    impl->parts = std::make_unique<parallel::Decomposition>(impl->model, *options.ranks);
    parallel::Decomposition* parts = impl->parts.get();
    impl->contact->own_nodes(parts->node_begin(), parts->node_end(), [parts](double x) { return parts->max(x); });
    if (impl->fracture) {
      Impl* self = impl.get();
      impl->fracture->split_work(
          {parts->rank(), parts->size(), parts->ranges(),
           [parts](std::span<const double> mine, std::vector<double>& all) { parts->fracture_gather(mine, all); },
           [self, parts](const std::vector<std::int32_t>& nodes) {
             parts->share(nodes, self->state.u.data(), self->state.v.data(),
                          parallel::Decomposition::Purpose::kFracture);
           }});
    }
  }
  impl->initialise_state();
  impl->setup_seconds = seconds_since(t0);
  return std::unique_ptr<Simulation>(new Simulation(std::move(impl)));
}

void Simulation::Impl::initialise_state() {
  const std::int64_t n3 = 3 * model.nodes;
  state = sim::State{};
  state.u.assign(n3, 0.0);
  state.v.assign(n3, 0.0);
  state.f.assign(n3, 0.0);
  state.broken.assign(model.edges.size(), 0);
  if (damping_beta > 0) {
    state.damping_force.assign(n3, 0.0), state.damping_work.assign(n3, 0.0);
    elastic_before.assign(n3, 0.0);  // -K u at u = 0
  }
  // The sphere starts touching the top face at the impact point, moving into the plate (-y).
  state.sphere.position = {impact.impact_point[0], impact.impact_point[1] + impact.radius, impact.impact_point[2]};
  state.sphere.velocity = {0, -scene.impactor.velocity, 0};
  state.initial_energy = 0.5 * impact.mass * scene.impactor.velocity * scene.impactor.velocity;
  // The initial state is whole (and zero) on every rank: this sample needs no other rank, so
  // create() makes no collective call and a rank that fails in it cannot leave the others waiting.
  sample_energy(true);
  state.next_sample_time = scene.output.sample_interval;
}

physics::Sphere Simulation::Impl::sphere() const {
  physics::Sphere s{impact.radius, impact.mass, {}, {}};
  for (int i = 0; i < 3; ++i) s.position[i] = state.sphere.position[i], s.velocity[i] = state.sphere.velocity[i];
  return s;
}

void Simulation::Impl::set_sphere(const physics::Sphere& s) {
  for (int i = 0; i < 3; ++i) state.sphere.position[i] = s.position[i], state.sphere.velocity[i] = s.velocity[i];
}

void Simulation::Impl::compute_forces() {
  const auto t0 = Clock::now();
  double* energy = nullptr;
  if (energy_wanted && at_final_positions) {
    tet_energy.resize(model.tets.size());
    energy = tet_energy.data();
  }
  if (parts) {
    physics::elastic_forces_of(model, parts->work(), state.u.data(), state.f.data(), energy);
  } else {
    physics::elastic_forces(model, state.u.data(), state.f.data(), energy);
  }
  tet_energy_ready = energy != nullptr;
  if (damping_beta > 0) damping_forces();  // from the elastic forces alone, before the springs join f
  if (fracture) fracture->add_closure_forces(state.u.data(), state.f.data());
  state.forces_valid = true;
  seconds.forces += seconds_since(t0);
}

// -beta K w at the half-step velocity w = (u_{n+1} - u_n) / dt that the drift used (the glass's
// stiffness only: closed faces' springs and the contact are not damped). K is linear, so
// K w = (K u_{n+1} - K u_n) / dt: the change of the elastic forces since the last sweep, which
// costs a pass over the dofs instead of a second sweep (of v, as the engine did before 0.7.0).
// Deterministic for any thread or rank count: the pass is per dof, and the breaks' corrections
// are the cascade's, the same on every rank, applied in tet order.
void Simulation::Impl::damping_forces() {
  if (fracture && !fracture->gradient_changes().empty()) replace_changed_shares();
  double* before = elastic_before.data();
  double* fd = state.damping_force.data();
  const double* f = state.f.data();
  const std::int64_t begin = parts ? 3 * parts->node_begin() : 0, end = parts ? 3 * parts->node_end() : 3 * model.nodes;
  const double scale = damping_beta / dt;
#pragma omp parallel for schedule(static) if (end - begin > integrate::kParallelDofs)
  for (std::int64_t i = begin; i < end; ++i) {
    fd[i] = scale * (f[i] - before[i]);
    before[i] = f[i];
  }
}

// The kept forces hold K u_n with the K before this step's breaks. Each tet a break changed has its
// share of them replaced by its new gradient's on u_n = u_{n+1} - dt w (to round-off), so that the
// difference damping_forces takes is the new K's, as a sweep of w would give it.
void Simulation::Impl::replace_changed_shares() {
  const std::vector<physics::Fracture::GradientChange>& log = fracture->gradient_changes();
  // A changed tet's ghost nodes need their w: every rank has the same changes, so all exchange.
  if (parts) parts->exchange_ghosts(state.v.data());
  // Each tet's first entry holds the gradient of the last sweep (a tet may change twice).
  change_order.clear();
  for (std::size_t k = 0; k < log.size(); ++k) change_order.emplace_back(log[k].tet, k);
  std::sort(change_order.begin(), change_order.end());  // unique keys: the first entry first, and no scratch
  double* before = elastic_before.data();
  const double* u = state.u.data();
  const double* v = state.v.data();
  std::int64_t last = -1;
  for (const auto& [t, k] : change_order) {
    if (t == last) continue;
    last = t;
    const auto& tet = model.tets[t];
    double u_before[12], f_old[12], f_new[12];
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i) u_before[3 * a + i] = u[3 * tet[a] + i] - dt * v[3 * tet[a] + i];
    physics::tet_nodal_forces(model.material, log[k].before, u_before, f_old);
    physics::tet_nodal_forces(model.material, model.grad[t], u_before, f_new);
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i) before[3 * tet[a] + i] += f_new[3 * a + i] - f_old[3 * a + i];
  }
  fracture->clear_gradient_changes();
}

void Simulation::Impl::sweep_elastic_before() {
  elastic_before.assign(3 * model.nodes, 0.0);
  if (parts)
    physics::elastic_forces_of(model, parts->work(), state.u.data(), elastic_before.data());
  else
    physics::elastic_forces(model, state.u.data(), elastic_before.data());
}

void Simulation::Impl::integrate_stage() {
  integrate::Dofs dofs{state.u.data(), state.v.data(), state.f.data(), &state.forces_valid};
  if (damping_beta > 0) dofs.damping = state.damping_force.data(), dofs.damping_work = state.damping_work.data();
  if (parts) {
    dofs.begin = 3 * parts->node_begin(), dofs.end = 3 * parts->node_end();
    dofs.after_drift = [this] { parts->exchange_ghosts(state.u.data()); };
  }
  integrate::advance(
      *scheme, dt, model, dofs, [this] { compute_forces(); }, &seconds.integrate,
      [this] {
        if (fracture) break_stage();
        at_final_positions = true;
      });
  // The sphere moves freely between contact exchanges.
  for (int i = 0; i < 3; ++i) state.sphere.position[i] += dt * state.sphere.velocity[i];
  state.step += 1;
  state.time = static_cast<double>(state.step) * dt;
}

// The sphere's exchange, or push, on the candidates inside it, in node order. A decomposed run's
// ranks each find their own (u alone decides) and send them with their u and v, and every rank
// then runs the whole list.
physics::ContactOutcome Simulation::Impl::touch(physics::Sphere& s) {
  if (!parts) return contact->apply(state.u.data(), state.v.data(), s, dt);
  contact->prepare(state.u.data(), state.v.data(), s, dt);
  contact->inside(state.u.data(), s, parts->node_begin(), parts->node_end(), my_inside);
  const std::vector<std::int32_t>& inside = parts->share(my_inside, state.u.data(), state.v.data());
  return contact->apply_to(inside, state.u.data(), state.v.data(), s);
}

// A penalty's push is split in two half kicks at the same positions, one after the step (so that
// the velocities a sample or a checkpoint sees are the leapfrog's synchronous ones) and one here,
// before the next step's first kick: together they are the whole push of a leapfrog at those
// positions, and a resumed run recomputes this half from u and the sphere alone.
void Simulation::Impl::contact_start_stage() {
  sphere_vy_at_start = state.sphere.velocity[1];
  if (penalty_rate() == 0) return;
  const auto t0 = Clock::now();
  physics::Sphere s = sphere();
  touch(s);
  set_sphere(s);
  seconds.contact += seconds_since(t0);
}

void Simulation::Impl::contact_stage() {
  const auto t0 = Clock::now();
  physics::Sphere s = sphere();
  const physics::ContactOutcome out = touch(s);
  set_sphere(s);
  state.contact_loss += out.energy_loss;
  contact_stored = out.stored_energy;
  if (out.inside_mass > kPenaltyMassShare * impact.mass && failure) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "step %lld: the particles inside the sphere weigh %.4g of its mass, more than the %.2g the penalty "
                  "contact's stability bound allows for; use \"exchange\" for so light an impactor",
                  static_cast<long long>(state.step), out.inside_mass / impact.mass, kPenaltyMassShare);
    failure = Status(ErrorCode::kUnsupported, msg, "/impactor/contact_law");
  }
  // Force on the glass along the impact direction: the sphere's momentum change over the step.
  state.force_history.push_back(impact.mass * (s.velocity[1] - sphere_vy_at_start) / dt);
  if (out.contacts > 0) {
    if (state.first_contact_time < 0) state.first_contact_time = state.time;
    state.last_contact_time = state.time;
    state.separation_time = -1;
  } else if (state.first_contact_time >= 0 && state.separation_time < 0 && s.velocity[1] > 0) {
    state.separation_time = state.time;
  }
  seconds.contact += seconds_since(t0);
}

// Breaks (Griffith) at the end-of-step positions, inside the integrator (its step number is the
// one the step is completing).
void Simulation::Impl::break_stage() {
  const auto t0 = Clock::now();
  const std::int64_t step = state.step + 1;
  const std::size_t first_break = state.break_edge.size();
  // A decomposed run evaluates each boundary on the rank that owns it, from its own and its ghosts'
  // end-of-step u (current after the drift), and every rank runs the same cascade on the passing
  // ones (docs/parallel.md, "Fracture"): the same breaks and gradients everywhere. The study's
  // colliding faces read every face's u and v, so they still need the whole u.
  if (parts && !fracture->faces_carry()) parts->gather(state.u, 3);
  if (damping_beta > 0) fracture->clear_gradient_changes();  // the log holds this step's breaks' alone
  physics::BreakOutcome b = fracture->break_boundaries(state.u.data(), state.broken, step, state.break_edge);
  state.break_step.resize(state.break_edge.size(), step);
  if (b.breaks > 0) {
    check_stability(first_break);
    state.broken_count += b.breaks;
    state.broken_area += b.area;
    state.fracture_energy += b.surface_energy;
    state.break_loss += b.break_loss;
    state.last_break_time = static_cast<double>(step) * dt;
    state.forces_valid = false;  // the gradients changed
  }
  seconds.fracture += seconds_since(t0);
}

// A break changes its tets' gradients, and with the mass split fixed a tet's element eigenvalue
// can rise; with closed faces carrying, its broken edges' springs join its element. Every such tet
// is checked against the limit dt was chosen for: its trace first, then a Cholesky certificate,
// and an eigensolve only when neither settles it (the eigensolves alone took 2% of a heavily
// cracking run). A tet past it ends the run with an error: dt is never silently unstable.
void Simulation::Impl::check_stability(std::size_t first_break) {
  if (dt_override) return;  // the user chose a dt above the limit
  const double limit = element_limit();
  const std::vector<std::uint8_t>* springs = fracture->faces_carry() ? &state.broken : nullptr;
  double worst = 0;
  std::int64_t worst_tet = -1;
  for (std::int64_t t : tets_of_breaks(first_break)) {
    double lambda = stability.tet_eigenvalue(model, t, springs, true);
    if (!(lambda <= limit)) {
      if (stability.tet_eigenvalue_below(model, t, springs, limit)) continue;  // below the limit: not the worst
      lambda = stability.tet_eigenvalue(model, t, springs);
    }
    if (!std::isfinite(lambda)) lambda = std::numeric_limits<double>::infinity();  // fail loudly on NaN
    if (lambda > worst) worst = lambda, worst_tet = t;
  }
  if (worst > limit && failure) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "step %lld: breaks raised the element bound of tet %lld to omega = %.6g rad/s, above the limit "
                  "%.6g rad/s of dt = %.6g s (scheme %s); rerun with a smaller time.safety%s%s",
                  static_cast<long long>(state.step + 1), static_cast<long long>(worst_tet), std::sqrt(worst),
                  std::sqrt(limit), dt, scheme->name,
                  contact_bound() > 0 ? " or a smaller impactor.penalty_stiffness" : "",
                  damping_beta > 0 ? (" (or a smaller " + damping_words(scene) + ")").c_str() : "");
    // Not kInvalidInput: its exit status 2 is what a refused resume exits with, and the daemon would
    // start such a run afresh instead of recording its failure.
    failure = Status(ErrorCode::kUnsupported, msg, "/time/safety");
  }
}

// The penalty's k_i / m_i (1/s^2): impactor.penalty_stiffness times omega_max^2 of the dt bound, a
// property of the mesh, so a smaller time.safety changes the step and not the contact (0 under
// momentum exchange). The contact adds K_c = sum_i k_i (e_i - e_S)(e_i - e_S)^T (x) n n^T to the
// stiffness, particle i against the sphere S; the largest eigenvalue of M^-1 K_c is r (1 + m_in /
// M), m_in the pushed particles' mass (the rank-one coupling to the sphere). While m_in <=
// kPenaltyMassShare M (checked every step) that is at most contact_bound(), and by Weyl's
// inequality the whole operator stays below (limit / dt)^2 while the glass's elements stay below
// (limit / dt)^2 - contact_bound() (element_limit(), which also covers time.damping), which dt's
// choice and check_stability ensure.
double Simulation::Impl::penalty_rate() const {
  if (scene.impactor.contact_law != ContactLaw::kPenalty) return 0;
  return scene.impactor.penalty_stiffness * omega_max * omega_max;
}

double Simulation::Impl::contact_bound() const { return penalty_rate() * (1 + kPenaltyMassShare); }

// Undamped: (limit / dt)^2 less the contact's share. Damped (leapfrog): the lambda at which
// stable_step(lambda, contact_bound(), beta) is dt, (4 - contact dt^2) / (dt^2 + 2 beta dt).
double Simulation::Impl::element_limit() const {
  if (damping_beta > 0) return (4 - contact_bound() * dt * dt) / (dt * (dt + 2 * damping_beta));
  return std::pow(scheme->stability_limit / dt, 2) - contact_bound();
}

physics::PenaltyLaw Simulation::Impl::penalty_law() const {
  if (penalty_rate() == 0) return {};
  return {penalty_rate(), 0.5 * dt};  // two half kicks a step (contact_start_stage)
}

double Simulation::Impl::broken_tets_omega() const {
  if (!fracture) return 0;
  const std::vector<std::uint8_t>* springs = fracture->faces_carry() ? &state.broken : nullptr;
  return std::sqrt(stability.largest(model, &tets_of_breaks(0), springs).lambda);
}

// Crack-face collisions (closed_faces "collide"), after the sphere contact.
void Simulation::Impl::fracture_stage() {
  const auto t0 = Clock::now();
  // Every rank runs the collisions in face order on the whole v (u is whole since the breaks).
  if (parts && !fracture->faces_carry()) parts->gather(state.v, 3);
  physics::CollisionOutcome c = fracture->collide(state.u.data(), state.v.data());
  state.contact_loss += c.energy_loss;
  seconds.fracture += seconds_since(t0);
}

void Simulation::Impl::gather_state() {
  if (!parts) return;
  parts->gather(state.u, 3);
  parts->gather(state.v, 3);
  parts->gather(state.f, 3);
  if (!state.damping_work.empty()) parts->gather(state.damping_force, 3), parts->gather(state.damping_work, 3);
}

void Simulation::Impl::report_decomposition() {
  if (!parts) return;
  const auto& t = parts->traffic();
  const std::vector<double> mine = {static_cast<double>(parts->node_end() - parts->node_begin()),
                                    static_cast<double>(parts->ghost_nodes()),
                                    static_cast<double>(parts->swept_tets()),
                                    static_cast<double>(t.halo_doubles_sent),
                                    static_cast<double>(t.share_doubles_sent),
                                    static_cast<double>(t.gather_doubles_sent),
                                    static_cast<double>(t.fracture_doubles_sent),
                                    t.halo_seconds,
                                    t.share_seconds,
                                    t.gather_seconds,
                                    t.fracture_seconds};
  std::vector<double> all;
  options.ranks->all_gather(mine, all);
  const char* names[] = {"owned_nodes",           "ghost_nodes",        "swept_tets",
                         "halo_doubles_sent",     "share_doubles_sent", "gather_doubles_sent",
                         "fracture_doubles_sent", "halo_seconds",       "share_seconds",
                         "gather_seconds",        "fracture_seconds"};
  // Broken boundaries whose two particles different ranks own: the crack crosses a cut there.
  std::int64_t cut_breaks = 0;
  for (std::size_t e = 0; e < state.broken.size(); ++e)
    if (state.broken[e] && parts->owner(model.edges[e][0]) != parts->owner(model.edges[e][1])) ++cut_breaks;
  nlohmann::json r = {
      {"ranks", parts->size()}, {"halo_exchanges", t.halo_exchanges},         {"shares", t.shares},
      {"gathers", t.gathers},   {"fracture_exchanges", t.fracture_exchanges}, {"cut_breaks", cut_breaks}};
  for (std::size_t k = 0; k < mine.size(); ++k) {
    nlohmann::json per_rank = nlohmann::json::array();
    for (int q = 0; q < parts->size(); ++q) per_rank.push_back(all[q * mine.size() + k]);
    r[names[k]] = per_rank;
  }
  decomposition_report = r;
}

void Simulation::Impl::sample_energy(bool whole) {
  parallel::Decomposition* parts = whole ? nullptr : this->parts.get();
  const double* v = state.v.data();
  const double* mass = model.mass.data();
  auto kinetic_of = [&](std::int64_t n) {
    const double* vn = v + 3 * n;
    return 0.5 * mass[n] * (vn[0] * vn[0] + vn[1] * vn[1] + vn[2] * vn[2]);
  };
  // A decomposed run adds the same terms in the same order, each from a rank that holds it.
  double kinetic = parts ? parts->sum_over_nodes(kinetic_of) : physics::ordered_sum(model.nodes, kinetic_of);
  const auto& V = state.sphere.velocity;
  double sphere_kinetic = 0.5 * impact.mass * (V[0] * V[0] + V[1] * V[1] + V[2] * V[2]);
  double strain = 0;
  if (parts) {
    const double* u = state.u.data();
    strain = tet_energy_ready
                 ? parts->sum_over_tets([&](std::int64_t t) { return tet_energy[t]; })
                 : parts->sum_over_tets([&](std::int64_t t) { return physics::tet_strain_energy(model, t, u); });
  } else {
    strain = tet_energy_ready ? physics::strain_energy_of(model, tet_energy.data())
                              : physics::strain_energy(model, state.u.data());
  }
  // The potentials the dynamics holds besides the glass's: closed faces' springs, the penalty's.
  if (fracture) strain += fracture->closure_energy(state.u.data(), whole);
  strain += contact_stored;
  double damping_loss = 0;
  if (!state.damping_work.empty()) {
    const double* work = state.damping_work.data();
    auto lost_at = [&](std::int64_t n) { return -(work[3 * n] + work[3 * n + 1] + work[3 * n + 2]); };
    damping_loss = parts ? parts->sum_over_nodes(lost_at) : physics::ordered_sum(model.nodes, lost_at);
  }
  state.energy_history.push_back({state.time, kinetic, sphere_kinetic, strain, state.fracture_energy,
                                  state.contact_loss, state.break_loss, damping_loss});
}

void Simulation::Impl::observe_stage() {
  const auto t0 = Clock::now();
  if (state.time + 0.5 * dt >= state.next_sample_time) {
    sample_energy();
    state.next_sample_time += scene.output.sample_interval;
  }
  seconds.observe += seconds_since(t0);
}

bool Simulation::Impl::finished() {
  if (state.time >= scene.time.end_time * (1 - 1e-12)) {
    stop_reason = "end_time";
    return true;
  }
  if (state.separation_time >= 0) {
    double quiet_since = std::max(state.separation_time, state.last_break_time);
    if (state.time - quiet_since >= scene.time.quiet_time) {
      stop_reason = "quiet";
      return true;
    }
  }
  return false;
}

void Simulation::step() {
  Impl& s = *impl_;
  // observe_stage's test, as it will read after this step.
  s.energy_wanted = static_cast<double>(s.state.step + 1) * s.dt + 0.5 * s.dt >= s.state.next_sample_time;
  s.at_final_positions = false;
  s.tet_energy_ready = false;
  s.contact_start_stage();
  s.integrate_stage();
  s.contact_stage();
  if (s.fracture) s.fracture_stage();
  s.observe_stage();
}

void Simulation::request_stop() { impl_->stop_requested.store(true); }

double Simulation::time() const { return impl_->state.time; }
double Simulation::dt() const { return impl_->dt; }
std::int64_t Simulation::steps() const { return impl_->state.step; }
const Scene& Simulation::scene() const { return impl_->scene; }

}  // namespace pdsfem
