// Where and when cracks start in an impact run, and the stress that starts them (diagnostic probe).
//
//   tests/bench/probe_nucleation SCENE.json OUTDIR [--threads N]
//
// Steps the simulation stage by stage (integrate, contact, fracture, observe: the same sequence as
// Simulation::step) and writes
//   OUTDIR/breaks.csv  every break in log order: step, time, edge, reference midpoint, whether it had
//                      a broken neighbour (a boundary sharing a tet) when it broke (front=1) or not
//                      (nucleation), and its stress right before this step's fracture stage: the
//                      averaged normal stress sum_t a_t n.sigma_t.n / A, the principal stresses of its
//                      tets (max sigma_1, min sigma_3, and those of the area-averaged tensor), the
//                      geometry r (from the load axis), depth Y - y, a(t) and r < a(t), and how fast
//                      it was loaded: the normal strain rate n.(B v).n averaged like the stress
//                      (edot_nn), the largest principal strain rate of that average (edot_1), and the
//                      normal stress's rise over the last 20 steps, per second (sdot_lag; the past u
//                      taken with the same gradients).
//                      Pre-break values: the fracture stage does not change u, so u after it is the
//                      u it decided on; the tets' gradients are set back to those of the broken set
//                      before this step (set_broken_tet_gradient) while the values are computed,
//                      then restored bit for bit.
//   OUTDIR/steps.csv   per step: sphere position/velocity, contact force (sphere momentum change / dt),
//                      exchanges, penetration, a = sqrt(R pen), surface particles within r < a and the
//                      mean/std of their vy, the largest sigma_1 of the top-surface tets under the
//                      contact (centroid r < a) and in the rim (a <= r < 1.5 a), breaks, nucleations.
//   OUTDIR/monitor.csv the top-surface tets (a corner on y = Y, centroid r < 10 um): id, centroid.
//   OUTDIR/monitor.f32 per step and monitored tet: sigma_1, sigma_3, sigma_yy (Pa, float32, row-major).
//   OUTDIR/fragments.csv every detached fragment at the end: particles, volume, reference centroid
//                      (r, depth), mean cell (volume / particles)^(1/3), the steps of the first and the
//                      last break on its boundary (the last one detached it) and how many of those
//                      breaks were nucleations.
//   OUTDIR/break_fragments.csv per break in log order: the fragments (Fragments::list indices, 0 the
//                      body) on its two sides at the end.
//   OUTDIR/summary.json first contact, separation, dt, counts.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/fragments.h"
#include "pdsfem/scene.h"
#include "pdsfem/simulation.h"
#include "physics/elastic_force.h"
#include "physics/griffith.h"
#include "simulation/simulation_impl.h"

namespace {

pdsfem::Simulation::Impl& impl_of(pdsfem::Simulation& s) { return s.internals(); }

struct Principal {
  double s1, s3;  // largest, smallest principal stress (Pa)
  double sig[6];  // xx yy zz yz xz xy (Pa)
};

void stress_of(const pdsfem::model::Model& m, std::int64_t t, const double* u, double sig[6]) {
  double e[6];
  pdsfem::physics::tet_strain(m, t, u, e);
  const double lam = m.material.lambda, mu = m.material.mu, tr = e[0] + e[1] + e[2];
  for (int i = 0; i < 3; ++i) sig[i] = lam * tr + 2 * mu * e[i];
  for (int i = 3; i < 6; ++i) sig[i] = mu * e[i];  // engineering shears
}

// n.eps.n for a strain in engineering shears (xx yy zz yz xz xy).
double normal_part(const double eps[6], const std::array<double, 3>& n) {
  return n[0] * n[0] * eps[0] + n[1] * n[1] * eps[1] + n[2] * n[2] * eps[2] + n[1] * n[2] * eps[3] +
         n[0] * n[2] * eps[4] + n[0] * n[1] * eps[5];
}

double normal_stress(const double sig[6], const std::array<double, 3>& n) {
  return n[0] * n[0] * sig[0] + n[1] * n[1] * sig[1] + n[2] * n[2] * sig[2] +
         2 * (n[1] * n[2] * sig[3] + n[0] * n[2] * sig[4] + n[0] * n[1] * sig[5]);
}

void principal_of(const double sig[6], double& s1, double& s3) {
  Eigen::Matrix3d a;
  a << sig[0], sig[5], sig[4], sig[5], sig[1], sig[3], sig[4], sig[3], sig[2];
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(a, Eigen::EigenvaluesOnly);
  s1 = es.eigenvalues()(2);
  s3 = es.eigenvalues()(0);
}

Principal tet_principal(const pdsfem::model::Model& m, std::int64_t t, const double* u) {
  Principal p{};
  stress_of(m, t, u, p.sig);
  principal_of(p.sig, p.s1, p.s3);
  return p;
}

std::array<double, 3> centroid(const pdsfem::model::Model& m, std::int64_t t) {
  std::array<double, 3> c{0, 0, 0};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i) c[i] += 0.25 * m.position[3 * m.tets[t][k] + i];
  return c;
}

}  // namespace

namespace {

// Every detached fragment and when its boundary broke (see the header).
void write_fragments(const std::string& path, const pdsfem::Simulation::Impl& s,
                     const std::vector<std::uint8_t>& break_front) {
  const auto& m = s.model;
  const auto& st = s.state;
  const pdsfem::analysis::Fragments fr = pdsfem::analysis::find_fragments(m, st.broken);
  const std::size_t count = fr.list.size();
  std::vector<double> centroid(3 * count, 0.0);
  for (std::int64_t n = 0; n < m.nodes; ++n)
    for (int i = 0; i < 3; ++i) centroid[3 * fr.component[n] + i] += m.position[3 * n + i];
  std::vector<std::int64_t> first(count, -1), last(count, -1), breaks(count, 0), nucleations(count, 0);
  for (std::size_t k = 0; k < st.break_edge.size(); ++k) {
    const std::int32_t e = st.break_edge[k];
    const std::int32_t a = fr.component[m.edges[e][0]], b = fr.component[m.edges[e][1]];
    if (a == b) continue;  // inside one piece
    for (std::int32_t c : {a, b}) {
      if (first[c] < 0) first[c] = st.break_step[k];
      last[c] = std::max(last[c], st.break_step[k]);
      ++breaks[c];
      if (!break_front[e]) ++nucleations[c];
    }
  }
  if (std::FILE* g = std::fopen((path.substr(0, path.rfind('/')) + "/break_fragments.csv").c_str(), "w")) {
    std::fprintf(g, "idx,side_a,side_b\n");
    for (std::size_t k = 0; k < st.break_edge.size(); ++k) {
      const std::int32_t e = st.break_edge[k];
      std::fprintf(g, "%zu,%d,%d\n", k, fr.component[m.edges[e][0]], fr.component[m.edges[e][1]]);
    }
    std::fclose(g);
  }
  const auto P = s.impact.impact_point;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return;
  std::fprintf(f, "fragment,particles,volume,x,y,z,r,depth,cell,first_step,last_step,boundary_breaks,nucleations\n");
  for (std::size_t c = 1; c < count; ++c) {
    const auto& g = fr.list[c];
    double x[3];
    for (int i = 0; i < 3; ++i) x[i] = centroid[3 * c + i] / static_cast<double>(g.nodes);
    const double r = std::hypot(x[0] - P[0], x[2] - P[2]);
    std::fprintf(f, "%zu,%ld,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%ld,%ld,%ld,%ld\n", c, static_cast<long>(g.nodes),
                 g.volume, x[0], x[1], x[2], r, P[1] - x[1], std::cbrt(g.volume / static_cast<double>(g.nodes)),
                 static_cast<long>(first[c]), static_cast<long>(last[c]), static_cast<long>(breaks[c]),
                 static_cast<long>(nucleations[c]));
  }
  std::fclose(f);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s SCENE.json OUTDIR [--threads N]\n", argv[0]);
    return 2;
  }
  const std::string out_dir = argv[2];
  int threads = 1;
  for (int i = 3; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--threads") threads = std::stoi(argv[i + 1]);
  auto scene = pdsfem::scene_from_file(argv[1]);
  if (!scene) {
    std::fprintf(stderr, "scene: %s\n", scene.status().message().c_str());
    return 1;
  }
  pdsfem::SimulationOptions opt;
  opt.threads = threads;
  auto created = pdsfem::Simulation::create(*scene, opt);
  if (!created) {
    std::fprintf(stderr, "create: %s\n", created.status().message().c_str());
    return 1;
  }
  std::unique_ptr<pdsfem::Simulation> sim = std::move(created).value();
  pdsfem::Simulation::Impl& s = impl_of(*sim);
  auto& m = s.model;
  auto& st = s.state;
  const double R = s.impact.radius;
  const auto P = s.impact.impact_point;  // (X/2, Y, Z - d)
  const double Y = P[1];
  const double tol = 1e-9 * m.box[1];
  auto radial = [&](double x, double z) { return std::sqrt((x - P[0]) * (x - P[0]) + (z - P[2]) * (z - P[2])); };

  // Top-surface nodes near the axis, and monitored top-surface tets.
  std::vector<std::int32_t> surf_nodes;
  for (std::int64_t n = 0; n < m.nodes; ++n)
    if (std::abs(m.position[3 * n + 1] - Y) <= tol && radial(m.position[3 * n], m.position[3 * n + 2]) < 15e-6)
      surf_nodes.push_back(static_cast<std::int32_t>(n));
  std::vector<std::int64_t> mon;
  std::vector<double> mon_r;
  for (std::int64_t t = 0; t < static_cast<std::int64_t>(m.tets.size()); ++t) {
    bool top = false;
    for (int k = 0; k < 4; ++k) top = top || std::abs(m.position[3 * m.tets[t][k] + 1] - Y) <= tol;
    if (!top) continue;
    auto c = centroid(m, t);
    double r = radial(c[0], c[2]);
    if (r < 10e-6) mon.push_back(t), mon_r.push_back(r);
  }
  {
    std::ofstream f(out_dir + "/monitor.csv");
    f << "tet,cx,cy,cz,r\n";
    for (std::size_t i = 0; i < mon.size(); ++i) {
      auto c = centroid(m, mon[i]);
      char line[160];
      std::snprintf(line, sizeof line, "%ld,%.6e,%.6e,%.6e,%.6e\n", static_cast<long>(mon[i]), c[0], c[1], c[2],
                    mon_r[i]);
      f << line;
    }
  }
  std::FILE* fmon = std::fopen((out_dir + "/monitor.f32").c_str(), "wb");
  std::FILE* fsteps = std::fopen((out_dir + "/steps.csv").c_str(), "w");
  std::FILE* fbreaks = std::fopen((out_dir + "/breaks.csv").c_str(), "w");
  if (!fmon || !fsteps || !fbreaks) {
    std::fprintf(stderr, "cannot write into %s\n", out_dir.c_str());
    return 1;
  }
  std::fprintf(fsteps,
               "step,time,sphere_y,sphere_vy,force,contacts,penetration,a,surf_in_a,surf_vy_mean,surf_vy_std,"
               "s1max_under,s1max_rim,breaks,nucleations\n");
  std::fprintf(fbreaks,
               "idx,step,time,edge,x,y,z,front,sigma_n_avg,s1_max,s1_min,s3_min,avg_s1,avg_s3,avg_sxx,avg_syy,avg_szz,"
               "avg_syz,avg_sxz,avg_sxy,ratio_strength,r,depth,a,inside,penetration,force,separated,edot_nn,edot_1,"
               "sdot_lag\n");

  std::vector<std::uint8_t> logged_broken(m.edges.size(), 0);  // the log replayed: broken before each break
  std::vector<std::uint8_t> break_front(m.edges.size(), 0);    // the break of each edge was on a front
  std::vector<float> row(3 * mon.size());
  constexpr int kLag = 20;                              // steps back for sdot_lag
  std::vector<std::vector<double>> u_past(kLag, st.u);  // ring buffer of end-of-step u
  std::int64_t nucleations = 0;
  double force_peak = 0;
  while (!s.finished()) {
    // The step's breaks happen inside the integrator, at the end-of-step positions (contact does
    // not move the glass, so the stresses below are those the breaks saw, with their gradients).
    const std::size_t before = st.break_edge.size();
    s.contact_start_stage();  // a penalty's first half kick
    s.integrate_stage();
    // contact_stage, with the exchange count kept (same operations as Simulation::Impl::contact_stage).
    pdsfem::physics::Sphere sph = s.sphere();
    pdsfem::physics::ContactOutcome out = s.contact->apply(st.u.data(), st.v.data(), sph, s.dt);
    s.set_sphere(sph);
    st.contact_loss += out.energy_loss;
    s.contact_stored = out.stored_energy;
    st.force_history.push_back(s.impact.mass * (sph.velocity[1] - s.sphere_vy_at_start) / s.dt);
    if (out.contacts > 0) {
      if (st.first_contact_time < 0) st.first_contact_time = st.time;
      st.last_contact_time = st.time;
      st.separation_time = -1;
    } else if (st.first_contact_time >= 0 && st.separation_time < 0 && sph.velocity[1] > 0) {
      st.separation_time = st.time;
    }
    const double force = st.force_history.back();
    force_peak = std::max(force_peak, force);
    const double pen = Y - (st.sphere.position[1] - R);
    const double a = pen > 0 ? std::sqrt(R * pen) : 0.0;

    // Surface particles under the contact; monitored tets (after the step's breaks).
    double sum = 0, sum2 = 0;
    int in_a = 0;
    for (std::int32_t n : surf_nodes)
      if (radial(m.position[3 * n], m.position[3 * n + 2]) < a) {
        double vy = st.v[3 * n + 1];
        sum += vy, sum2 += vy * vy, ++in_a;
      }
    const double mean = in_a ? sum / in_a : 0, sd = in_a ? std::sqrt(std::max(0.0, sum2 / in_a - mean * mean)) : 0;
    double s1_under = -1e300, s1_rim = -1e300;
    for (std::size_t i = 0; i < mon.size(); ++i) {
      Principal p = tet_principal(m, mon[i], st.u.data());
      row[3 * i] = static_cast<float>(p.s1), row[3 * i + 1] = static_cast<float>(p.s3);
      row[3 * i + 2] = static_cast<float>(p.sig[1]);
      if (mon_r[i] < a) s1_under = std::max(s1_under, p.s1);
      if (mon_r[i] >= a && mon_r[i] < 1.5 * a) s1_rim = std::max(s1_rim, p.s1);
    }
    std::fwrite(row.data(), sizeof(float), row.size(), fmon);

    if (s.fracture) s.fracture_stage();
    const std::size_t after = st.break_edge.size();
    int nuc_step = 0;
    if (after > before) {
      // The broken set before this step, and the tets whose gradients to set back.
      std::vector<std::uint8_t> old_broken = st.broken;
      for (std::size_t k = before; k < after; ++k) old_broken[st.break_edge[k]] = 0;
      for (std::size_t k = before; k < after; ++k) {
        const std::int32_t e = st.break_edge[k];
        bool front = false;
        for (std::int64_t q = m.edge_facet_begin[e]; q < m.edge_facet_begin[e + 1] && !front; ++q) {
          const std::int64_t t = m.edge_facets[q] / 6;
          for (int j = 0; j < 6; ++j) front = front || logged_broken[m.tet_edge[6 * t + j]];
        }
        logged_broken[e] = 1;
        break_front[e] = front ? 1 : 0;
        // Pre-step gradients of the tets round e, the values, then the current gradients back.
        std::vector<std::pair<std::int64_t, pdsfem::model::TetGradient>> saved;
        for (std::int64_t q = m.edge_facet_begin[e]; q < m.edge_facet_begin[e + 1]; ++q) {
          const std::int64_t t = m.edge_facets[q] / 6;
          saved.emplace_back(t, m.grad[t]);
          pdsfem::physics::set_broken_tet_gradient(m, old_broken, t);
        }
        pdsfem::physics::BoundaryRelease rel = pdsfem::physics::boundary_release(m, st.u.data(), e);
        const double sigma_n = rel.normal_stress_area / m.edge_area[e];
        double s1_max = -1e300, s1_min = 1e300, s3_min = 1e300, avg[6] = {0, 0, 0, 0, 0, 0}, wsum = 0;
        for (std::int64_t q = m.edge_facet_begin[e]; q < m.edge_facet_begin[e + 1]; ++q) {
          const std::int64_t t = m.edge_facets[q] / 6;
          Principal p = tet_principal(m, t, st.u.data());
          s1_max = std::max(s1_max, p.s1), s1_min = std::min(s1_min, p.s1), s3_min = std::min(s3_min, p.s3);
          const double w = m.facet_area[m.edge_facets[q]];
          for (int i = 0; i < 6; ++i) avg[i] += w * p.sig[i];
          wsum += w;
        }
        for (int i = 0; i < 6; ++i) avg[i] /= wsum;
        double as1, as3;
        principal_of(avg, as1, as3);
        // Loading rate: the strain rate from v, and the normal stress's rise from u kLag steps back.
        const auto& nrm = m.edge_normal[e];
        const std::vector<double>& u_lag = u_past[st.step % kLag];
        double edot[6] = {0, 0, 0, 0, 0, 0}, sig_lag[6] = {0, 0, 0, 0, 0, 0};
        for (std::int64_t q = m.edge_facet_begin[e]; q < m.edge_facet_begin[e + 1]; ++q) {
          const std::int64_t t = m.edge_facets[q] / 6;
          const double w = m.facet_area[m.edge_facets[q]] / wsum;
          double et[6], sl[6];
          pdsfem::physics::tet_strain(m, t, st.v.data(), et);
          stress_of(m, t, u_lag.data(), sl);
          for (int i = 0; i < 6; ++i) edot[i] += w * et[i], sig_lag[i] += w * sl[i];
        }
        const double edot_nn = normal_part(edot, nrm);
        double etens[6] = {edot[0], edot[1], edot[2], 0.5 * edot[3], 0.5 * edot[4], 0.5 * edot[5]};
        double edot_1, edot_3;
        principal_of(etens, edot_1, edot_3);
        const double sdot_lag =
            st.step >= kLag ? (normal_stress(avg, nrm) - normal_stress(sig_lag, nrm)) / (kLag * s.dt) : 0.0;
        for (auto& [t, g] : saved) m.grad[t] = g;

        const auto& ed = m.edges[e];
        double mid[3];
        for (int i = 0; i < 3; ++i) mid[i] = 0.5 * (m.position[3 * ed[0] + i] + m.position[3 * ed[1] + i]);
        const double r = radial(mid[0], mid[2]);
        if (!front) ++nucleations, ++nuc_step;
        std::fprintf(fbreaks,
                     "%zu,%ld,%.6e,%d,%.6e,%.6e,%.6e,%d,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,%.6e,"
                     "%.6e,%.6e,%.6e,%.6e,%d,%.6e,%.6e,%d,%.6e,%.6e,%.6e\n",
                     k, static_cast<long>(st.step), st.time, e, mid[0], mid[1], mid[2], front ? 1 : 0, sigma_n, s1_max,
                     s1_min, s3_min, as1, as3, avg[0], avg[1], avg[2], avg[3], avg[4], avg[5],
                     sigma_n / s.fracture->strength(e), r, Y - mid[1], a, r < a ? 1 : 0, pen, force,
                     st.separation_time >= 0 ? 1 : 0, edot_nn, edot_1, sdot_lag);
      }
    }
    s.observe_stage();
    u_past[st.step % kLag] = st.u;
    std::fprintf(fsteps, "%ld,%.6e,%.9e,%.6e,%.6e,%d,%.6e,%.6e,%d,%.6e,%.6e,%.6e,%.6e,%zu,%d\n",
                 static_cast<long>(st.step), st.time, st.sphere.position[1], st.sphere.velocity[1], force, out.contacts,
                 pen, a, in_a, mean, sd, s1_under, s1_rim, after - before, nuc_step);
  }
  std::fclose(fmon);
  std::fclose(fsteps);
  std::fclose(fbreaks);
  write_fragments(out_dir + "/fragments.csv", s, break_front);
  nlohmann::json sum = {{"dt", s.dt},
                        {"steps", st.step},
                        {"stop_reason", s.stop_reason},
                        {"first_contact_time", st.first_contact_time},
                        {"last_contact_time", st.last_contact_time},
                        {"separation_time", st.separation_time},
                        {"breaks", st.break_edge.size()},
                        {"nucleations", nucleations},
                        {"nucleations_engine", pdsfem::physics::count_nucleations(m, st.break_edge)},
                        {"force_peak", force_peak},
                        {"monitored_tets", mon.size()},
                        {"nodes", m.nodes},
                        {"tets", m.tets.size()},
                        {"impact_point", P},
                        {"radius", R},
                        {"box", m.box},
                        {"poisson_ratio", s.scene.glass.poisson_ratio},
                        {"young_modulus", s.scene.glass.young_modulus},
                        {"tensile_strength", s.scene.glass.tensile_strength},
                        {"contact_model", pdsfem::contact_model_name(s.scene.contact.model)}};
  std::ofstream(out_dir + "/summary.json") << sum.dump(2) << "\n";
  std::printf("%s\n", sum.dump().c_str());
  return 0;
}
