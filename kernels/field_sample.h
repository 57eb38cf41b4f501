#pragma once
// SPH fields of the particles evaluated at arbitrary points (the voxel centres of the render
// caches): the interpolant A(x) = sum_j m_j / rho_j A_j W(x - x_j) with the solver's own smoothing
// kernel, model.md section 1. For the density itself this is rho(x) = sum_j m_j W(x - x_j),
// whose integral over space is the particles' total mass exactly (each W integrates to 1).
#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"

namespace mmsim {

struct FieldSampleArgs {
    const Vec3* point;       // where to evaluate
    const Vec3* position;    // particles, in grid order
    const float* mass;
    const uint32_t* material;
    const Vec3* velocity;    // null: no velocity asked for
    GridView grid;
    KernelParams kernel;
    int onlyMaterial;        // -1: every particle; else the density of that material alone
    float* density;          // out: kg/m^3
    Vec3* meanVelocity;      // out (when velocity is set): sum m_j u_j W / sum m_j W, m/s
};

/// rho(x) of all particles or of one material: a material's share rho_k(x) / rho(x) is its
/// mass concentration at x (the concentration grids).
MM_INLINE void sampleFields(int k, const FieldSampleArgs& a) {
    const Vec3 x = a.point[k];
    float rho = 0.0f;
    Vec3 momentum{0.0f, 0.0f, 0.0f};
    forEachNeighbour(a.grid, a.position, x, a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3, float r2) {
        if (a.onlyMaterial >= 0 && a.material[j] != uint32_t(a.onlyMaterial)) return;
        const float w = a.mass[j] * kernelW(a.kernel, sqrtf(r2));
        rho += w;
        if (a.velocity) momentum += w * a.velocity[j];
    });
    a.density[k] = rho;
    if (a.velocity) a.meanVelocity[k] = rho > 0.0f ? momentum * (1.0f / rho) : Vec3{0.0f, 0.0f, 0.0f};
}

struct FieldAverageArgs {
    const Vec3* point;
    const Vec3* position;  // particles, in grid order
    const float* mass;
    const float* value;    // the scalar field averaged
    GridView grid;
    KernelParams kernel;
    float* average;        // out: sum m_j A_j W / sum m_j W; 0 where no particle reaches
};

/// The mass-weighted average of a scalar particle field at x (the temperature grid): what the
/// particles around x carry, without the deficit a plain interpolant has at a free surface.
MM_INLINE void sampleAverage(int k, const FieldAverageArgs& a) {
    float weight = 0.0f, sum = 0.0f;
    forEachNeighbour(a.grid, a.position, a.point[k], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3, float r2) {
        const float w = a.mass[j] * kernelW(a.kernel, sqrtf(r2));
        weight += w;
        sum += w * a.value[j];
    });
    a.average[k] = weight > 0.0f ? sum / weight : 0.0f;
}

}  // namespace mmsim
