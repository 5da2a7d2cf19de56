// The fracture stage: which boundaries break this step (Griffith, griffith.h), in which order, and
// the collisions of the two particles of every broken boundary whose gap has closed.
//
// Candidates. Every step, the crack front: the intact boundaries that share a tet with a broken
// one. Every `full_scan_interval` steps (steps divisible by it), every intact boundary, so a crack
// can start anywhere. Evaluation is parallel and writes one value per candidate; the decisions are
// then serial.
//
// Order. The candidates that pass (not in compression, griffith.h, and dW >= G_c A) break one at a time, largest
// dW / (G_c A) first, ties by boundary id. After each break the passing candidates that share a
// tet with it are re-evaluated with the new gradients and re-ordered, or dropped when they no
// longer pass. A boundary that passes only because of a break in this step waits for the next step
// (it is on the front then): within one step a crack advances by at most one ring of boundaries,
// and how fast it runs is left to the dynamics. Same inputs, same breaks, for any thread count.
//
// Ledger. A break removes exactly dW of strain energy (frozen displacements). G_c A of it goes to
// the fracture account; the rest, dW - G_c A >= 0, is the discrete break's loss (break_loss).
//
// Collisions. Across broken boundary (a, b) with reference normal n (from a to b): when the gap
// (u_b - u_a).n <= 0 and the particles approach ((v_b - v_a).n < 0), they exchange momentum as the
// sphere and a particle do (sphere_contact.h: the whole relative velocity for the paper's model, its
// normal part for the frictionless one) with restitution e_gls, boundaries in increasing id.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "model/model.h"
#include "pdsfem/scene.h"
#include "physics/griffith.h"

namespace pdsfem::physics {

struct FractureSettings {
  double fracture_energy = 7.8125;  // G_c, J/m^2 of broken boundary area
  int full_scan_interval = 50;      // steps; 0 or less: never (only the front)
  ContactModel collision_model = ContactModel::kPaper;
  double restitution = 1.0;  // e_gls
  // Cracks may start away from existing ones only within this distance (m) of `impact_point`.
  std::array<double, 3> impact_point = {0, 0, 0};
  double nucleation_radius = std::numeric_limits<double>::infinity();
  CompressionTest compression_test = CompressionTest::kNormalStress;
};

struct BreakOutcome {
  std::int64_t breaks = 0;
  double area = 0;             // m^2 broken this call
  double surface_energy = 0;   // J, G_c times that area
  double break_loss = 0;       // J, released strain energy beyond G_c A
  std::int64_t evaluated = 0;  // boundary evaluations (candidates plus re-evaluations)
  bool full_scan = false;
};

struct CollisionOutcome {
  std::int64_t collisions = 0;
  double energy_loss = 0;  // J
};

class Fracture {
 public:
  Fracture(model::Model& m, const FractureSettings& settings);

  // Rebuilds everything derived from the broken flags (gradients of the tets around broken edges,
  // the front, the collision list): call once after the model is built, with the state's flags.
  void restore(const std::vector<std::uint8_t>& broken);

  // Decides and applies this step's breaks: sets broken[edge], updates the model's gradients and
  // appends each broken edge id to `order` in the order applied.
  BreakOutcome break_boundaries(const double* u, std::vector<std::uint8_t>& broken, std::int64_t step,
                                std::vector<std::int32_t>& order);

  // Crack-face collisions; changes v only.
  CollisionOutcome collide(const double* u, double* v) const;

  std::int64_t front_size() const { return static_cast<std::int64_t>(front_.size()); }

 private:
  struct Pending;
  struct BrokenFace {
    std::int32_t edge;
    std::array<double, 3> normal;
  };
  void collect_front_candidates(const double* u, const std::vector<std::uint8_t>& broken, std::vector<Pending>& out);
  void collect_full_scan(const double* u, const std::vector<std::uint8_t>& broken, std::vector<Pending>& out);
  // Whether a boundary away from every crack may break: within nucleation_radius of the impact.
  bool may_nucleate(std::int32_t edge) const;
  void apply_break(std::int32_t edge, std::vector<std::uint8_t>& broken);
  void add_neighbours_to_front(std::int32_t edge, const std::vector<std::uint8_t>& broken);
  // dW / (G_c A) of a boundary that is not in compression, else -1 (never passes).
  double ratio(const BoundaryRelease& release, std::int32_t edge) const;

  model::Model& m_;
  FractureSettings settings_;
  std::vector<std::int32_t> front_;     // intact boundaries next to broken ones (any order)
  std::vector<std::uint8_t> in_front_;  // per edge
  std::vector<BrokenFace> faces_;       // broken boundaries, sorted by edge id
  std::vector<BoundaryRelease> scan_;   // full-scan buffer, per edge
};

// The crack front seen from a point: at each sample time, the largest distance from `origin` of the
// midpoint of a boundary broken by then. `break_step` and `break_edge` are the break log.
struct CrackFront {
  std::vector<double> time, distance;  // s, m
  double max_speed = 0;                // m/s: largest (d(t + window) - d(t)) / window over samples
  double window = 0;                   // s
};
CrackFront crack_front(const model::Model& m, const std::vector<std::int64_t>& break_step,
                       const std::vector<std::int32_t>& break_edge, double dt, const std::array<double, 3>& origin,
                       double sample_interval, double window);

}  // namespace pdsfem::physics
