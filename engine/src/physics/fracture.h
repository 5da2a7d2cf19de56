// The fracture stage: which boundaries break this step (griffith.h), in which order, and the
// collisions of the two particles of every broken boundary whose gap has closed.
//
// Criterion (docs/fracture.md). No boundary in compression breaks (opening [u].S > 0 and, by
// default, tensile normal stress). The release that must reach G_c A is, by default, that of the
// jump's part along the largest principal direction m of the boundary's averaged stress,
// ([u].m) m: glass opens against its largest tension and shear alone does not break it (or, with
// ReleaseMode::kModeI, along the boundary's own normal); the whole release dW must reach it as
// well, so that no break creates energy. With shear_fracture_energy G_IIc, the mixed-mode rule
// dW_I / G_c + (dW - dW_I) / G_IIc must reach A instead (and dW still G_c A).
//   Crack front: the intact boundaries that share a tet with a broken one. They grow by the
//   energy condition once a crack running at max_crack_speed from a broken neighbour could have
//   reached them (midpoint distance / speed after it broke; at least the next step).
//   Nucleation: any other intact boundary within nucleation_radius of the impact point breaks only
//   when its normal stress averaged over the tets round it, sum_t a_t n.sigma_t.n / A, reaches its
//   tensile strength as well (the coupled criterion of finite fracture mechanics): tensile_strength,
//   or interior_strength where its facet reaches neither free face (glass's flaws are on its
//   surface), each optionally spread by the Weibull draw. It is checked
//   every step: a tet whose bound on the largest principal stress is below the weakest strength
//   of its boundaries cannot start a crack (tensile_stress_may_reach), so only the boundaries of
//   the other tets are evaluated; the filter is exact (the same breaks as evaluating every
//   boundary, tested). The filter is the step's shared stress pass: it books every tet of the
//   nucleation region in the stress cache, which the candidates then read.
//
// Order. The candidates that pass break one at a time, largest ratio first (dW_I / (G_c A), the
// mixed-mode rule's sum, or dW / (G_c A) for the total release; ties by boundary id). After each
// break the passing candidates that share a tet with it are re-evaluated with the new gradients
// and re-ordered, or dropped when they no longer pass. A boundary that passes only because of a break in this step
// waits at least until the next step (it is on the front then). Evaluation is parallel and writes
// one value per candidate; the decisions are serial: same inputs, same breaks, for any thread count.
//
// Ledger. A break removes exactly dW of strain energy (frozen displacements). G_c A of it goes to
// the fracture account; the rest, dW - G_c A >= 0, is the discrete break's loss (break_loss).
//
// Collisions. Across broken boundary (a, b) with reference normal n (from a to b): when the gap
// (u_b - u_a).n <= 0 and the particles approach ((v_b - v_a).n < 0), they exchange momentum as the
// sphere and a particle do (momentum_exchange.h) with restitution e_gls, boundaries in increasing id.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "model/model.h"
#include "pdsfem/scene.h"
#include "physics/griffith.h"

namespace pdsfem::physics {

struct FractureSettings {
  double fracture_energy = 7.8125;  // G_c, J/m^2 of broken boundary area
  // G_IIc (J/m^2) of the mixed-mode rule G_I / G_c + (dW - G_I) / G_IIc >= 1, where G_I is the
  // release's opening part (kPrincipal, kModeI); 0: the shear modes never count.
  double shear_fracture_energy = 0;
  ReleaseMode release = ReleaseMode::kPrincipal;
  CompressionTest compression_test = CompressionTest::kNormalStress;
  double tensile_strength = 0;  // Pa, median strength of nucleating boundaries; 0: energy alone
  double weibull_modulus = 0;   // 0: every boundary has tensile_strength
  // Pa, the median strength of nucleating boundaries whose facet reaches no free face (both nodes
  // on the top y = Y or both on the chipping wall z = Z); 0: tensile_strength there too.
  double interior_strength = 0;
  FrontReach front_reach = FrontReach::kEdge;
  // Breaks refused for branching a crack within a cell (scene.h Branching), unless their criterion
  // ratio reaches branch_ratio.
  Branching branching = Branching::kFree;
  double branch_ratio = std::numeric_limits<double>::infinity();
  ClosedFaces closed_faces = ClosedFaces::kCarry;
  std::uint64_t seed = 1;      // of the Weibull strengths
  double max_crack_speed = 0;  // m/s; 0: no limit beyond one ring of boundaries per step
  double dt = 0;               // s, the run's time step (for max_crack_speed)
  ContactModel collision_model = ContactModel::kFrictionless;
  double friction = 0;       // mu of the Coulomb crack-face model
  double restitution = 1.0;  // e_gls
  // Cracks may start away from existing ones only within this distance (m) of `impact_point`.
  std::array<double, 3> impact_point = {0, 0, 0};
  double nucleation_radius = std::numeric_limits<double>::infinity();
  // Test switch: evaluate every nucleating boundary exactly each step instead of filtering by the
  // tets' stress bound (the filter must give the same breaks).
  bool unfiltered_nucleation = false;
  // Test switch: evaluate every candidate's release instead of skipping those whose tets hold
  // less strain energy than G_c A (release_upper_bound; must give the same breaks).
  bool unbounded_release = false;
};

struct BreakOutcome {
  std::int64_t breaks = 0;
  double area = 0;                // m^2 broken this call
  double surface_energy = 0;      // J, G_c times that area
  double break_loss = 0;          // J, released strain energy beyond G_c A
  std::int64_t evaluated = 0;     // boundary evaluations (candidates plus re-evaluations)
  std::int64_t nucleating = 0;    // of them, boundaries evaluated as nucleation candidates
  std::int64_t flagged_tets = 0;  // tets past the nucleation filter
  std::int64_t bounded = 0;       // candidates the release bound settled without their release
  std::int64_t closing = 0;       // candidates opening_sign refused before their tets were read
};

struct CollisionOutcome {
  std::int64_t collisions = 0;
  double energy_loss = 0;  // J
};

class Fracture {
 public:
  Fracture(model::Model& m, const FractureSettings& settings);

  // Rebuilds everything derived from the broken flags and the break log (gradients of the tets
  // around broken edges, the front and when each of its boundaries may break, the collision
  // list): call once after the model is built, with the state's flags and log. Without a log every
  // front boundary may break at once.
  void restore(const std::vector<std::uint8_t>& broken, const std::vector<std::int64_t>& break_step = {},
               const std::vector<std::int32_t>& break_edge = {});

  // Decides and applies this step's breaks: sets broken[edge], updates the model's gradients and
  // appends each broken edge id to `order` in the order applied.
  BreakOutcome break_boundaries(const double* u, std::vector<std::uint8_t>& broken, std::int64_t step,
                                std::vector<std::int32_t>& order);

  // Crack-face collisions; changes v only. None with ClosedFaces::kCarry.
  CollisionOutcome collide(const double* u, double* v) const;

  // ClosedFaces::kCarry: each broken boundary (a, b) whose normal gap g = (u_b - u_a).n is negative
  // pushes its particles apart with the normal stiffness k_n it had intact (edge_normal_stiffness):
  // force -k_n g n on b and +k_n g n on a, the gradient of the energy k_n g^2 / 2. Adds to f in
  // increasing edge id (the same bits for any thread count) and returns how many faces are closed.
  std::int64_t add_closure_forces(const double* u, double* f) const;
  // The closed faces' energy, sum of k_n g^2 / 2 (J): strain energy for the ledger. Over ranks,
  // unless u is whole on every rank, a collective: each face's gap comes from the owner of its
  // boundary, and every rank adds the same terms in face order.
  double closure_energy(const double* u, bool u_whole = false);
  bool faces_carry() const { return settings_.closed_faces == ClosedFaces::kCarry; }

  // A run over ranks (docs/parallel.md, "Fracture"). A rank evaluates the boundaries it owns, those
  // whose lower node it owns: every tet of such a boundary holds that node, so the rank sweeps it
  // and its own and its ghosts' displacements, current after each drift, are all the boundary
  // needs. Its stress pass covers the nucleation tets that hold a boundary it owns. The passing
  // boundaries then travel to every rank (`all_gather`: every rank's values, concatenated in rank
  // order), each rank sends the displacements of the nodes it owns among their tets' nodes to all
  // (`share_nodes`, a collective), and every rank runs the same cascade on the same numbers: the
  // threaded run's breaks, applied everywhere. BreakOutcome's counts are then this rank's work.
  struct WorkSplit {
    int rank = 0, size = 1;
    std::vector<std::int64_t> node_range;  // rank r owns nodes [node_range[r], node_range[r + 1])
    std::function<void(std::span<const double>, std::vector<double>&)> all_gather;
    std::function<void(const std::vector<std::int32_t>&)> share_nodes;  // sorted nodes this rank owns
  };
  void split_work(WorkSplit split);

  // With recording on, every break appends the gradients its tets had before it changed them, in
  // the order the cascade changes them (a tet changed twice appears twice; its first entry holds
  // the gradient it had before the first), until the caller clears the log. The damped run's K v
  // from the change of K u needs the new K on the previous sweep's u (simulation.cpp).
  struct GradientChange {
    std::int64_t tet;
    model::TetGradient before;
  };
  void record_gradient_changes(bool on) { recording_gradients_ = on; }
  const std::vector<GradientChange>& gradient_changes() const { return gradient_log_; }
  void clear_gradient_changes() { gradient_log_.clear(); }

  std::int64_t front_size() const { return static_cast<std::int64_t>(front_.size()); }
  // The crack front's boundaries in the order they are kept (for the tests of its bookkeeping).
  const std::vector<std::int32_t>& front() const { return front_; }
  std::size_t front_sorted_size() const { return front_sorted_; }  // front()'s sorted prefix
  // The most candidates one evaluation batch has held after the opening's sign dropped the closing
  // ones, and the most tets one stress-cache batch computed, since construction: what decides
  // whether the parallel loops ran (for the determinism tests).
  std::int64_t largest_candidate_batch() const { return largest_batch_; }
  std::int64_t largest_wanted_batch() const { return stresses_.largest_wanted_batch(); }
  // Tets of the nucleation region: the step's shared stress pass covers them all.
  std::int64_t nucleation_tet_count() const { return static_cast<std::int64_t>(nucleation_tets_.size()); }
  // Tensile strength of a boundary (Pa): tensile_strength, or interior_strength where its facet
  // reaches no free face, times its Weibull draw where there is one.
  double strength(std::int32_t edge) const { return strength_.empty() ? settings_.tensile_strength : strength_[edge]; }

 private:
  struct Pending {
    double ratio;     // dW_I / (G_c A) (or dW / (G_c A)); < 1 does not pass
    double released;  // J, the whole release dW
    std::int32_t edge;
    bool nucleating;  // evaluated as a nucleation (not a crack-front) candidate
  };
  struct QueueEntry {
    double ratio;
    std::int32_t edge;
    std::uint32_t version;
  };
  struct BrokenFace {
    std::int32_t edge;
    std::array<double, 3> normal;
  };
  void collect_front_candidates(const double* u, const std::vector<std::uint8_t>& broken, std::int64_t step,
                                std::vector<Pending>& out, BreakOutcome& outcome);
  void collect_nucleation_candidates(const double* u, const std::vector<std::uint8_t>& broken,
                                     std::vector<Pending>& out, BreakOutcome& outcome);
  // Evaluates candidates_ from this step's stress cache, appends those that pass and counts the
  // shortcuts taken (BreakOutcome::bounded, closing).
  void evaluate_candidates(const double* u, bool nucleating, std::vector<Pending>& out, BreakOutcome& outcome);
  void build_nucleation_region();
  // Whether this rank evaluates the boundary (all of them in a run on one rank).
  bool owns(std::int32_t edge) const {
    const std::int64_t a = m_.edges[edge][0];
    return split_.size <= 1 || (split_.node_range[split_.rank] <= a && a < split_.node_range[split_.rank + 1]);
  }
  int owner(std::int32_t edge) const;
  // Over ranks: every rank's passing boundaries into passing_, and the displacements of their
  // tets' nodes from their owners, for the cascade's re-evaluations.
  void share_passing();
  // Whether breaking `edge` would branch a crack within one of its tets, as settings_.branching
  // defines it (false under Branching::kFree).
  bool branches_in_a_cell(std::int32_t edge, const std::vector<std::uint8_t>& broken) const;
  bool filters_nucleation() const { return settings_.tensile_strength > 0 && !settings_.unfiltered_nucleation; }
  // Books the stress of every tet of the nucleation region and sets its tet_flag_.
  void flag_nucleation_tets(const double* u);
  void apply_break(std::int32_t edge, std::vector<std::uint8_t>& broken, std::int64_t step, const double* u);
  // Whether evaluate() would refuse the boundary for not opening, for a compressive normal stress
  // (CompressionTest::kNormalStress) or, nucleating, for its normal stress below its strength:
  // decided from those terms alone (the same bits as the release's).
  // `open`: opening_sign has proven the opening positive.
  bool rejected_cheaply(const double* u, std::int32_t edge, bool nucleating, bool open) const;
  void prefetch_boundary(std::int32_t edge) const;  // a cache hint, no effect on any value
  // Drops from candidates_ the boundaries whose opening opening_sign proves <= 0 (evaluate()
  // refuses them), before any of their tets is booked; opening_proven_ keeps, per remaining
  // candidate, whether it proved the opening positive.
  // Returns how many it dropped.
  std::int64_t drop_closing_candidates(const double* u);
  // The release of one boundary from this step's stresses (computing its tets' if not yet booked).
  BoundaryRelease boundary_release_now(std::int32_t edge, const double* u);
  // Puts the intact boundaries sharing a tet with `edge` on the front and lowers their ready step.
  void add_neighbours_to_front(std::int32_t edge, const std::vector<std::uint8_t>& broken, std::int64_t step);
  // The criterion's ratio (>= 1 passes; -1 in compression or below strength) and the release.
  Pending evaluate(const BoundaryRelease& release, std::int32_t edge, bool nucleating, const double* u) const;

  model::Model& m_;
  FractureSettings settings_;
  // Intact boundaries next to broken ones, by edge id up to front_sorted_ and in the order they
  // joined after it. Any order gives the same breaks; edge order reads the tets in memory order.
  std::vector<std::int32_t> front_;
  std::size_t front_sorted_ = 0;
  std::vector<std::int32_t> front_merged_;  // scratch
  std::vector<std::uint8_t> in_front_;      // per edge
  std::vector<BrokenFace> faces_;           // broken boundaries, sorted by edge id
  std::vector<BrokenFace> faces_merged_;    // scratch: faces_ with a step's new faces merged in
  std::vector<double> strength_;            // per edge, Pa (empty: uniform)
  // Step from which each front boundary may break (INT64_MAX: no broken neighbour yet).
  std::vector<std::int64_t> ready_step_;
  std::vector<std::uint8_t> nucleable_;        // per edge: within nucleation_radius
  std::vector<std::int64_t> nucleation_tets_;  // tets holding a nucleable edge, increasing
  std::vector<std::uint8_t> in_pass_;          // per edge: every tet of it is in nucleation_tets_
  std::vector<double> nucleation_threshold_;   // per such tet: weakest strength of its nucleable edges
  std::vector<std::uint8_t> tet_flag_;         // per such tet: past the filter this step
  std::vector<std::int32_t> candidates_;       // scratch
  std::vector<std::int8_t> opening_proven_;    // scratch, per candidate: opening_sign's answer
  TetStressCache stresses_;                    // this step's tet stresses
  // The break queue's buffers (break_boundaries), kept to allocate nothing per step.
  std::vector<Pending> passing_, pending_, results_;
  std::vector<QueueEntry> queue_;
  std::vector<std::int32_t> pending_slot_;  // per edge: its place in pending_, -1 when not pending
  std::vector<std::uint32_t> version_;      // per edge: the version of its valid queue entry
  std::vector<std::int32_t> neighbours_;
  std::vector<ReleaseBoundTerms> bound_terms_;            // per edge, for release_upper_bound
  std::vector<std::int64_t> node_tet_begin_, node_tets_;  // tets around each node (FrontReach::kNodes)
  std::vector<std::uint8_t> taken_;                       // per edge: a candidate of this collection (cleared after it)
  struct alignas(64) ThreadList {  // a cache line of its own: its end pointer moves with every push
    std::vector<std::int32_t> ids;
  };
  std::vector<ThreadList> collected_;  // per thread: its share of a parallel collection
  std::int64_t largest_batch_ = 0;
  WorkSplit split_;
  std::vector<std::int32_t> shared_nodes_;  // scratch (share_passing)
  bool recording_gradients_ = false;
  std::vector<GradientChange> gradient_log_;
  // Scratch of the gathers over ranks (share_passing, closure_energy), kept so that a step allocates
  // only where one outgrows it.
  std::vector<double> gather_send_, gather_recv_;
  std::vector<int> face_owners_;
  std::vector<std::size_t> rank_starts_;
};

// The crack front seen from a point: at each sample time, the largest distance from `origin` of the
// midpoint of a boundary broken by then. `break_step` and `break_edge` are the break log.
struct CrackFront {
  std::vector<double> time, distance;  // s, m
  double max_speed = 0;                // m/s: largest (d(t + window) - d(t)) / window over samples
  double window = 0;                   // s
};
// Breaks of the log that had no broken neighbour (a boundary sharing a tet) when they happened: the
// cracks that started rather than grew, in the log's order, and how many there were.
std::vector<std::int32_t> nucleated_edges(const model::Model& m, const std::vector<std::int32_t>& break_edge);
std::int64_t count_nucleations(const model::Model& m, const std::vector<std::int32_t>& break_edge);

CrackFront crack_front(const model::Model& m, const std::vector<std::int64_t>& break_step,
                       const std::vector<std::int32_t>& break_edge, double dt, const std::array<double, 3>& origin,
                       double sample_interval, double window);

}  // namespace pdsfem::physics
