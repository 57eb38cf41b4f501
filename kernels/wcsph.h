#pragma once
// Weakly compressible SPH (model.md section 1): density by summation, the Tait equation of
// state, symmetric pressure forces, Monaghan's artificial viscosity, Morris' laminar viscosity,
// gravity, and particle boundaries (Akinci et al. 2012 with pressure mirroring).
#include <cstdint>

#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"

namespace mmsim {

/// Per-material constants the fluid pass reads; one entry per scene material.
struct FluidMaterial {
    float restDensity;          // rho0 (kg/m^3)
    float taitStiffness;        // B = rho0 c0^2 / 7 (Pa)
    float soundSpeed;           // c0 (m/s)
    float artificialViscosity;  // Monaghan alpha (dimensionless)
    float kinematicViscosity;   // nu (m^2/s)
    int clampNegativePressure;  // 1 for liquids: a free surface must not pull (tensile instability)
};

/// Static boundary particles: sampled walls, floors and boxes.
struct BoundaryView {
    const Vec3* position;
    const float* volume;     // V_b (m^3)
    const float* viscosity;  // Monaghan alpha against this wall; 0 = free slip
    GridView grid;
    int count;
};

/// Tait equation (Becker & Teschner 2007): p = B ((rho / rho0)^7 - 1). The power is written as
/// products so that both backends round it the same way.
MM_INLINE float taitPressure(const FluidMaterial& m, float rho) {
    const float r = rho / m.restDensity;
    const float r2 = r * r;
    const float r7 = r2 * r2 * r2 * r;
    float p = m.taitStiffness * (r7 - 1.0f);
    if (m.clampNegativePressure && p < 0.0f) p = 0.0f;
    return p;
}

struct DensityArgs {
    const Vec3* position;
    const float* mass;
    const uint32_t* material;
    const FluidMaterial* materials;
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    float* density;
    float* pressure;
};

/// rho_i = sum_j m_j W_ij + rho0_i sum_b V_b W_ib, then p_i from the Tait equation.
/// Summation rather than the continuity equation: it conserves mass exactly, does not drift
/// over long runs, and settles to hydrostatic equilibrium; its deficit at a free surface is
/// handled by clamping negative liquid pressure.
MM_INLINE void computeDensityPressure(int i, const DensityArgs& a) {
    const Vec3 xi = a.position[i];
    const float H2 = a.kernel.H * a.kernel.H;
    float rho = 0.0f;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3, float r2) {
        rho += a.mass[j] * cubicW(a.kernel, sqrtf(r2));
    });
    const FluidMaterial mi = a.materials[a.material[i]];
    float boundarySum = 0.0f;
    if (a.boundary.count > 0)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3, float r2) {
            boundarySum += a.boundary.volume[b] * cubicW(a.kernel, sqrtf(r2));
        });
    rho += mi.restDensity * boundarySum;
    a.density[i] = rho;
    a.pressure[i] = taitPressure(mi, rho);
}

struct ForceArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const float* pressure;
    const uint32_t* material;
    const FluidMaterial* materials;
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    Vec3 gravity;
    Vec3* acceleration;
};

/// Monaghan (1992) artificial viscosity Pi_ij for an approaching pair (v_ij . x_ij < 0), with
/// h = H / 2 the smoothing length and eps = 0.01 h^2 against division by zero.
MM_INLINE float artificialViscosity(float alpha, float c, float rhoMean, float h, Vec3 vij, Vec3 xij,
                                    float r2) {
    const float vx = dot(vij, xij);
    if (vx >= 0.0f || alpha <= 0.0f) return 0.0f;
    const float mu = h * vx / (r2 + 0.01f * h * h);
    return -alpha * c * mu / rhoMean;
}

/// Momentum equation (1) for a fluid: Du/Dt = -grad p / rho + nu lap u + g, as
///   a_i = g - sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2 + Pi_ij) grad W_ij
///           + sum_j (m_j / rho_j) (nu_i + nu_j) (x_ij . grad W_ij) / (r^2 + 0.01 h^2) v_ij
///           - sum_b rho0_i V_b (p_i / rho_i^2 + p_i / rho0_i^2 + Pi_ib) grad W_ib.
/// The symmetric pressure form conserves linear momentum; the boundary mirrors the particle's
/// own pressure (Akinci et al. 2012), and the viscous Laplacian is Morris et al. (1997).
MM_INLINE void computeFluidAcceleration(int i, const ForceArgs& a) {
    const Vec3 xi = a.position[i];
    const Vec3 vi = a.velocity[i];
    const float rhoi = a.density[i];
    const float pi = a.pressure[i];
    const FluidMaterial mi = a.materials[a.material[i]];
    const float h = 0.5f * a.kernel.H;
    const float H2 = a.kernel.H * a.kernel.H;
    const float pri = pi / (rhoi * rhoi);

    Vec3 acc = a.gravity;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;  // self
        const float r = sqrtf(r2);
        const Vec3 grad = cubicGradW(a.kernel, xij, r);
        const FluidMaterial mj = a.materials[a.material[j]];
        const float rhoj = a.density[j];
        const Vec3 vij = vi - a.velocity[j];
        const float alpha = 0.5f * (mi.artificialViscosity + mj.artificialViscosity);
        const float c = 0.5f * (mi.soundSpeed + mj.soundSpeed);
        const float Pi = artificialViscosity(alpha, c, 0.5f * (rhoi + rhoj), h, vij, xij, r2);
        const float prj = a.pressure[j] / (rhoj * rhoj);
        acc -= (a.mass[j] * (pri + prj + Pi)) * grad;
        const float nu = mi.kinematicViscosity + mj.kinematicViscosity;
        if (nu > 0.0f)
            acc += (a.mass[j] / rhoj * nu * dot(xij, grad) / (r2 + 0.01f * h * h)) * vij;
    });
    if (a.boundary.count > 0) {
        const float prMirror = pri + pi / (mi.restDensity * mi.restDensity);
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            const float r = sqrtf(r2);
            const Vec3 grad = cubicGradW(a.kernel, xib, r);
            const float Pi =
                artificialViscosity(a.boundary.viscosity[b], mi.soundSpeed, rhoi, h, vi, xib, r2);
            acc -= (mi.restDensity * a.boundary.volume[b] * (prMirror + Pi)) * grad;
        });
    }
    a.acceleration[i] = acc;
}

}  // namespace mmsim
