#pragma once
// Static boundary particles as the kernels see them (sampled walls, floors and boxes), and
// Coulomb friction against them.
#include "kernels/neighbour_grid.h"

namespace mmsim {

struct BoundaryView {
    const Vec3* position;
    const float* volume;     // V_b (m^3)
    const float* viscosity;  // Monaghan alpha against this wall; 0 = free slip
    const float* friction;   // Coulomb friction coefficient mu of this wall; 0 = none
    float* pressure;         // p_b, extrapolated from the fluid each step (Pa)
    float* densityRatio;     // rho_b / rho0 from p_b through the Tait equation
    GridView grid;
    int count;
};

/// Coulomb friction against walls: the walls' push a_n on a particle sets a limit mu |a_n| on
/// the tangential deceleration, which opposes the velocity along the wall (normal to the
/// push) and is capped at |u_t| / dt so that it stops a particle but never reverses it.
/// Unlike a wall viscosity it does not weaken as the spacing shrinks: what a granular floor
/// needs. Returns the deceleration to add; zero at the initial state (dt = 0).
MM_INLINE Vec3 wallFriction(Vec3 push, Vec3 velocity, float mu, float dt) {
    const float pushLength = length(push);
    if (!(mu > 0.0f && dt > 0.0f && pushLength > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    const Vec3 n = (1.0f / pushLength) * push;
    const Vec3 vt = velocity - dot(velocity, n) * n;
    const float speed = length(vt);
    if (!(speed > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    const float limit = mu * pushLength, stop = speed / dt;
    return (-(limit < stop ? limit : stop) / speed) * vt;
}

}  // namespace mmsim
