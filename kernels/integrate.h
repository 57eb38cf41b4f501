#pragma once
// Leapfrog in kick-drift-kick form (velocity Verlet): symplectic for conservative forces, one
// force evaluation per step, and second order even though dt changes between steps (each step
// is its own symmetric map).
#include "kernels/vec3.h"

namespace mmsim {

/// v += (dt / 2) a: the half kicks that open and close a step.
MM_INLINE void halfKick(int i, Vec3* velocity, const Vec3* acceleration, float dt) {
    velocity[i] += (0.5f * dt) * acceleration[i];
}

/// x += dt v, with v at the half step.
MM_INLINE void drift(int i, Vec3* position, const Vec3* velocity, float dt) {
    position[i] += dt * velocity[i];
}

}  // namespace mmsim
