// The second translation unit that includes CGAL (DESIGN.md "Dependencies stay in their rooms"):
// Mesh_3 meshes the plate's box as a polyhedral domain whose twelve edges are protected features,
// so that the box's faces, edges and corners are meshed with the volume and the hull is the box.
//
// Why each choice:
// - Sizes: Mesh_3 bounds edge, facet and cell sizes (a cell's size is its circumradius); all three
//   follow the scene's spacing field h(x), times kSizeBoundPerSpacing, set so that the node count
//   lands near the lattice's and estimate_node_count (see its comment).
// - Shape: radius-edge ratio 2 and facet angle 25 degrees, then ODT smoothing (to convergence, or
//   CGAL's cap of 1000 iterations),
//   sliver perturbation and exudation of every tet below kSliverBoundDegrees. The raw refinement
//   leaves slivers whose frequency factor reaches hundreds (section 38); so treated its worst tets
//   are better shaped than the jittered lattice's.
// - Bits: sequential (the parallel tag's result depends on scheduling), no time limits (a time
//   limit makes the result depend on the machine's speed), the perturber's and the triangulation's
//   random streams fixed-seed, the domain's seeded from mesh.seed (it is used only where the
//   protected edges do not start the mesh), and a seeded set of starting points (seed_points). Mesh_3 works in
//   micrometres, where its default tolerances are meant for coordinates of order one to a thousand;
//   the nodes go back to metres, and those on a box face are snapped onto it exactly.
#include "mesh/isotropic_mesh.h"

// GCC's -Wmaybe-uninitialized fires inside Boost.Graph, which Mesh_3's feature detection inlines
// here (an edge descriptor copied before its fields are read); it is Boost's, not this file's.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/refine_mesh_3.h>
#pragma GCC diagnostic pop

// C3t3_initializer (make_mesh_3's first step, used here to put the seeded points between it and the
// refinement) is CGAL-internal; this file was written against CGAL 5.5.
static_assert(
    CGAL_VERSION_NR >= CGAL_VERSION_NUMBER(5, 5, 0) && CGAL_VERSION_NR < CGAL_VERSION_NUMBER(6, 0, 0),
    "isotropic_mesh.cpp uses Mesh_3's internal C3t3_initializer as CGAL 5.5 has it; check it on this version");

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>

#include "mesh/quality.h"
#include "pdsfem/mesh.h"

namespace pdsfem::mesh_detail {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using BoxSurface = CGAL::Surface_mesh<Point>;
using Domain = CGAL::Polyhedral_mesh_domain_with_features_3<Kernel, BoxSurface>;
using Triangulation = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using Complex = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation, Domain::Corner_index, Domain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Triangulation>;

// Mesh_3's unit: one micrometre.
constexpr double kMetresPerUnit = 1e-6;

// Mesh_3's size bounds (edge length on the box's edges, surface Delaunay ball radius on its faces,
// circumradius in the volume) per node spacing h. Refinement stops well inside its bounds: on the
// graded row scene (0.75 um within 20 um, graded by 0.3 to 8 um) bounds of 1.22, 1.0, 0.9 and
// 0.8 h gave 12,198, 21,697, 29,585 and 41,748 nodes (the count going as the bound to the power
// -2.9, as a volume mesh's should) against the lattice's 40,891, which is itself 1.43 times
// estimate_node_count there. 0.8 h spends the lattice's nodes; test_isotropic_mesh.cpp holds the
// count within 30% of the lattice's.
constexpr double kSizeBoundPerSpacing = 0.80;

// The perturber and the exuder work on every tet whose smallest dihedral angle is below this. At
// their default (0: the worst tets only, as long as they improve) the graded row scene (41,748
// nodes) kept a worst frequency factor of 4.09, above the step-cost check's 4, in 50 s; at 25
// degrees, which they reach, 2.13 in 30 s (the lattice's 2.49, smallest angle 20.5 degrees); at 30,
// which they do not, 2.03 (26.6 degrees) in 42 s, and on the test scene 2-3 times as long as at 25.
constexpr double kSliverBoundDegrees = 25;

// The scene's spacing field as a Mesh_3 sizing field (called with a point, its dimension in the
// complex and its index; the size depends on the point only).
class SizeField {
 public:
  explicit SizeField(const Scene& scene) : scene_(&scene) {}
  template <typename Index>
  double operator()(const Point& p, int /*dimension*/, const Index& /*index*/) const {
    const std::array<double, 3> at = {p.x() * kMetresPerUnit, p.y() * kMetresPerUnit, p.z() * kMetresPerUnit};
    return kSizeBoundPerSpacing * target_spacing(*scene_, at) / kMetresPerUnit;
  }

 private:
  const Scene* scene_;
};

BoxSurface box_surface(const std::array<double, 3>& box) {
  const double X = box[0] / kMetresPerUnit, Y = box[1] / kMetresPerUnit, Z = box[2] / kMetresPerUnit;
  BoxSurface surface;
  CGAL::make_hexahedron(Point(0, 0, 0), Point(X, 0, 0), Point(X, Y, 0), Point(0, Y, 0), Point(0, Y, Z), Point(0, 0, Z),
                        Point(X, 0, Z), Point(X, Y, Z), surface);
  CGAL::Polygon_mesh_processing::triangulate_faces(surface);
  return surface;
}

// A 32-bit seed for CGAL::Random from the 64-bit mesh seed, both halves mixed in.
unsigned int random_seed(std::uint64_t seed) { return static_cast<unsigned int>((seed ^ (seed >> 32)) & 0xffffffffu); }

// The mesh seed's part: refinement from the protected edges alone is deterministic and ignores
// every random stream, so each seed draws its own sparse set of interior starting points (in
// Mesh_3's units), each at least kSeedSeparation local spacings from every other and from the box
// faces: too sparse to set the spacing, enough that each seed's refinement, and so its mesh,
// differs everywhere. Dart throwing from mt19937_64, whose output the C++ standard fixes.
constexpr double kSeedSeparation = 4.0;
constexpr int kSeedCandidates = 4000;

std::vector<std::array<double, 3>> seed_points(const Scene& scene) {
  const auto& box = scene.plate.size;
  std::mt19937_64 random(scene.mesh.seed);
  auto unit = [&random] { return static_cast<double>(random() >> 11) * 0x1.0p-53; };
  std::vector<std::array<double, 3>> kept;  // metres
  std::vector<double> reach;                // separation each kept point asks, m
  for (int k = 0; k < kSeedCandidates; ++k) {
    const std::array<double, 3> p = {unit() * box[0], unit() * box[1], unit() * box[2]};
    const double r = kSeedSeparation * target_spacing(scene, p);
    bool free = true;
    for (int d = 0; d < 3 && free; ++d) free = p[d] >= r && p[d] <= box[d] - r;
    for (std::size_t i = 0; i < kept.size() && free; ++i) {
      const double gap = std::max(r, reach[i]);
      double dist2 = 0;
      for (int d = 0; d < 3; ++d) dist2 += (p[d] - kept[i][d]) * (p[d] - kept[i][d]);
      free = dist2 >= gap * gap;
    }
    if (!free) continue;
    kept.push_back(p);
    reach.push_back(r);
  }
  for (auto& p : kept)
    for (double& x : p) x /= kMetresPerUnit;
  return kept;
}

struct FaceHash {
  std::size_t operator()(const std::array<std::int32_t, 3>& f) const {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(f[0]) * 0x9E3779B97F4A7C15ull) ^
                                    (static_cast<std::uint64_t>(f[1]) * 0xC2B2AE3D27D4EB4Full) ^
                                    (static_cast<std::uint64_t>(f[2]) * 0x165667B19E3779F9ull));
  }
};

// Every face that only one tet has must lie on a box face, all three nodes exactly on it: the
// supports and the morphology find the box's faces by their coordinates, and CGAL can leave a
// surface node off its face where its projection fails.
Status check_hull_is_the_box(const IsotropicMesh& mesh, const std::array<double, 3>& box) {
  std::unordered_map<std::array<std::int32_t, 3>, int, FaceHash> faces;  // sorted node ids -> tets
  faces.reserve(2 * mesh.tets.size() + 16);
  for (const auto& t : mesh.tets)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<std::int32_t, 3> f;
      for (int k = 0, n = 0; k < 4; ++k)
        if (k != skip) f[n++] = t[k];
      std::sort(f.begin(), f.end());
      ++faces[f];
    }
  for (const auto& [f, tets] : faces) {
    if (tets == 2) continue;
    bool on_a_face = false;
    for (int d = 0; d < 3 && !on_a_face; ++d)
      for (double side : {0.0, box[d]}) {
        bool all = true;
        for (std::int32_t n : f) all = all && mesh.xyz[3 * static_cast<std::size_t>(n) + d] == side;
        on_a_face = on_a_face || all;
      }
    if (tets != 1 || !on_a_face) {
      return Status::invalid("/mesh/generator",
                             tets != 1 ? "the isotropic mesher produced a face shared by more than two tets"
                                       : "the isotropic mesher left a boundary face off the box's faces");
    }
  }
  return Status::ok();
}

}  // namespace

Result<IsotropicMesh> isotropic_mesh(const Scene& scene) {
  namespace params = CGAL::parameters;
  const auto& box = scene.plate.size;
  CGAL::Random domain_random(random_seed(scene.mesh.seed));
  Domain domain(box_surface(box), &domain_random);
  domain.detect_features(60);  // the box's twelve edges, and its corners

  const SizeField size(scene);
  Criteria criteria(params::edge_size = size, params::facet_angle = 25, params::facet_size = size,
                    params::cell_radius_edge_ratio = 2, params::cell_size = size);
  // make_mesh_3's own steps, with the seeded points between them: the box's edges protected (a
  // deterministic walk along them), then the seeds, then refinement and optimisation.
  Complex complex;
  CGAL::Mesh_3::internal::C3t3_initializer<Complex, Domain, Criteria, true>()(complex, domain, criteria, true);
  if (complex.triangulation().dimension() != 3) {
    return Status::invalid("/mesh/generator", "the isotropic mesher could not protect the box's edges");
  }
  const auto inside = domain.is_in_domain_object()(
      Point(0.5 * box[0] / kMetresPerUnit, 0.5 * box[1] / kMetresPerUnit, 0.5 * box[2] / kMetresPerUnit));
  if (!inside) return Status::invalid("/mesh/generator", "the isotropic mesher found the box's centre outside it");
  const auto volume_index = domain.index_from_subdomain_index(*inside);
  for (const auto& p : seed_points(scene)) {
    auto v = complex.triangulation().insert(Triangulation::Point(Point(p[0], p[1], p[2])));
    // A point inside a protecting ball of the box's edges is hidden (its power distance to the
    // ball's centre is negative) and not inserted; the refinement's own points obey the same rule.
    if (v == Triangulation::Vertex_handle()) continue;
    complex.set_dimension(v, 3);
    complex.set_index(v, volume_index);
  }
  CGAL::refine_mesh_3(complex, domain, criteria, params::odt(params::time_limit = 0, params::max_iteration_number = 0),
                      params::perturb(params::time_limit = 0, params::sliver_bound = kSliverBoundDegrees),
                      params::exude(params::time_limit = 0, params::sliver_bound = kSliverBoundDegrees),
                      params::no_reset_c3t3());

  // Nodes numbered in the triangulation's vertex order as the cells of the complex first meet them
  // (deterministic: the complex's iteration order is its construction's).
  IsotropicMesh out;
  std::map<Triangulation::Vertex_handle, std::int32_t> id;
  const double fine_unit = scene.mesh.fine_spacing / kMetresPerUnit;
  const double snap = 1e-6 * fine_unit;  // far below any edge, far above rounding in the domain's tests
  for (auto c = complex.cells_in_complex_begin(); c != complex.cells_in_complex_end(); ++c) {
    std::array<std::int32_t, 4> tet;
    for (int k = 0; k < 4; ++k) {
      auto v = c->vertex(k);
      auto [it, fresh] = id.emplace(v, static_cast<std::int32_t>(out.xyz.size() / 3));
      if (fresh) {
        const Point& p = v->point().point();
        const double unit[3] = {p.x(), p.y(), p.z()};
        for (int d = 0; d < 3; ++d) {
          if (!std::isfinite(unit[d]))
            return Status::invalid("/mesh/generator", "the isotropic mesher made a NaN node");
          const double side = box[d] / kMetresPerUnit;
          double x = unit[d] * kMetresPerUnit;
          if (std::abs(unit[d]) <= snap) x = 0;
          if (std::abs(unit[d] - side) <= snap) x = box[d];
          out.xyz.push_back(x);
        }
      }
      tet[k] = it->second;
    }
    // CGAL's cells are positive by exact orientation; snapping moves nodes by a millionth of a
    // spacing, which cannot turn a tet of 25 degrees' smallest angle. A tet it does turn is refused.
    if (!(signed_volume6(out.xyz, tet) > 0)) {
      return Status::invalid("/mesh/generator",
                             "the isotropic mesher produced a tet of zero or negative volume once the nodes "
                             "on the box faces were snapped onto them");
    }
    out.tets.push_back(tet);
  }
  if (out.tets.empty()) return Status::invalid("/mesh/generator", "the isotropic mesher produced no tets");
  Status hull = check_hull_is_the_box(out, box);
  if (!hull) return hull;
  return out;
}

}  // namespace pdsfem::mesh_detail
