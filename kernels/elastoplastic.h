#pragma once
// Elastoplastic solids (paper section 3, model.md section 2): velocity gradients, the
// deviatoric stress rate with the Jaumann term (5, 8), the Drucker-Prager plastic multiplier
// (6), return mapping for granular material (Bui et al. 2008), the divergence of the deviatoric
// stress in the momentum equation (2), and artificial stress against the tensile instability
// (Monaghan 2000; Gray, Monaghan & Swift 2001).
#include <cstdint>

#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"

namespace mmsim {

/// Per-material constants of the stress model; model 0 means the material carries no
/// deviatoric stress (a fluid).
struct SolidMaterial {
    int model;             // 0 none, 1 elastic, 2 Drucker-Prager (plastic, granular)
    float shearModulus;    // G = E / (2 (1 + nu)) (7)
    float bulkModulus;     // K = E / (3 (1 - 2 nu)) (7)
    float alpha, beta;     // Drucker-Prager friction and dilatancy constants (Chen et al. 2012)
    float cohesion;        // gamma_c = 6 k_c cos phi / (sqrt 3 (3 - sin phi))
    int returnMapping;     // granular: scale the stress back onto the yield cone after each update
    int jaumann;           // 1: objective (Jaumann) rate; 0 only to show what it prevents
    float artificialStress;  // epsilon of the artificial stress; 0 turns it off
};

/// Drucker-Prager constants in 3D from friction angle phi, dilatancy psi (radians) and cohesion
/// k_c (Pa), Chen et al. 2012 (the paper's appendix B).
struct DruckerPrager {
    float alpha, beta, gammaC;
};
inline DruckerPrager druckerPragerConstants(double phi, double psi, double kc) {
    const double s3 = 1.7320508075688772;
    return DruckerPrager{float(2.0 * std::sin(phi) / (s3 * (3.0 - std::sin(phi)))),
                         float(2.0 * std::sin(psi) / (s3 * (3.0 - std::sin(psi)))),
                         float(6.0 * kc * std::cos(phi) / (s3 * (3.0 - std::sin(phi))))};
}

struct VelocityGradientArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    GridView grid;
    KernelParams kernel;
    Mat3* gradient;  // out: (grad u)_ab = du_a / dx_b
};

/// (grad u)_i = [sum_j V_j (u_j - u_i) (x) grad W_ij] L_i, with the spiky gradient (26) over
/// neighbours of the same material, and L_i = [sum_j V_j (x_j - x_i) (x) grad W_ij]^-1 the
/// first-order correction (Bonet & Lok 1999), so that a linear velocity field is differentiated
/// exactly even where the neighbourhood is cut by a free surface. Where the correction matrix
/// is near singular (a particle with few neighbours, or neighbours all in one plane: det below
/// 0.1 or an inverse entry beyond 4) the uncorrected sum is used.
MM_INLINE void computeVelocityGradient(int i, const VelocityGradientArgs& a) {
    const uint32_t mi = a.material[i];
    if (a.solids[mi].model == 0) {
        a.gradient[i] = zeroMat3();
        return;
    }
    const Vec3 xi = a.position[i], vi = a.velocity[i];
    Mat3 G = zeroMat3(), M = zeroMat3();
    forEachNeighbour(a.grid, a.position, xi, a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        const Vec3 grad = spikyGradW(a.kernel, xij, sqrtf(r2));
        const float Vj = a.mass[j] / a.density[j];
        addOuter(G, a.velocity[j] - vi, grad, Vj);
        addOuter(M, -1.0f * xij, grad, Vj);
    });
    const float d = det(M);
    if (d > 0.1f) {
        const Mat3 Minv = inverse(M, d);
        float largest = 0.0f;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) largest = fmaxf(largest, fabsf(Minv.m[r][c]));
        if (largest < 4.0f) {
            a.gradient[i] = mul(G, Minv);
            return;
        }
    }
    a.gradient[i] = G;
}

/// Rate of the deviatoric stress, equations (5), (6), (8), for stress s at pressure p:
///   ds/dt = 2 G e_dot - lambda_dot (G / sqrt J2) s + (w . s - s . w),
///   lambda_dot = (G / sqrt J2 s : e_dot + 3 K alpha tr eps_dot) / (G + 9 K alpha beta)   if f > 0,
/// with sqrt J2 = S / sqrt 2 and f = S / sqrt 2 - 3 alpha p - gamma_c (3). The plastic term is
/// written as the consistency condition of (3) and (4) gives it (Bui et al. 2008, eq. 20);
/// model.md's transcription of (5) drops its factor 2 G. Loading only: lambda_dot >= 0.
MM_INLINE SymTensor deviatoricStressRate(const SolidMaterial& m, const SymTensor& s, float p, const SymTensor& epsDot,
                                         const Mat3& spin) {
    const SymTensor eDot = deviatoric(epsDot);
    SymTensor rate = (2.0f * m.shearModulus) * eDot;
    if (m.model == 2) {
        const float sqrtJ2 = sqrtf(0.5f * ddot(s, s));
        const float f = sqrtJ2 - 3.0f * m.alpha * p - m.cohesion;
        if (f > 0.0f && sqrtJ2 > 0.0f) {
            const float g = m.shearModulus / sqrtJ2;
            float lambdaDot = (g * ddot(s, eDot) + 3.0f * m.bulkModulus * m.alpha * trace(epsDot)) /
                              (m.shearModulus + 9.0f * m.bulkModulus * m.alpha * m.beta);
            if (lambdaDot > 0.0f) rate = rate + (-lambdaDot * g) * s;
        }
    }
    if (m.jaumann) rate = rate + spinCommutator(spin, s);
    return rate;
}

/// Return mapping of Bui et al. 2008 for granular material: a stress outside the cone
/// sqrt J2 <= 3 alpha p + gamma_c is scaled back onto it (stress scaling); a state beyond the
/// apex (no confining pressure left) loses its deviatoric stress. Tension cracking, the shift of
/// the hydrostatic part back to the apex, acts on the pressure (see FluidMaterial's floor).
MM_INLINE SymTensor returnToYieldCone(const SolidMaterial& m, const SymTensor& s, float p) {
    const float limit = 3.0f * m.alpha * p + m.cohesion;
    if (limit <= 0.0f) return SymTensor{0, 0, 0, 0, 0, 0};
    const float sqrtJ2 = sqrtf(0.5f * ddot(s, s));
    if (sqrtJ2 <= limit) return s;
    return (limit / sqrtJ2) * s;
}

struct StressUpdateArgs {
    const uint32_t* material;
    const SolidMaterial* solids;
    const float* pressure;
    const Mat3* gradient;
    SymTensor* stress;
    float dt;
};

/// Leapfrog-consistent update of s over one step: the velocity gradient is that of the
/// half-step velocity at the new positions; s and S on the right-hand side of (5), (6) are
/// taken at the half step by a midpoint predictor (the paper's "s and S at the half-time step").
MM_INLINE void updateDeviatoricStress(int i, const StressUpdateArgs& a) {
    const SolidMaterial m = a.solids[a.material[i]];
    if (m.model == 0) return;
    const Mat3 L = a.gradient[i];
    const SymTensor epsDot = symmetricPart(L);
    Mat3 spin;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) spin.m[r][c] = 0.5f * (L.m[r][c] - L.m[c][r]);
    const float p = a.pressure[i];
    const SymTensor s0 = a.stress[i];
    const SymTensor half = s0 + (0.5f * a.dt) * deviatoricStressRate(m, s0, p, epsDot, spin);
    SymTensor s1 = s0 + a.dt * deviatoricStressRate(m, half, p, epsDot, spin);
    if (m.returnMapping) s1 = returnToYieldCone(m, s1, p);
    a.stress[i] = s1;
}

/// Artificial stress R_i of Gray et al. (2001): in the principal frame of the total stress
/// sigma = -p I + s, each tensile principal stress sigma_a > 0 contributes R_a = -eps sigma_a /
/// rho^2; compressive ones contribute nothing. Rotated back to the global frame.
MM_INLINE SymTensor artificialStressOf(float epsilon, const SymTensor& s, float p, float rho) {
    if (epsilon <= 0.0f) return SymTensor{0, 0, 0, 0, 0, 0};
    const SymTensor sigma{s.xx - p, s.yy - p, s.zz - p, s.xy, s.yz, s.xz};
    float eig[3];
    Mat3 V;
    symmetricEigen(sigma, eig, V);
    float r[3];
    for (int k = 0; k < 3; ++k) r[k] = eig[k] > 0.0f ? -epsilon * eig[k] / (rho * rho) : 0.0f;
    if (r[0] == 0.0f && r[1] == 0.0f && r[2] == 0.0f) return SymTensor{0, 0, 0, 0, 0, 0};
    return fromEigen(r, V);
}

struct StressForceArgs {
    const Vec3* position;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    const SymTensor* stress;
    const SymTensor* artificial;  // R of each particle
    GridView grid;
    KernelParams kernel;
    float spacingKernel;  // 1 / W(particle spacing), for f_ij = W(r) / W(dp)
    Vec3* acceleration;   // in/out: the stress divergence is added
};

/// a_i += sum_j m_j (s_i / rho_i^2 + s_j / rho_j^2 + f_ij^4 (R_i + R_j)) . grad W_ij over
/// neighbours of the same material: the div s / rho of (2) in the symmetric form that conserves
/// momentum, plus the artificial stress whose f^4 = (W(r) / W(dp))^4 repels only pairs pulled
/// closer than the spacing, against clumping under tension.
MM_INLINE void addStressDivergence(int i, const StressForceArgs& a) {
    const uint32_t mi = a.material[i];
    if (a.solids[mi].model == 0) return;
    const Vec3 xi = a.position[i];
    const float rhoi = a.density[i];
    const SymTensor si = (1.0f / (rhoi * rhoi)) * a.stress[i];
    const SymTensor Ri = a.artificial[i];
    Vec3 acc{0.0f, 0.0f, 0.0f};
    forEachNeighbour(a.grid, a.position, xi, a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        const float r = sqrtf(r2);
        const Vec3 grad = cubicGradW(a.kernel, xij, r);
        const float rhoj = a.density[j];
        SymTensor t = si + (1.0f / (rhoj * rhoj)) * a.stress[j];
        const float f = cubicW(a.kernel, r) * a.spacingKernel;
        const float f2 = f * f;
        t = t + (f2 * f2) * (Ri + a.artificial[j]);
        acc += a.mass[j] * mul(t, grad);
    });
    a.acceleration[i] += acc;
}

}  // namespace mmsim
