// Candidate selection, ordered breaking and crack-face collisions; the contract is in fracture.h.
#include "physics/fracture.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "model/node_owner.h"
#include "pdsfem/scratch.h"
#include "physics/griffith.h"
#include "physics/momentum_exchange.h"

namespace pdsfem::physics {

namespace {

// Below this many candidates a parallel loop costs more than it saves.
constexpr std::int64_t kParallelCandidates = 2048;
constexpr std::int64_t kParallelCollection = 16384;  // nucleation tets: fewer are collected on one thread
// Candidates ahead whose memory the evaluation loop requests: about a latency's worth of work.
constexpr std::int64_t kPrefetchAhead = 8;
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::array<double, 3> midpoint(const model::Model& m, std::int32_t edge) {
  std::array<double, 3> mid;
  for (int i = 0; i < 3; ++i)
    mid[i] = 0.5 * (m.position[3 * m.edges[edge][0] + i] + m.position[3 * m.edges[edge][1] + i]);
  return mid;
}

// Whether boundary `edge`'s dual facet reaches a free face, where glass keeps its flaws: both its
// nodes on the top face y = Y, or both on the chipping wall z = Z. A segment between two points of
// a face of the box lies in that face, so the edge is a face edge and its facet meets the face.
bool reaches_free_face(const model::Model& m, std::int32_t edge) {
  const double* a = &m.position[3 * m.edges[edge][0]];
  const double* b = &m.position[3 * m.edges[edge][1]];
  for (int axis : {1, 2}) {
    const double tol = 1e-9 * m.box[axis];
    if (std::abs(a[axis] - m.box[axis]) <= tol && std::abs(b[axis] - m.box[axis]) <= tol) return true;
  }
  return false;
}

}  // namespace

Fracture::Fracture(model::Model& m, const FractureSettings& settings) : m_(m), settings_(settings) {
  const std::size_t edges = m.edges.size();
  in_front_.assign(edges, 0);
  ready_step_.assign(edges, kNever);
  pending_slot_.assign(edges, -1);
  version_.assign(edges, 0);
  const bool weibull = settings_.weibull_modulus > 0 && settings_.tensile_strength > 0;
  const bool stronger_inside = settings_.interior_strength > 0 && settings_.tensile_strength > 0 &&
                               settings_.interior_strength != settings_.tensile_strength;
  if (weibull || stronger_inside) {
    strength_.resize(edges);
    for (std::size_t e = 0; e < edges; ++e) {
      const double median = stronger_inside && !reaches_free_face(m, static_cast<std::int32_t>(e))
                                ? settings_.interior_strength
                                : settings_.tensile_strength;
      // The Weibull factor of boundary (a, b) from a hash of the seed and its node ids: the same
      // draw for the same mesh, whatever the order of evaluation (1 without a spread: exact).
      double factor = 1;
      if (weibull) {
        const std::uint64_t key = static_cast<std::uint64_t>(static_cast<std::uint32_t>(m.edges[e][0])) << 32 |
                                  static_cast<std::uint32_t>(m.edges[e][1]);
        const double q = (static_cast<double>(splitmix64(settings_.seed ^ splitmix64(key)) >> 11) + 0.5) * 0x1p-53;
        factor = std::pow(-std::log1p(-q) / std::log(2.0), 1 / settings_.weibull_modulus);
      }
      strength_[e] = median * factor;
    }
  }
  build_nucleation_region();
  bound_terms_ = release_bound_terms(m);
  if (settings_.front_reach == FrontReach::kNodes) {
    node_tet_begin_.assign(m.nodes + 1, 0);
    for (const auto& tet : m.tets)
      for (std::int32_t n : tet) ++node_tet_begin_[n + 1];
    for (std::int64_t n = 0; n < m.nodes; ++n) node_tet_begin_[n + 1] += node_tet_begin_[n];
    node_tets_.resize(node_tet_begin_.back());
    std::vector<std::int64_t> fill(node_tet_begin_.begin(), node_tet_begin_.end() - 1);
    for (std::int64_t t = 0; t < static_cast<std::int64_t>(m.tets.size()); ++t)
      for (std::int32_t n : m.tets[t]) node_tets_[fill[n]++] = t;
  }
}

void Fracture::build_nucleation_region() {
  const std::int32_t edges = static_cast<std::int32_t>(m_.edges.size());
  nucleable_.assign(edges, 0);
  const double r2 = settings_.nucleation_radius * settings_.nucleation_radius;
  for (std::int32_t e = 0; e < edges; ++e) {
    const auto mid = midpoint(m_, e);
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (mid[i] - settings_.impact_point[i]) * (mid[i] - settings_.impact_point[i]);
    nucleable_[e] = d2 <= r2;
  }
  nucleation_tets_.clear();
  nucleation_threshold_.clear();
  const std::int64_t tets = static_cast<std::int64_t>(m_.tets.size());
  for (std::int64_t t = 0; t < tets; ++t) {
    // The threshold is the weakest of all the tet's nucleable boundaries, as on one rank, so a tet
    // has the same flag on every rank that covers it.
    double weakest = std::numeric_limits<double>::infinity();
    bool owned = false;
    for (int k = 0; k < 6; ++k) {
      const std::int32_t id = m_.tet_edge[6 * t + k];
      if (nucleable_[id]) weakest = std::min(weakest, strength(id)), owned = owned || owns(id);
    }
    if (!owned) continue;
    nucleation_tets_.push_back(t);
    nucleation_threshold_.push_back(weakest);
  }
  tet_flag_.assign(nucleation_tets_.size(), 0);
  taken_.assign(edges, 0);
  // The boundaries whose tets the step's stress pass books, every one: their candidates need not
  // book them again.
  std::vector<std::uint8_t> tet_in_pass(m_.tets.size(), 0);
  for (std::int64_t t : nucleation_tets_) tet_in_pass[t] = 1;
  in_pass_.assign(edges, 1);
  for (std::int32_t e = 0; e < edges; ++e)
    for (std::int64_t k = m_.edge_facet_begin[e]; k < m_.edge_facet_begin[e + 1]; ++k)
      in_pass_[e] = in_pass_[e] && tet_in_pass[m_.edge_facets[k] / 6];
}

Fracture::Pending Fracture::evaluate(const BoundaryRelease& r, std::int32_t edge, bool nucleating,
                                     const double* u) const {
  Pending p{-1, r.released, edge, nucleating};
  if (r.opening <= 0) return p;
  if (settings_.compression_test == CompressionTest::kNormalStress && r.tension <= 0) return p;
  const double area = m_.edge_area[edge];
  if (nucleating && settings_.tensile_strength > 0 && r.normal_stress_area < strength(edge) * area) return p;
  const double needed = settings_.fracture_energy * area;
  const double total = r.released / needed;
  if (settings_.release == ReleaseMode::kTotal || total < 1) {
    p.ratio = total;
  } else {
    const double opening =
        settings_.release == ReleaseMode::kModeI ? mode_one_release(m_, r, edge) : principal_release(m_, r, edge, u);
    double ratio = opening / needed;
    if (settings_.shear_fracture_energy > 0) {
      // The mixed-mode rule G_I / G_c + G_rest / G_IIc: the opening part (none where the jump
      // closes along the opening direction) and the rest of the release, G_rest = dW - G_I,
      // mostly its shear modes (with a cross term, as the release is quadratic in the jump).
      const double mode_one = std::max(opening, 0.0);
      ratio = mode_one / needed + (r.released - mode_one) / (settings_.shear_fracture_energy * area);
    }
    // Never above the whole release's ratio (which the branch above has put at 1 or more, so no
    // break releases less than G_c A): where G_I > dW the rule would otherwise rank it higher.
    p.ratio = std::min(ratio, total);
  }
  return p;
}

BoundaryRelease Fracture::boundary_release_now(std::int32_t edge, const double* u) {
  want_boundary_tets(m_, edge, stresses_);
  stresses_.compute_wanted(m_, u);
  return boundary_release(m_, u, edge, stresses_);
}

void Fracture::prefetch_boundary(std::int32_t edge) const {
  for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t slot = m_.edge_facets[k];
    __builtin_prefetch(&m_.facet_vector[slot]);
    stresses_.prefetch(slot / 6);
  }
}

bool Fracture::rejected_cheaply(const double* u, std::int32_t edge, bool nucleating, bool open) const {
  // evaluate()'s first three tests, each on a term of the release with the release's own bits.
  if (!open && boundary_opening(m_, u, edge) <= 0) return true;
  if (settings_.compression_test == CompressionTest::kNormalStress && boundary_tension(m_, edge, stresses_) <= 0)
    return true;
  return nucleating && settings_.tensile_strength > 0 &&
         boundary_normal_stress_area(m_, edge, stresses_) < strength(edge) * m_.edge_area[edge];
}

void Fracture::restore(const std::vector<std::uint8_t>& broken, const std::vector<std::int64_t>& break_step,
                       const std::vector<std::int32_t>& break_edge) {
  apply_broken_set(m_, broken);
  front_.clear();
  front_sorted_ = 0;
  faces_.clear();
  std::fill(in_front_.begin(), in_front_.end(), 0);
  std::fill(ready_step_.begin(), ready_step_.end(), kNever);
  // The ready steps from the log, in the order the breaks happened (a minimum: order-free).
  for (std::size_t i = 0; i < break_edge.size(); ++i) add_neighbours_to_front(break_edge[i], broken, break_step[i]);
  const std::int32_t edges = static_cast<std::int32_t>(m_.edges.size());
  for (std::int32_t e = 0; e < edges; ++e)
    if (broken[e]) {
      faces_.push_back({e, boundary_normal(m_, e)});
      if (break_edge.empty()) add_neighbours_to_front(e, broken, std::numeric_limits<std::int64_t>::min() / 2);
    }
}

void Fracture::add_neighbours_to_front(std::int32_t edge, const std::vector<std::uint8_t>& broken, std::int64_t step) {
  const auto from = midpoint(m_, edge);
  const double reach_per_step = settings_.max_crack_speed * settings_.dt;  // m a crack runs in a step
  auto add_tet = [&](std::int64_t t) {
    for (int e = 0; e < 6; ++e) {
      const std::int32_t id = m_.tet_edge[6 * t + e];
      if (broken[id]) continue;
      std::int64_t delay = 1;
      if (reach_per_step > 0) {
        const auto to = midpoint(m_, id);
        const double d = std::sqrt((to[0] - from[0]) * (to[0] - from[0]) + (to[1] - from[1]) * (to[1] - from[1]) +
                                   (to[2] - from[2]) * (to[2] - from[2]));
        delay = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(d / reach_per_step)));
      }
      ready_step_[id] = std::min(ready_step_[id], step + delay);
      if (in_front_[id]) continue;
      in_front_[id] = 1;
      front_.push_back(id);
    }
  };
  if (settings_.front_reach == FrontReach::kNodes) {
    for (std::int32_t n : m_.edges[edge])
      for (std::int64_t k = node_tet_begin_[n]; k < node_tet_begin_[n + 1]; ++k) add_tet(node_tets_[k]);
  } else {
    for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k)
      add_tet(m_.edge_facets[k] / 6);
  }
}

bool Fracture::branches_in_a_cell(std::int32_t edge, const std::vector<std::uint8_t>& broken) const {
  // The tet-local edge joining local nodes i != j (the inverse of model::kTetEdges).
  static constexpr int kEdgeOf[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}};
  if (settings_.branching == Branching::kFree) return false;
  for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t slot = m_.edge_facets[k];
    const std::int32_t* ids = &m_.tet_edge[6 * (slot / 6)];
    if (settings_.branching == Branching::kNoShatteredTets) {
      // The boundary is intact, so five broken ones make it the sixth.
      int others = 0;
      for (int e = 0; e < 6; ++e) others += broken[ids[e]] != 0;
      if (others == 5) return true;
      continue;
    }
    // The two faces of this tet that hold the edge (i, j): (i, j, c) for each other corner c.
    const int i = model::kTetEdges[slot % 6][0], j = model::kTetEdges[slot % 6][1];
    for (int c = 0; c < 4; ++c)
      if (c != i && c != j && broken[ids[kEdgeOf[i][c]]] && broken[ids[kEdgeOf[j][c]]]) return true;
  }
  return false;
}

void Fracture::apply_break(std::int32_t edge, std::vector<std::uint8_t>& broken, std::int64_t step, const double* u) {
  broken[edge] = 1;
  for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
    const std::int64_t t = m_.edge_facets[k] / 6;
    if (recording_gradients_) gradient_log_.push_back({t, m_.grad[t]});
    set_broken_tet_gradient(m_, broken, t);
    stresses_.refresh(m_, u, t);  // a booked tet's stress follows its new gradient
  }
  faces_.push_back({edge, boundary_normal(m_, edge)});
  add_neighbours_to_front(edge, broken, step);
}

void Fracture::collect_front_candidates(const double* u, const std::vector<std::uint8_t>& broken, std::int64_t step,
                                        std::vector<Pending>& out, BreakOutcome& outcome) {
  // Drop boundaries that broke since the last call, then merge those that joined into the sorted
  // part. The order does not change the breaks (the passing ones are ordered by the heap below),
  // but in edge order the candidates read their tets' stresses in memory order: the mesh numbers
  // nodes along a Hilbert curve and edges and tets by their nodes.
  std::size_t kept = 0, kept_sorted = 0;
  for (std::size_t i = 0; i < front_.size(); ++i) {
    const std::int32_t id = front_[i];
    if (broken[id]) {
      in_front_[id] = 0;
    } else {
      front_[kept++] = id;
      if (i < front_sorted_) kept_sorted = kept;
    }
  }
  front_.resize(kept);
  const auto joined = front_.begin() + static_cast<std::ptrdiff_t>(kept_sorted);
  if (joined != front_.end()) {
    std::sort(joined, front_.end());
    resize_scratch(front_merged_, kept);
    std::merge(front_.begin(), joined, joined, front_.end(), front_merged_.begin());
    front_.swap(front_merged_);
  }
  front_sorted_ = kept;
  candidates_.clear();
  for (std::int32_t id : front_)
    if (ready_step_[id] <= step && owns(id)) candidates_.push_back(id);
  evaluate_candidates(u, false, out, outcome);
}

std::int64_t Fracture::drop_closing_candidates(const double* u) {
  const std::int64_t n = static_cast<std::int64_t>(candidates_.size());
  resize_scratch(opening_proven_, n);
#pragma omp parallel for schedule(static) if (n > kParallelCandidates)
  for (std::int64_t i = 0; i < n; ++i)
    opening_proven_[i] =
        static_cast<std::int8_t>(opening_sign(m_, u, candidates_[i], bound_terms_[candidates_[i]].facet_norm_sum));
  std::int64_t kept = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    if (opening_proven_[i] < 0) continue;
    candidates_[kept] = candidates_[i];
    opening_proven_[kept++] = opening_proven_[i];
  }
  candidates_.resize(kept);
  opening_proven_.resize(kept);
  return n - kept;
}

void Fracture::evaluate_candidates(const double* u, bool nucleating, std::vector<Pending>& out, BreakOutcome& outcome) {
  const bool shortcuts = !settings_.unbounded_release;
  // Most of a front's boundaries are closing (a crack's faces, the compressed zone): their
  // opening's sign, from their two nodes, refuses them before their tets are read.
  if (shortcuts) outcome.closing += drop_closing_candidates(u);
  const std::int64_t n = static_cast<std::int64_t>(candidates_.size());
  largest_batch_ = std::max(largest_batch_, n);
  std::vector<Pending>& r = results_;
  resize_scratch(r, n);
  std::int64_t bounded = 0;
  // Each candidate's tets once (the step's stress cache), then per candidate the release's cheap
  // terms (opening, tension, strength), the bound, and the release only where neither settles it:
  // never more work than a sweep of every tet and edge, and far less on a front in a crack's wake.
  const bool passed = filters_nucleation();  // the step's pass booked its region's tets
  for (std::int64_t i = 0; i < n; ++i)
    if (!passed || !in_pass_[candidates_[i]]) want_boundary_tets(m_, candidates_[i], stresses_);
  stresses_.compute_wanted(m_, u);
  // Most of a large front is in the relaxed wake of the crack: its tets hold less strain energy
  // than G_c A, which the bound proves without the release (the same decisions, tested).
  const double fail = 1 - 1e-12;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : bounded) if (n > kParallelCandidates)
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int32_t id = candidates_[i];
    // The loop waits on memory, not arithmetic: ask for a later candidate's facets and tets now.
    if (i + kPrefetchAhead < n) prefetch_boundary(candidates_[i + kPrefetchAhead]);
    r[i] = Pending{-1, 0, id, nucleating};
    if (!shortcuts) {
      r[i] = evaluate(boundary_release(m_, u, id, stresses_), id, nucleating, u);
    } else if (rejected_cheaply(u, id, nucleating, opening_proven_[i] > 0)) {
    } else if (release_upper_bound(m_, u, id, stresses_, bound_terms_[id]) <
               fail * settings_.fracture_energy * m_.edge_area[id]) {
      bounded += 1;
    } else {
      r[i] = evaluate(boundary_release(m_, u, id, stresses_), id, nucleating, u);
    }
  }
  for (std::int64_t i = 0; i < n; ++i)
    if (r[i].ratio >= 1) out.push_back(r[i]);
  outcome.bounded += bounded;
}

void Fracture::collect_nucleation_candidates(const double* u, const std::vector<std::uint8_t>& broken,
                                             std::vector<Pending>& out, BreakOutcome& outcome) {
  candidates_.clear();
  if (filters_nucleation()) {
    const std::int64_t tets = static_cast<std::int64_t>(nucleation_tets_.size());
    // Each boundary once (`taken_`), in tet order; the order of candidates does not matter. A
    // boundary that passes its strength test has a tet whose own term reaches its share of it, and
    // that tet, its largest principal stress at least that strength, is flagged: so a boundary
    // joins only from a flagged tet whose term may pass (tet_may_pass_strength), which refuses most
    // of the flagged tets' boundaries before their other tets are read, with the same breaks.
    //
    // Over threads, thread k of n takes the k-th of n contiguous runs of the tets and marks what it
    // takes with its own bit of `taken_`, so that it skips its own repeats but not another thread's.
    // The runs' lists, joined in thread order with bit 7 marking what the join took, then give each
    // boundary at its first tet in tet order: the serial list, whatever the team the runtime gives.
    // Seven bits, so at most seven threads.
    const int wanted = tets >= kParallelCollection && !omp_in_parallel() ? std::min(omp_get_max_threads(), 7) : 1;
    if (collected_.size() < static_cast<std::size_t>(wanted)) collected_.resize(wanted);
    for (ThreadList& c : collected_) c.ids.clear();
    int team = 1;
    std::int64_t flagged = 0;
#pragma omp parallel num_threads(wanted) reduction(+ : flagged) if (wanted > 1)
    {
      const int me = omp_get_thread_num(), n = omp_get_num_threads();
      if (me == 0) team = n;  // read after the region's closing barrier
      const auto mine = static_cast<std::uint8_t>(1u << me);
      std::vector<std::int32_t>& list = collected_[me].ids;
      const std::int64_t begin = tets * me / n, end = tets * (me + 1) / n;
      for (std::int64_t i = begin; i < end; ++i) {
        if (!tet_flag_[i]) continue;
        ++flagged;
        const std::int64_t t = nucleation_tets_[i];
        TetStress stress;  // booked by the step's stress pass; read once an edge needs it
        bool read = false;
        for (int k = 0; k < 6; ++k) {
          const std::int32_t id = m_.tet_edge[6 * t + k];
          if (!nucleable_[id] || broken[id] || in_front_[id] || !owns(id)) continue;
          if (__atomic_load_n(&taken_[id], __ATOMIC_RELAXED) & mine) continue;
          if (!read) stress = stresses_.at(t), read = true;
          if (!tet_may_pass_strength(m_, t, k, id, stress, strength(id))) continue;
          __atomic_fetch_or(&taken_[id], mine, __ATOMIC_RELAXED);
          list.push_back(id);
        }
      }
    }
    outcome.flagged_tets += flagged;
    if (team == 1) {
      candidates_.swap(collected_[0].ids);
    } else {
      for (int th = 0; th < team; ++th)
        for (std::int32_t id : collected_[th].ids) {
          if (taken_[id] & 0x80) continue;
          taken_[id] |= 0x80;
          candidates_.push_back(id);
        }
    }
    for (std::int32_t id : candidates_) taken_[id] = 0;
  } else {
    const std::int32_t edges = static_cast<std::int32_t>(m_.edges.size());
    for (std::int32_t e = 0; e < edges; ++e)
      if (nucleable_[e] && !broken[e] && !in_front_[e] && owns(e)) candidates_.push_back(e);
  }
  outcome.nucleating = static_cast<std::int64_t>(candidates_.size());
  evaluate_candidates(u, true, out, outcome);
}

void Fracture::flag_nucleation_tets(const double* u) {
  // The step's shared stress pass: every tet of the nucleation region is booked in the stress
  // cache and filtered from that one computation. The candidates of the crack front and of
  // nucleation then find most of their tets' stresses already there. Over ranks the region is the
  // tets holding a boundary this rank owns, and its flags decide only those boundaries.
  const std::int64_t n = static_cast<std::int64_t>(nucleation_tets_.size());
  stresses_.book_and_filter(m_, u, nucleation_tets_.data(), nucleation_threshold_.data(), n, tet_flag_.data());
}

void Fracture::split_work(WorkSplit split) {
  split_ = std::move(split);
  build_nucleation_region();
}

int Fracture::owner(std::int32_t edge) const { return model::owner_of(split_.node_range, m_.edges[edge][0]); }

void Fracture::share_passing() {
  std::vector<double>& mine = gather_send_;
  mine.clear();
  for (const Pending& p : passing_)
    mine.insert(mine.end(), {p.ratio, p.released, static_cast<double>(p.edge), p.nucleating ? 1.0 : 0.0});
  std::vector<double>& all = gather_recv_;
  split_.all_gather(mine, all);  // edge ids are below 2^31: exact
  passing_.clear();
  for (std::size_t i = 0; i + 4 <= all.size(); i += 4)
    passing_.push_back({all[i], all[i + 1], static_cast<std::int32_t>(all[i + 2]), all[i + 3] != 0});
  if (passing_.empty()) return;  // on every rank alike
  const std::int64_t lo = split_.node_range[split_.rank], hi = split_.node_range[split_.rank + 1];
  shared_nodes_.clear();
  for (const Pending& p : passing_)
    for (std::int64_t k = m_.edge_facet_begin[p.edge]; k < m_.edge_facet_begin[p.edge + 1]; ++k)
      for (std::int32_t node : m_.tets[m_.edge_facets[k] / 6])
        if (lo <= node && node < hi) shared_nodes_.push_back(node);
  std::sort(shared_nodes_.begin(), shared_nodes_.end());
  shared_nodes_.erase(std::unique(shared_nodes_.begin(), shared_nodes_.end()), shared_nodes_.end());
  split_.share_nodes(shared_nodes_);
}

BreakOutcome Fracture::break_boundaries(const double* u, std::vector<std::uint8_t>& broken, std::int64_t step,
                                        std::vector<std::int32_t>& order) {
  BreakOutcome out;
  passing_.clear();
  stresses_.begin_step(static_cast<std::int64_t>(m_.tets.size()));
  if (filters_nucleation()) flag_nucleation_tets(u);
  collect_front_candidates(u, broken, step, passing_, out);
  out.evaluated = static_cast<std::int64_t>(candidates_.size());
  collect_nucleation_candidates(u, broken, passing_, out);
  out.evaluated += out.nucleating;
  if (split_.size > 1) share_passing();
  if (passing_.empty()) return out;

  // The passing set as a heap in break order with lazy deletion: each pending boundary has one
  // valid entry (its current version); a re-evaluation pushes a new one, a drop clears its slot.
  // Pops come in the order of a sorted set of the valid entries (largest ratio, then smallest
  // edge), and nothing is allocated once the buffers have grown.
  const auto breaks_later = [](const QueueEntry& x, const QueueEntry& y) {
    return x.ratio != y.ratio ? x.ratio < y.ratio : x.edge > y.edge;
  };
  queue_.clear();
  pending_.clear();
  for (const Pending& p : passing_) {
    pending_slot_[p.edge] = static_cast<std::int32_t>(pending_.size());
    pending_.push_back(p);
    queue_.push_back({p.ratio, p.edge, ++version_[p.edge]});
  }
  std::make_heap(queue_.begin(), queue_.end(), breaks_later);
  const std::size_t faces_before = faces_.size();
  while (!queue_.empty()) {
    std::pop_heap(queue_.begin(), queue_.end(), breaks_later);
    const QueueEntry top = queue_.back();
    queue_.pop_back();
    const std::int32_t edge = top.edge;
    if (pending_slot_[edge] < 0 || version_[edge] != top.version) continue;  // stale
    const Pending chosen = pending_[pending_slot_[edge]];
    pending_slot_[edge] = -1;
    // Decided here, on the broken set of this point of the cascade: the breaks before it in this
    // step may have made it a branch. A refused boundary stays on the front for the next step.
    if (chosen.ratio < settings_.branch_ratio && branches_in_a_cell(edge, broken)) continue;
    const double area = m_.edge_area[edge];
    apply_break(edge, broken, step, u);
    order.push_back(edge);
    out.breaks += 1;
    out.area += area;
    out.surface_energy += settings_.fracture_energy * area;
    out.break_loss += chosen.released - settings_.fracture_energy * area;
    // Re-evaluate the still-pending boundaries that share a tet with this one.
    neighbours_.clear();
    for (std::int64_t k = m_.edge_facet_begin[edge]; k < m_.edge_facet_begin[edge + 1]; ++k) {
      const std::int64_t t = m_.edge_facets[k] / 6;
      for (int e = 0; e < 6; ++e) neighbours_.push_back(m_.tet_edge[6 * t + e]);
    }
    std::sort(neighbours_.begin(), neighbours_.end());
    neighbours_.erase(std::unique(neighbours_.begin(), neighbours_.end()), neighbours_.end());
    for (std::int32_t id : neighbours_) {
      const std::int32_t slot = pending_slot_[id];
      if (slot < 0) continue;
      out.evaluated += 1;
      const Pending again = evaluate(boundary_release_now(id, u), id, pending_[slot].nucleating, u);
      if (again.ratio >= 1) {
        pending_[slot] = again;
        queue_.push_back({again.ratio, id, ++version_[id]});
        std::push_heap(queue_.begin(), queue_.end(), breaks_later);
      } else {
        pending_slot_[id] = -1;
      }
    }
  }
  // Keep the collision list sorted by edge id: the new faces sorted, then merged into a scratch list
  // that takes the list's place (std::inplace_merge would allocate its buffer every step).
  const auto by_edge = [](const BrokenFace& x, const BrokenFace& y) { return x.edge < y.edge; };
  const auto joined = faces_.begin() + static_cast<std::ptrdiff_t>(faces_before);
  if (joined != faces_.end()) {
    std::sort(joined, faces_.end(), by_edge);
    resize_scratch(faces_merged_, faces_.size());
    std::merge(faces_.begin(), joined, joined, faces_.end(), faces_merged_.begin(), by_edge);
    faces_.swap(faces_merged_);
  }
  return out;
}

namespace {

// The normal gap (u_b - u_a).n of a broken boundary.
double normal_gap(const model::Model& m, std::int32_t edge, const std::array<double, 3>& n, const double* u) {
  const std::int64_t a = m.edges[edge][0], b = m.edges[edge][1];
  double gap = 0;
  for (int i = 0; i < 3; ++i) gap += (u[3 * b + i] - u[3 * a + i]) * n[i];
  return gap;
}

}  // namespace

std::int64_t Fracture::add_closure_forces(const double* u, double* f) const {
  if (!faces_carry()) return 0;
  std::int64_t closed = 0;
  for (const BrokenFace& face : faces_) {
    const double gap = normal_gap(m_, face.edge, face.normal, u);
    if (gap >= 0) continue;
    const double push = m_.edge_normal_stiffness[face.edge] * gap;  // N, < 0
    const std::int64_t a = m_.edges[face.edge][0], b = m_.edges[face.edge][1];
    for (int i = 0; i < 3; ++i) {
      f[3 * b + i] -= push * face.normal[i];
      f[3 * a + i] += push * face.normal[i];
    }
    closed += 1;
  }
  return closed;
}

double Fracture::closure_energy(const double* u, bool u_whole) {
  if (!faces_carry() || faces_.empty()) return 0;  // the same on every rank: the faces are kept whole
  double energy = 0;
  if (split_.size <= 1 || u_whole) {
    for (const BrokenFace& face : faces_) {
      const double gap = normal_gap(m_, face.edge, face.normal, u);
      if (gap < 0) energy += 0.5 * m_.edge_normal_stiffness[face.edge] * gap * gap;
    }
    return energy;
  }
  // Each rank's own faces' gaps in face order, gathered in rank order; then every rank reads each
  // face's gap from its owner's part and adds the terms in face order, as one rank would.
  std::vector<double>& mine = gather_send_;
  std::vector<int>& owners = face_owners_;
  std::vector<std::size_t>& at = rank_starts_;
  mine.clear();
  resize_scratch(owners, faces_.size());
  at.assign(static_cast<std::size_t>(split_.size) + 1, 0);
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    owners[i] = owner(faces_[i].edge);
    at[static_cast<std::size_t>(owners[i]) + 1] += 1;
    if (owners[i] == split_.rank) mine.push_back(normal_gap(m_, faces_[i].edge, faces_[i].normal, u));
  }
  for (std::size_t r = 0; r < static_cast<std::size_t>(split_.size); ++r) at[r + 1] += at[r];
  std::vector<double>& all = gather_recv_;
  split_.all_gather(mine, all);
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    const double gap = all[at[static_cast<std::size_t>(owners[i])]++];
    if (gap < 0) energy += 0.5 * m_.edge_normal_stiffness[faces_[i].edge] * gap * gap;
  }
  return energy;
}

CollisionOutcome Fracture::collide(const double* u, double* v) const {
  CollisionOutcome out;
  if (faces_carry()) return out;
  const double e = settings_.restitution;
  const double* w = m_.inverse_mass_dof.data();
  for (const BrokenFace& face : faces_) {
    const std::int64_t a = m_.edges[face.edge][0], b = m_.edges[face.edge][1];
    const auto& n = face.normal;
    double gap = 0, approach = 0;
    for (int i = 0; i < 3; ++i) {
      gap += (u[3 * b + i] - u[3 * a + i]) * n[i];
      approach += (v[3 * b + i] - v[3 * a + i]) * n[i];
    }
    if (gap > 0 || approach >= 0) continue;
    double* va = v + 3 * a;
    double* vb = v + 3 * b;
    const double ma = m_.mass[a], mb = m_.mass[b];
    const double before = 0.5 * ma * (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]) +
                          0.5 * mb * (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
    // A fixed component (inverse mass 0) acts as a wall; with both free the exchange is the
    // study's v_b' = [v_b (m_b - e m_a) + v_a m_a (1 + e)] / (m_a + m_b) on the model's components.
    double rel[3], sum_w[3], J[3];
    for (int i = 0; i < 3; ++i) {
      rel[i] = vb[i] - va[i];
      sum_w[i] = w[3 * a + i] + w[3 * b + i];
    }
    contact_impulse(settings_.collision_model, e, settings_.friction, rel, n.data(), sum_w, J);
    for (int i = 0; i < 3; ++i) {
      vb[i] += w[3 * b + i] * J[i];
      va[i] -= w[3 * a + i] * J[i];
    }
    const double after = 0.5 * ma * (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]) +
                         0.5 * mb * (vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2]);
    out.energy_loss += before - after;
    out.collisions += 1;
  }
  return out;
}

std::vector<std::int32_t> nucleated_edges(const model::Model& m, const std::vector<std::int32_t>& break_edge) {
  std::vector<std::uint8_t> broken(m.edges.size(), 0);
  std::vector<std::int32_t> started;
  for (std::int32_t edge : break_edge) {
    bool beside = false;
    for (std::int64_t k = m.edge_facet_begin[edge]; k < m.edge_facet_begin[edge + 1] && !beside; ++k) {
      const std::int64_t t = m.edge_facets[k] / 6;
      for (int e = 0; e < 6; ++e) beside = beside || broken[m.tet_edge[6 * t + e]];
    }
    if (!beside) started.push_back(edge);
    broken[edge] = 1;
  }
  return started;
}

std::int64_t count_nucleations(const model::Model& m, const std::vector<std::int32_t>& break_edge) {
  return static_cast<std::int64_t>(nucleated_edges(m, break_edge).size());
}

CrackFront crack_front(const model::Model& m, const std::vector<std::int64_t>& break_step,
                       const std::vector<std::int32_t>& break_edge, double dt, const std::array<double, 3>& origin,
                       double sample_interval, double window) {
  CrackFront front;
  front.window = window;
  if (break_edge.empty()) return front;
  const double end = static_cast<double>(break_step.back()) * dt;
  double reach = 0;
  std::size_t next = 0;
  for (double t = 0; t <= end + sample_interval; t += sample_interval) {
    while (next < break_edge.size() && static_cast<double>(break_step[next]) * dt <= t) {
      const auto& ab = m.edges[break_edge[next]];
      double d2 = 0;
      for (int i = 0; i < 3; ++i) {
        const double mid = 0.5 * (m.position[3 * ab[0] + i] + m.position[3 * ab[1] + i]);
        d2 += (mid - origin[i]) * (mid - origin[i]);
      }
      reach = std::max(reach, std::sqrt(d2));
      ++next;
    }
    front.time.push_back(t);
    front.distance.push_back(reach);
  }
  const std::size_t lag = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(window / sample_interval)));
  for (std::size_t i = 0; i + lag < front.distance.size(); ++i)
    front.max_speed = std::max(front.max_speed,
                               (front.distance[i + lag] - front.distance[i]) / (front.time[i + lag] - front.time[i]));
  return front;
}

}  // namespace pdsfem::physics
