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
    const uint8_t* nearWall;  // per cell of the grid: 1 where a wall particle's lattice cell
                              // overlaps it (NeighbourGrid::markCellsTouchedByCubes); may be null
    int count;
};

/// Coulomb friction against walls: the walls' push a_n on a particle sets a limit mu |a_n| on
/// the tangential deceleration, which opposes the velocity along the wall (normal to the
/// push) and is capped at |u_t| / dt so that it stops a particle but never reverses it.
/// Unlike a wall viscosity it does not weaken as the spacing shrinks: what a granular floor
/// needs. A solid passes the walls' whole push too (`push`): the part of it that already
/// resists the sliding counts against the limit, since Coulomb bounds the walls' whole
/// resistance; a part along the motion leaves the limit whole, as it stands in for the body's
/// own missing pressure gradient (Adami et al. 2012). Returns the deceleration to add; zero at
/// the initial state (dt = 0).
MM_INLINE Vec3 wallFriction(Vec3 normalPush, Vec3 velocity, float mu, float dt,
                            Vec3 push = Vec3{0.0f, 0.0f, 0.0f}) {
    const float pushLength = length(normalPush);
    if (!(mu > 0.0f && dt > 0.0f && pushLength > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    const Vec3 n = (1.0f / pushLength) * normalPush;
    const Vec3 vt = velocity - dot(velocity, n) * n;
    const float speed = length(vt);
    if (!(speed > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    const float along = dot(push, vt) / speed;
    const float limit = mu * pushLength + (along < 0.0f ? along : 0.0f), stop = speed / dt;
    if (!(limit > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    return (-(limit < stop ? limit : stop) / speed) * vt;
}

/// Keeps a particle's centre out of the walls: a wall is the union of its particles' lattice
/// cells (cubes of side `spacing`, which tile a sampled box exactly). A centre inside a cell
/// goes out through the nearest of the cell's faces that no other wall cell covers, onto it,
/// and loses its velocity into the wall: an inelastic contact for the few particles that the
/// walls' pressure (Adami et al. 2012) did not stop in time. A cell with no open face (deep
/// inside a wall) keeps its particle: it has no near way out.
MM_INLINE void keepOutOfWalls(int i, Vec3* position, Vec3* velocity, const BoundaryView& walls, float spacing) {
    // A centre in a grid cell that no wall's lattice cell overlaps is inside none of them.
    if (walls.nearWall && !walls.nearWall[linearCell(walls.grid, cellOf(walls.grid, position[i]))]) return;
    const float half = 0.5f * spacing;
    for (int pass = 0; pass < 2; ++pass) {  // the second for a centre left on an edge by rounding
        const Vec3 x = position[i];
        bool inside = false;
        Vec3 c{0.0f, 0.0f, 0.0f};
        // Within the half diagonal of a cell, the farthest a centre inside it can be; both
        // searches reach less than a grid cell (H), so they visit only the cells they overlap.
        forEachNeighbourWithin(walls.grid, walls.position, x, 0.75f * spacing * spacing, [&](uint32_t b, Vec3 d, float) {
            if (!inside && fabsf(d.x) < half && fabsf(d.y) < half && fabsf(d.z) < half) {  // d = x - x_b
                inside = true;
                c = walls.position[b];
            }
        });
        if (!inside) return;
        // Faces covered by a neighbouring cell, bit 2k for -axis k, 2k + 1 for +axis k.
        int covered = 0;
        forEachNeighbourWithin(walls.grid, walls.position, c, 1.21f * spacing * spacing, [&](uint32_t, Vec3 d, float r2) {
            if (r2 < 0.81f * spacing * spacing) return;  // c itself (or a duplicate)
            for (int k = 0; k < 3; ++k)
                if (fabsf(at(d, k)) > 0.9f * spacing && r2 - at(d, k) * at(d, k) < 0.01f * spacing * spacing)
                    covered |= 1 << (2 * k + (at(d, k) < 0.0f ? 1 : 0));  // d = c - x_b: the cell is on the other side
        });
        int axis = -1;
        float side = 0.0f, nearest = 2.0f * spacing;
        for (int k = 0; k < 3; ++k)
            for (int s = 0; s < 2; ++s) {
                if (covered & (1 << (2 * k + s))) continue;
                const float outward = s ? 1.0f : -1.0f, depth = half - outward * (at(x, k) - at(c, k));
                if (depth < nearest) nearest = depth, axis = k, side = outward;
            }
        if (axis < 0) return;
        // Just outside the face, so that the next pass finds this cell no more.
        at(position[i], axis) = at(c, axis) + side * (half + 1e-4f * spacing);
        if (at(velocity[i], axis) * side < 0.0f) at(velocity[i], axis) = 0.0f;
    }
}

}  // namespace mmsim
