// A probe, not part of the engine (docs/fracture.md section 38): how an isotropic CGAL Mesh_3 mesh
// of the uniform 50 x 30 x 50 um plate compares with the BCC lattice's at 0.75 um (node count,
// time, smallest dihedral angle, the worst frequency factor the engine's step-cost check uses).
//   g++ -O2 -std=c++17 -DCGAL_NDEBUG mesh3_probe.cpp -o mesh3_probe -lgmp -lmpfr
//   ./mesh3_probe EDGE_UM [lloyd|odt|none]
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Polyhedral_mesh_domain_with_features_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/make_mesh_3.h>
#include <CGAL/refine_mesh_3.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Domain = CGAL::Polyhedral_mesh_domain_with_features_3<K, SurfaceMesh>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr, Domain::Corner_index, Domain::Curve_index>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

namespace params = CGAL::parameters;

static double len(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
static std::array<double, 3> sub(const Point& a, const Point& b) {
  return {a.x() - b.x(), a.y() - b.y(), a.z() - b.z()};
}
static std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

int main(int argc, char** argv) {
  const double edge = argc > 1 ? std::atof(argv[1]) : 0.945;  // um; BCC edge for 0.75 um spacing
  const std::string opt = argc > 2 ? argv[2] : "odt";
  SurfaceMesh box;
  CGAL::make_hexahedron(Point(0, 0, 0), Point(50, 0, 0), Point(50, 30, 0), Point(0, 30, 0), Point(0, 30, 50),
                        Point(0, 0, 50), Point(50, 0, 50), Point(50, 30, 50), box);
  CGAL::Polygon_mesh_processing::triangulate_faces(box);
  Domain domain(box);
  domain.detect_features(60);
  Criteria criteria(params::edge_size = edge, params::facet_angle = 25, params::facet_size = edge,
                    params::facet_distance = 0.05 * edge, params::cell_radius_edge_ratio = 2, params::cell_size = edge);
  auto t0 = std::chrono::steady_clock::now();
  C3t3 c3t3;
  if (opt == "lloyd")
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::lloyd(params::time_limit = 600), params::exude());
  else if (opt == "odt")
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::odt(params::time_limit = 600), params::exude());
  else
    c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_perturb(), params::no_exude());
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double min_dihedral = 180, worst_factor = 0;
  long cells = 0;
  const double regular = std::sqrt(4.0 * std::pow(std::sqrt(3.0) / 4, 2)) / (1.0 / (6 * std::sqrt(2.0)));
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    std::array<Point, 4> p;
    for (int i = 0; i < 4; ++i) p[i] = c->vertex(i)->point().point();
    ++cells;
    double faces2 = 0, mean_edge = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) mean_edge += len(sub(p[i], p[j])) / 6;
    std::array<std::array<double, 3>, 4> n;
    for (int f = 0; f < 4; ++f) {
      const Point& a = p[(f + 1) % 4];
      const Point& b = p[(f + 2) % 4];
      const Point& d = p[(f + 3) % 4];
      n[f] = cross(sub(b, a), sub(d, a));
      faces2 += 0.25 * (n[f][0] * n[f][0] + n[f][1] * n[f][1] + n[f][2] * n[f][2]);
    }
    const double volume = std::abs(CGAL::volume(p[0], p[1], p[2], p[3]));
    // sqrt(sum of face areas^2) / volume, over the regular tet's of the same mean edge
    worst_factor = std::max(worst_factor, std::sqrt(faces2) / volume * mean_edge / regular);
    for (int e = 0; e < 6; ++e) {
      const int pairs[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
      int a = pairs[e][0], b = pairs[e][1], fa = -1, fb = -1;
      for (int f = 0; f < 4; ++f)
        if (f != a && f != b) (fa < 0 ? fa : fb) = f;
      // the dihedral at edge (a, b) is between the faces opposite the other two vertices
      auto& u = n[fa];
      auto& v = n[fb];
      double cosv = -(u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (len(u) * len(v));
      min_dihedral = std::min(min_dihedral, std::acos(std::max(-1.0, std::min(1.0, cosv))) * 180 / M_PI);
    }
  }
  std::printf("edge %.3f um, %s: %zu vertices, %ld tets, %.1f s, smallest dihedral %.2f deg, worst factor %.2f\n", edge,
              opt.c_str(), c3t3.triangulation().number_of_vertices(), cells, seconds, min_dihedral, worst_factor);
}
