// Assembles the model from a mesh: schedule order, gradients, lumped masses, the study's boundary
// conditions and the dual facets.
#include <cmath>

#include "model/barycentric_dual.h"
#include "model/block_schedule.h"
#include "model/model.h"

namespace pdsfem::model {
namespace {

// The study's supports: x = 0 and x = X fixed in x, the bottom y = 0 fixed in y, the far wall
// z = 0 fixed in z; the impacted top y = Y and the chipping wall z = Z are free.
void apply_supports(Model& m) {
  const double tol[3] = {1e-9 * m.box[0], 1e-9 * m.box[1], 1e-9 * m.box[2]};
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    const double* p = &m.position[3 * n];
    if (std::abs(p[0]) <= tol[0] || std::abs(p[0] - m.box[0]) <= tol[0]) m.inverse_mass_dof[3 * n + 0] = 0;
    if (std::abs(p[1]) <= tol[1]) m.inverse_mass_dof[3 * n + 1] = 0;
    if (std::abs(p[2]) <= tol[2]) m.inverse_mass_dof[3 * n + 2] = 0;
  }
}

// Normal, projected area and opening stiffness of every boundary (model.h).
void boundary_normals(Model& m) {
  const std::size_t edges = m.edges.size();
  m.edge_normal.assign(edges, {0, 0, 0});
  m.edge_projected_area.assign(edges, 0);
  m.edge_normal_stiffness.assign(edges, 0);
  m.edge_opening_stiffness.assign(edges, {0, 0, 0, 0, 0, 0});
  for (std::size_t e = 0; e < edges; ++e) {
    double sum[3] = {0, 0, 0};
    for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
      const std::int64_t slot = m.edge_facets[k], t = slot / 6;
      // The facet vector points from the local edge's first node to its second: flip it when the
      // first is b.
      const double sign = m.tets[t][kTetEdges[slot % 6][0]] == m.edges[e][0] ? 1.0 : -1.0;
      for (int i = 0; i < 3; ++i) sum[i] += sign * m.facet_vector[slot][i];
    }
    const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
    const std::array<double, 3> n = {sum[0] / len, sum[1] / len, sum[2] / len};
    double k_n = 0;
    for (std::int64_t k = m.edge_facet_begin[e]; k < m.edge_facet_begin[e + 1]; ++k) {
      const std::int64_t slot = m.edge_facets[k], t = slot / 6;
      const auto& s = m.facet_vector[slot];
      const double ns = n[0] * s[0] + n[1] * s[1] + n[2] * s[2];
      const double ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
      k_n += (m.material.lambda * ns * ns + m.material.mu * (ss + ns * ns)) / m.grad[t].volume;
      const double c = (m.material.lambda + m.material.mu) / m.grad[t].volume,
                   d = m.material.mu * ss / m.grad[t].volume;
      auto& q = m.edge_opening_stiffness[e];
      q[0] += c * s[0] * s[0] + d, q[1] += c * s[1] * s[1] + d, q[2] += c * s[2] * s[2] + d;
      q[3] += c * s[1] * s[2], q[4] += c * s[0] * s[2], q[5] += c * s[0] * s[1];
    }
    m.edge_normal[e] = n;
    m.edge_projected_area[e] = len;
    m.edge_normal_stiffness[e] = k_n;
  }
}

}  // namespace

double Model::total_mass() const {
  double sum = 0;
  for (double m : mass) sum += m;
  return sum;
}

Model build_model(const Scene& scene, const Mesh& mesh) {
  Model m;
  m.material = material_of(scene.glass);
  m.box = mesh.box;
  m.nodes = mesh.node_count();
  m.position.resize(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n) {
    m.position[3 * n] = mesh.x[n];
    m.position[3 * n + 1] = mesh.y[n];
    m.position[3 * n + 2] = mesh.z[n];
  }
  m.tets = mesh.tets;
  std::vector<std::int64_t> order;
  m.schedule = schedule_tets(m.tets, m.nodes, order);

  const std::int64_t tet_count = static_cast<std::int64_t>(m.tets.size());
  m.grad.resize(tet_count);
  m.mass.assign(m.nodes, 0.0);
  for (std::int64_t t = 0; t < tet_count; ++t) {
    std::array<std::array<double, 3>, 4> p;
    for (int k = 0; k < 4; ++k)
      for (int i = 0; i < 3; ++i) p[k][i] = m.position[3 * m.tets[t][k] + i];
    m.grad[t] = tet_gradient(p);
  }
  // Mass in a fixed order (tets in schedule order) so the bits do not depend on threads.
  for (std::int64_t t = 0; t < tet_count; ++t)
    for (int k = 0; k < 4; ++k) m.mass[m.tets[t][k]] += m.material.density * m.grad[t].volume / 4.0;
  m.inverse_mass_dof.resize(3 * m.nodes);
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i) m.inverse_mass_dof[3 * n + i] = 1.0 / m.mass[n];
  apply_supports(m);
  build_dual(m);
  boundary_normals(m);
  return m;
}

}  // namespace pdsfem::model
