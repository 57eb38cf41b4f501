#pragma once
// The particles' mechanical energy, measured per frame (HDF5 attributes, run.json): what a run
// must not gain beyond the work gravity and the walls do on it.
#include <vector>

#include "kernels/vec3.h"
#include "solver/particle_store.h"

namespace mmsim {

struct Energy {
    double kinetic = 0.0;        // J, sum m |v|^2 / 2
    double gravitational = 0.0;  // J, -sum m g . x (zero at the origin)
    double elastic = 0.0;        // J, sum V s:s / (4 G): the solids' deviatoric strain energy (7)
    double total() const { return kinetic + gravitational + elastic; }
};

/// `shearModulus` per material (0 for liquids, which store no stress); V = m / rho.
Energy measureEnergy(const ParticleStore& particles, Vec3 gravity, const std::vector<float>& shearModulus);

}  // namespace mmsim
