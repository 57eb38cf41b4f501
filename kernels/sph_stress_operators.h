#pragma once
// The paper's operators for solids (equation 26; Bui et al. 2008), the default
// (stress_operators = "sph"): SPH sums for the velocity gradient and the divergence of the
// deviatoric stress; pressure and continuity stay with the WCSPH pass. Granular matter takes
// only these: flowing sand breaks into sheets and single grains, where the quadratic fit
// (kernels/solid_operators.h) has no spread in some direction (a sand column with it exploded
// 0.14 s after release), while the yield cone bounds a granular stress, so the spin that these
// sums read as strain at edges does not build up there.
#include <cstdint>

#include "kernels/elastoplastic.h"
#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"

namespace mmsim {

/// (grad u)_i = [sum_j V_j (u_j - u_i) (x) grad W_ij] L_i, with the spiky gradient (26) over
/// neighbours of the same material, and L_i = [sum_j V_j (x_j - x_i) (x) grad W_ij]^-1 the
/// first-order correction (Bonet & Lok 1999), so that a linear velocity field is differentiated
/// exactly even where the neighbourhood is cut by a free surface. Where the correction matrix
/// is near singular (a particle with few neighbours, or neighbours all in one plane: det below
/// 0.1 or an inverse entry beyond 4) the uncorrected sum is used.
/// With a phase field, this is the solid phase's gradient (26): each pair counts by its solid
/// share (eta_i + eta_j) / 2, and the correction stays that of the whole neighbourhood, so that
/// a particle among melt reads a gradient that fades with the melt.
MM_INLINE Mat3 sphVelocityGradient(int i, const Vec3* position, const Vec3* velocity, const float* mass,
                                   const float* density, const uint32_t* material, const float* solidFraction,
                                   const GridView& grid, const KernelParams& kernel) {
    const uint32_t mi = material[i];
    const Vec3 xi = position[i], vi = velocity[i];
    const float etai = solidFraction ? solidFraction[i] : 1.0f;
    Mat3 G = zeroMat3(), M = zeroMat3();
    forEachNeighbour(grid, position, xi, kernel.H * kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || material[j] != mi) return;
        const Vec3 grad = spikyGradW(kernel, xij, sqrtf(r2));
        const float Vj = mass[j] / density[j];
        const float share = solidFraction ? 0.5f * (etai + solidFraction[j]) : 1.0f;
        addOuter(G, velocity[j] - vi, grad, share * Vj);
        addOuter(M, -1.0f * xij, grad, Vj);
    });
    const float d = det(M);
    if (d > 0.1f) {
        const Mat3 Minv = inverse(M, d);
        float largest = 0.0f;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) largest = fmaxf(largest, fabsf(Minv.m[r][c]));
        if (largest < 4.0f) return mul(G, Minv);
    }
    return G;
}

/// sum_j m_j (s_i / rho_i^2 + s_j / rho_j^2 + f_ij^4 (R_i + R_j)) . grad W_ij over neighbours
/// of the same material: the div s / rho of (2) in the symmetric form that conserves momentum,
/// plus the artificial stress (Gray et al. 2001) whose f^4 = (W(r) / W(dp))^4 repels pairs
/// pulled closer than the spacing, against clumping under tension.
/// With a phase field the deviatoric stress is blended by phase (24): eta s, the liquid's share
/// being the viscosity of the WCSPH pass; the artificial stress, a solid's, is weighed alike.
MM_INLINE Vec3 sphStressDivergence(int i, const Vec3* position, const float* mass, const float* density,
                                   const uint32_t* material, const float* solidFraction, const SymTensor* stress,
                                   const SymTensor* artificial, const GridView& grid, const KernelParams& kernel,
                                   float spacingKernel, float* closestWeight = nullptr) {
    const uint32_t mi = material[i];
    const Vec3 xi = position[i];
    const float rhoi = density[i];
    const float etai = solidFraction ? solidFraction[i] : 1.0f;
    const SymTensor si = (etai / (rhoi * rhoi)) * stress[i];
    const SymTensor Ri = etai * artificial[i];
    Vec3 acc{0.0f, 0.0f, 0.0f};
    float closest = 0.0f;
    forEachNeighbour(grid, position, xi, kernel.H * kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || material[j] != mi) return;
        const float r = sqrtf(r2);
        const float rhoj = density[j];
        const float etaj = solidFraction ? solidFraction[j] : 1.0f;
        SymTensor t = si + (etaj / (rhoj * rhoj)) * stress[j];
        const float f = kernelW(kernel, r) * spacingKernel;
        const float f2 = f * f;
        const SymTensor R = Ri + etaj * artificial[j];
        t = t + (f2 * f2) * R;
        acc += mass[j] * mul(t, kernelGradW(kernel, xij, r));
        if (closestWeight && f2 * f2 > closest && ddot(R, R) > 0.0f) closest = f2 * f2;
    });
    if (closestWeight) *closestWeight = closest;
    return acc;
}

}  // namespace mmsim
