// Internal elastic forces f = -dW/du of the (possibly broken) particle model, and its strain energy.
// Arrays are packed xyz, 3 * nodes long. Deterministic for any thread count (block schedule).
#pragma once

#include <vector>

#include "model/model.h"

namespace pdsfem::physics {

// Overwrites f with the elastic forces of displacement u. Call inside or outside a parallel
// region; it opens its own when called outside. With `tet_energy` (one value a tet), the sweep also
// writes each tet's strain energy there, with tet_strain_energy's bits: a sample of the strain
// energy then costs a sum (strain_energy_of) instead of a second pass over the tets.
void elastic_forces(const model::Model& m, const double* u, double* f, double* tet_energy = nullptr);

// The forces of one part of the schedule (a rank's tets): f is zeroed on the nodes the part touches
// and receives those tets' forces there, in the schedule's order, so that on every node all of
// whose tets are in the part it holds elastic_forces' bits. Other nodes' f is left as it was; with
// `tet_energy`, the part's tets' strain energies are written there (elastic_forces' bits).
void elastic_forces_of(const model::Model& m, const model::ScheduleSubset& part, const double* u, double* f,
                       double* tet_energy = nullptr);

// Tets a lane group of the sweep takes: 8 where the CPU has AVX-512 (F, VL, DQ, BW), else 4, unless
// set_force_sweep_lanes chose otherwise. Every width gives the scalar sweep's bits.
int force_sweep_lanes();

// For tests and benchmarks, process-wide: 4, 8 (false where the CPU lacks AVX-512), or 0 for the
// CPU's widest. Not to be called while a sweep runs.
bool set_force_sweep_lanes(int lanes);

// The same forces one tet at a time on one thread: the reference that the vectorised, threaded
// sweep must match bit for bit.
void elastic_forces_scalar(const model::Model& m, const double* u, double* f);

// One tet's forces on its four nodes, f[3 a + i] on its local node a, from its nodes'
// displacements u[3 a + i] and a gradient g (its own, or the one it had before a break): the
// sweep's arithmetic, unscattered.
void tet_nodal_forces(const model::Material& mat, const model::TetGradient& g, const double u[12], double f[12]);

// Strain energy 1/2 sum_t V_t sigma_t : eps_t (J), summed in schedule order.
double strain_energy(const model::Model& m, const double* u);
// The same sum of per-tet energies that elastic_forces wrote (the same bits as strain_energy at
// that sweep's u).
double strain_energy_of(const model::Model& m, const double* tet_energy);

// Strain energy of one tet (J).
double tet_strain_energy(const model::Model& m, std::int64_t tet, const double* u);

// Strain (Voigt: xx, yy, zz, yz, xz, xy with engineering shears) of one tet.
void tet_strain(const model::Model& m, std::int64_t tet, const double* u, double eps[6]);

}  // namespace pdsfem::physics
