// Rigid sphere against the glass particles, by momentum exchange with restitution (pdsfem-notes.md
// section 3, the study's Eqs. 12-13 with the sign of Eq. 12 corrected) or by a penalty force on
// every particle inside the sphere (docs/fracture.md section 22). Only candidates near the
// sphere are tested; the candidate list is a proven superset of the particles that can touch the
// sphere until it expires, so when it is rebuilt does not change any result.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "model/model.h"
#include "pdsfem/scene.h"

namespace pdsfem::physics {

struct Sphere {
  double radius, mass;
  double position[3], velocity[3];
};

struct ContactOutcome {
  int contacts = 0;          // exchanges (or pushed particles) this call
  double energy_loss = 0;    // J, kinetic energy removed by the exchanges (>= 0 up to round-off)
  double stored_energy = 0;  // J, the penalty's potential sum 1/2 k_i depth_i^2 at this call's u
  double inside_mass = 0;    // kg, the pushed particles' mass (penalty)
};

// The penalty law: each particle inside the sphere, at depth R - |x - c|, feels k_i depth along the
// outward normal, with k_i / m_i = rate (1/s^2), applied as an impulse over dt per call (the
// simulation calls it with half its step, twice at the same positions: see contact_stage). The
// sphere takes the whole reaction. rate 0: momentum exchange.
struct PenaltyLaw {
  double rate = 0, dt = 0;
};

class SphereContact {
 public:
  // friction: mu of ContactModel::kCoulomb (momentum_exchange.h).
  SphereContact(const model::Model& m, ContactModel kind, double restitution, double friction = 0,
                PenaltyLaw penalty = {});

  // Rebuilds the candidate list when it has expired and returns it: the nodes whose u and v the
  // next apply() reads. apply() calls it itself when the caller has not.
  const std::vector<std::int32_t>& prepare(const double* u, const double* v, const Sphere& sphere, double dt);
  // Exchanges momentum between the sphere and every approaching particle inside it (or pushes
  // every particle inside it), in node order.
  ContactOutcome apply(const double* u, double* v, Sphere& sphere, double dt);

  // A run over ranks: the prepared candidates among nodes [begin, end) that lie inside the sphere
  // (apply()'s own test, on u alone), into `nodes` (the caller's, kept from step to step), and the
  // exchange over such a list, every rank's merged in node order. Candidates outside the sphere
  // take no part in apply(), so apply_to on the inside ones gives apply()'s bits.
  void inside(const double* u, const Sphere& sphere, std::int64_t begin, std::int64_t end,
              std::vector<std::int32_t>& nodes) const;
  ContactOutcome apply_to(const std::vector<std::int32_t>& nodes, const double* u, double* v, Sphere& sphere);

  // A rank of a decomposed run: a rebuild's largest |u| and |v| are taken over the nodes it owns,
  // [begin, end), and then over the ranks, so every rank builds the same list.
  void own_nodes(std::int64_t begin, std::int64_t end, std::function<double(double)> max_over_ranks);

  // The penalty's potential sum 1/2 k_i depth_i^2 at u, over every node (0 under exchange).
  double potential(const double* u, const Sphere& sphere) const;

  std::int64_t candidate_count() const { return static_cast<std::int64_t>(candidates_.size()); }

 private:
  void rebuild(const double* u, const double* v, const Sphere& sphere, double dt);
  void exchange(std::int64_t node, const double normal[3], double* v, Sphere& sphere, ContactOutcome& out) const;
  void push(std::int64_t node, const double normal[3], double depth, double* v, Sphere& sphere,
            ContactOutcome& out) const;

  const model::Model& m_;
  ContactModel kind_;
  double restitution_;
  double friction_;
  PenaltyLaw penalty_;
  // Uniform grid of reference positions: nodes of cell c are cell_nodes_[cell_begin_[c] .. c+1).
  double cell_size_;
  int cells_[3];
  std::vector<std::int64_t> cell_begin_;
  std::vector<std::int32_t> cell_nodes_;
  std::vector<std::int32_t> candidates_;
  std::int64_t steps_left_ = 0;  // the candidate list is valid for this many more calls
  bool prepared_ = false;        // prepare() ran for the coming apply()
  std::int64_t own_begin_ = 0, own_end_ = -1;
  std::function<double(double)> max_over_ranks_;
};

}  // namespace pdsfem::physics
