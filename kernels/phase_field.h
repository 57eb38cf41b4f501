#pragma once
// Phase change (paper section 4, model.md sections 3-4): each particle's solid fraction eta
// (the liquid's is 1 - eta) evolves by the Allen-Cahn equation (20) driven by the unified
// free energy (25) with N = 2 phases, and trades latent heat with the temperature (22).
//
// With one material per particle, (25) is F = Z (T - T_m) / T_m (q(eta) - q(1 - eta)) + terms
// free of eta, Z = Z_01 the latent heat per volume of the solid-to-liquid transition and T_m
// its temperature. Treating eta_0 = eta and eta_1 = 1 - eta as the paper does, each by its own
// (20), gives (q' is symmetric about 1/2 for both q of the paper, so the two agree):
//   D eta / Dt = L_AC (xi^2 lap eta - Z (T - T_m) / T_m q'(eta)).
// A material that sets when heated (egg white and yolk: the solid is the phase stable above
// T_m) has Z_01 < 0. The heat equation (22) written with eta = eta_0 is
//   C_H dT/dt = div (C_T grad T) + Z d eta/dt,
// so melting (d eta < 0, Z > 0) and setting (d eta > 0, Z < 0) both take heat. Conduction is
// kernels/heat.h's; this adds the latent exchange after it, per particle.
//
// The latent exchange is stiff: with the mobility large enough for a sharp front, an explicit
// step overshoots T_m by more than the whole transition. It is solved implicitly in T for the
// bulk term (one particle's 2 x 2 linear system, exact), and the clamp of eta to [0, 1] (the
// post-correction of (21)) is followed by T from the eta actually taken, so that the enthalpy
// sum m (c T - (Z / rho) eta) is conserved exactly whatever the step.
//
// A mixture (23) follows (25) with its concentrations: sum_m c_m Z_m (T - T_m) / T_m is
// Z (T - T_mix) / T_mix with Z = sum c_m Z_m and Z / T_mix = sum c_m Z_m / T_m, and its
// heat capacity is C_H = sum c_m C_H,m (volume fractions c_m).
#include <cstdint>

#include "kernels/mixture.h"

#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"

namespace mmsim {

/// The interpolating function q of (25): which one a material takes.
enum class PhaseInterpolation : int {
    Linear,  // q = eta: the bulk term acts everywhere (one material starting in one phase)
    Smooth,  // q = eta^2 (3 - 2 eta): q' = 0 at pure phases, change starts at interfaces
};

struct PhaseMaterial {
    int evolves;                 // 0: this material's phase is held (mobility 0, or no transition)
    PhaseInterpolation interpolation;
    float transitionTemperature; // T_m, K
    float latentHeat;            // Z = Z_01 per unit volume, J/m^3; negative for materials that set
    float latentOverCapacity;    // Z / C_H = (Z / rho) / c, K: the temperature a full transition takes
    float mobility;              // L_AC, m^3 / (J s)
    float gradientEnergy;        // xi^2, J/m
    int irreversible;            // 1: eta moves only towards the phase stable above T_m (egg protein
                                 // does not uncook)
    float volumetricHeatCapacity;  // C_H = rho c, J/(m^3 K), of every material, for mixtures
};

/// dq/d eta.
MM_INLINE float interpolationSlope(PhaseInterpolation q, float eta) {
    return q == PhaseInterpolation::Linear ? 1.0f : 6.0f * eta * (1.0f - eta);
}

struct PhaseRateArgs {
    const Vec3* position;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const float* solidFraction;
    const PhaseMaterial* materials;
    GridView grid;
    KernelParams kernel;
    float* scale;      // s_i of computePhaseScale
    float* laplacian;  // out: lap eta, 1/m^2
};

/// s_i of brookshawScale (kernels/sph_kernel.h) over the neighbours the phase diffuses to:
/// those of the same material.
MM_INLINE void computePhaseScale(int i, const PhaseRateArgs& a) {
    const uint32_t mi = a.material[i];
    float moment = 0.0f;
    forEachNeighbour(a.grid, a.position, a.position[i], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 > 0.0f && a.material[j] == mi) moment += a.mass[j] / a.density[j] * brookshawMoment(a.kernel, xij, r2);
    });
    a.scale[i] = brookshawScale(moment);
}

/// lap eta_i = 2 sum_j V_j (eta_i - eta_j) x_ij . grad W_ij / (r_ij^2 + 0.01 h^2) over neighbours
/// of the same material (Brookshaw 1985): the form of kernels/heat.h, whose pair terms are
/// antisymmetric, each scaled by (s_i + s_j) / 2. Phases do not diffuse into another material or
/// into walls (zero flux).
MM_INLINE void computePhaseLaplacian(int i, const PhaseRateArgs& a) {
    const uint32_t mi = a.material[i];
    if (!a.materials[mi].evolves) {
        a.laplacian[i] = 0.0f;
        return;
    }
    const float ei = a.solidFraction[i];
    float lap = 0.0f;
    forEachNeighbour(a.grid, a.position, a.position[i], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        lap -= 0.5f * (a.scale[i] + a.scale[j]) * a.mass[j] / a.density[j] * (ei - a.solidFraction[j]) *
               brookshawWeight(a.kernel, xij, r2);
    });
    a.laplacian[i] = lap;
}

/// The phase constants of particle i: its material's, or with concentrations the mixture of
/// every material's latent heat, transition and heat capacity (23, 25), the rest its material's.
MM_INLINE PhaseMaterial phaseMaterialAt(uint32_t i, const uint32_t* material, const PhaseMaterial* materials,
                                        const MixtureView& mix) {
    PhaseMaterial m = materials[material[i]];
    if (!mix.concentration || !m.evolves) return m;
    const float* c = mix.concentration + i * uint32_t(mix.count);
    float Z = 0.0f, drive = 0.0f, capacity = 0.0f, mobility = 0.0f, xi2 = 0.0f;
    for (int k = 0; k < mix.count; ++k) {
        const PhaseMaterial& mk = materials[k];
        Z += c[k] * mk.latentHeat;
        if (mk.latentHeat != 0.0f) drive += c[k] * mk.latentHeat / mk.transitionTemperature;
        capacity += c[k] * mk.volumetricHeatCapacity;
        mobility += c[k] * mk.mobility;
        xi2 += c[k] * mk.gradientEnergy;
    }
    m.latentHeat = Z;
    // Without latent heat the bulk term is 0 whatever T_m; keep the material's.
    if (drive != 0.0f) m.transitionTemperature = Z / drive;
    m.latentOverCapacity = Z / capacity;
    m.mobility = mobility;
    m.gradientEnergy = xi2;
    return m;
}

/// One step of (20) and the latent part of (22) for particle i, after conduction has taken the
/// temperature to T*. With b = dt L xi^2 lap eta and s = dt L Z q'(eta) / T_m:
///   eta' = eta + b - s (T' - T_m),   T' = T* + (Z / C_H) (eta' - eta),
/// solved for T', then eta' clamped to [0, 1] (and, for an irreversible change, to the side of
/// eta towards the phase stable above T_m: up where Z < 0, down where Z > 0) and T' taken from
/// the clamped eta'.
MM_INLINE void updatePhase(int i, const uint32_t* material, const PhaseMaterial* materials, const MixtureView& mix,
                           const float* laplacian, float* solidFraction, float* temperature, float dt) {
    const PhaseMaterial m = phaseMaterialAt(uint32_t(i), material, materials, mix);
    if (!m.evolves) return;
    const float eta = solidFraction[i];
    const float T = temperature[i];
    const float b = dt * m.mobility * m.gradientEnergy * laplacian[i];
    const float s = dt * m.mobility * m.latentHeat * interpolationSlope(m.interpolation, eta) / m.transitionTemperature;
    const float k = m.latentOverCapacity;
    // T' (1 + s k) = T* + k (b + s T_m); s k = dt L Z^2 q' / (T_m C_H) >= 0, so this never divides by 0.
    const float Tnew = (T + k * (b + s * m.transitionTemperature)) / (1.0f + s * k);
    float etaNew = eta + b - s * (Tnew - m.transitionTemperature);
    etaNew = etaNew < 0.0f ? 0.0f : etaNew > 1.0f ? 1.0f : etaNew;
    if (m.irreversible) etaNew = m.latentHeat < 0.0f ? fmaxf(etaNew, eta) : fminf(etaNew, eta);
    solidFraction[i] = etaNew;
    temperature[i] = T + k * (etaNew - eta);
}

}  // namespace mmsim
