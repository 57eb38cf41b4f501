#pragma once
// Static boundary particles as the kernels see them: sampled walls, floors and boxes.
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

}  // namespace mmsim
