#pragma once
// Elastoplastic solids (paper section 3, model.md section 2): the deviatoric stress rate with
// the Jaumann term (5, 8), the Drucker-Prager plastic multiplier (6), return mapping for
// granular material (Bui et al. 2008), and artificial stress against the tensile instability
// (Monaghan 2000; Gray, Monaghan & Swift 2001). The velocity gradient these read and the force
// of the stress in the momentum equation (2) are in kernels/solid_operators.h (quadratic fit) and
// kernels/sph_stress_operators.h (SPH sums).
#include <cmath>
#include <cstdint>

#include "kernels/tensor.h"

namespace mmsim {

/// The stress model of a material.
enum class SolidModel : int {
    None,           // no deviatoric stress (a liquid)
    Elastic,        // Hooke's law with the Jaumann rate
    DruckerPrager,  // elastoplastic: plastic and granular materials
};

/// Per-material constants of the stress model.
struct SolidMaterial {
    SolidModel model;
    float shearModulus;    // G = E / (2 (1 + nu)) (7)
    float bulkModulus;     // K = E / (3 (1 - 2 nu)) (7)
    float alpha, beta;     // Drucker-Prager friction and dilatancy constants (Chen et al. 2012)
    float cohesion;        // gamma_c = 6 k_c cos phi / (sqrt 3 (3 - sin phi))
    int returnMapping;     // granular: scale the stress back onto the yield cone after each update
    int jaumann;           // 1: objective (Jaumann) rate; 0 only to show what it prevents
    float artificialStress;  // epsilon of the artificial stress; 0 turns it off
    float waveSpeed;       // P wave sqrt(c0^2 + 4 G / (3 rho0)), for the time-step bound (m/s)
    int quadraticFit;      // 1: the quadratic fit of kernels/solid_operators.h (stress_operators
                           // "quadratic_fit"); 0: the SPH sums of kernels/sph_stress_operators.h
    float hourglassControl;  // xi of the fit's hourglass damping (solid_operators.h); 0 turns it off
    float hourglassStiffness;  // alpha of the fit's hourglass stiffness, in G (solid_operators.h); 0 turns it off
};

/// Lame's shear modulus and the bulk modulus from Young's modulus E and Poisson's ratio nu (7).
inline double shearModulusOf(double E, double nu) { return E / (2.0 * (1.0 + nu)); }
inline double bulkModulusOf(double E, double nu) { return E / (3.0 * (1.0 - 2.0 * nu)); }

/// Speed of the P wave of a solid whose volumetric law has sound speed c0 and whose shear
/// modulus is G: sqrt(c0^2 + 4 G / (3 rho0)); the fastest wave the time step must resolve.
inline float pWaveSpeed(float c0, float G, float rho0) { return std::sqrt(c0 * c0 + 4.0f / 3.0f * G / rho0); }

/// Tension cracking: a granular material carries no tension beyond its cone's apex,
/// p >= -gamma_c / (3 alpha) (0 for cohesionless sand).
inline float tensionCrackingPressure(const SolidMaterial& m) { return -m.cohesion / (3.0f * m.alpha); }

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
    if (m.model == SolidModel::DruckerPrager) {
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
/// the hydrostatic part back to the apex, acts on the pressure (see WcsphMaterial's floor).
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
    const float* solidFraction;  // eta of the phase field; null without phase change
    SymTensor* stress;
    float dt;
};

/// Leapfrog-consistent update of s over one step: the velocity gradient is that of the
/// half-step velocity at the new positions; s and S on the right-hand side of (5), (6) are
/// taken at the half step by a midpoint predictor (the paper's "s and S at the half-time step").
/// s is the solid phase's stress: a fully melted particle holds none, so that material that
/// sets again carries stress only from the moment it sets.
MM_INLINE void updateDeviatoricStress(int i, const StressUpdateArgs& a) {
    const SolidMaterial m = a.solids[a.material[i]];
    if (m.model == SolidModel::None) return;
    if (a.solidFraction && a.solidFraction[i] == 0.0f) {
        a.stress[i] = SymTensor{0, 0, 0, 0, 0, 0};
        return;
    }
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

}  // namespace mmsim
