// The state layer, below io and everything else: the plain data a run advances and a checkpoint
// holds. It includes nothing of the engine.
// Everything the next step depends on: the checkpoint writes exactly this (plus the scene) and a
// resumed run continues from it bit for bit. Derived data (the model, contact candidates) is
// rebuilt from the scene and this state.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace pdsfem::sim {

struct SphereState {
  std::array<double, 3> position;  // m, centre
  std::array<double, 3> velocity;  // m/s
};

struct EnergySample {
  double time, kinetic_glass, kinetic_sphere, strain, fracture, contact_loss, break_loss, damping_loss;
};

struct State {
  std::vector<double> u, v, f;  // displacement (m), velocity (m/s), force (N): packed xyz
  bool forces_valid = false;    // f holds the elastic forces of u (with the current breaks)
  SphereState sphere;
  std::int64_t step = 0;
  double time = 0;  // s

  // Fracture. `broken` alone determines the model's gradients: a resume rebuilds the model and calls
  // physics::Fracture::restore(broken) (physics/griffith.h apply_broken_set), whose result does not
  // depend on the order of the breaks, so no order needs replaying. break_step/break_edge are the
  // log of the breaks in the order applied (for the crack-front speed and outputs): save them too,
  // since the result reads them, but nothing in the dynamics depends on them.
  std::vector<std::uint8_t> broken;  // per dual boundary (model edge)
  std::int64_t broken_count = 0;
  double broken_area = 0;                // m^2
  double last_break_time = -1;           // s, -1: none yet
  std::vector<std::int64_t> break_step;  // step of each break, in break order
  std::vector<std::int32_t> break_edge;  // edge id of each break, same order

  // Energy accounts (J) that the dynamics does not hold in u and v.
  double initial_energy = 0;
  double fracture_energy = 0;  // G_c times broken area
  double contact_loss = 0;     // sphere and crack-face collisions
  double break_loss = 0;       // strain energy released by breaks beyond G_c A (physics/fracture.h)
  // Damping of the mesh's highest modes (damping ratio > 0, damping_ratio(scene); empty otherwise): the damping force
  // -beta K v of the last force sweep, which the kicks use until the next one (a checkpoint between
  // them holds it, as it holds f), and the work each dof's damping force has done so far (J; its
  // negated sum is the damping loss). Kept per dof so that every thread and rank count adds the
  // same terms in the same order.
  std::vector<double> damping_force, damping_work;

  // Contact record: raw force on the glass along the impact direction per step (N).
  std::vector<double> force_history;
  double first_contact_time = -1, last_contact_time = -1;
  double separation_time = -1;  // s, when the sphere last left the glass moving away; -1 in contact
  std::vector<EnergySample> energy_history;
  double next_sample_time = 0;
};

}  // namespace pdsfem::sim
