#pragma once
// Concentrations (paper section 4, model.md section 3): each particle carries the volume
// fractions c_m of the scene's M materials, evolved by the Cahn-Hilliard equations (18, 19)
//   D c_m / Dt = div (sum_n M_mn grad mu_n),  mu_m = dF/dc_m - xi^2 lap c_m,
// with the degenerate mobility M_mn = L (c_m delta_mn - c_m c_n) (Yang et al. 2015), whose rows
// sum to zero so that sum_m c_m = 1 holds by construction, and the free energy's concentration
// part (25) plus a regular-solution term (the paper's (25) alone is convex: it always mixes):
//   f(c) = sum_m (R T / V_M) c_m ln c_m + sum_{m<n} chi_mn c_m c_n,  chi_mn = (chi_m + chi_n) / 2.
// Between two particles the mobility is taken at the logarithmic means Lambda_m of their
// concentrations, M_mn = L (Lambda_m delta_mn - Lambda_m Lambda_n / sum Lambda): symmetric,
// positive semi-definite, rows summing to zero, and with it the entropy part of M dmu is exactly
// Fick's L (R T / V_M) dc_m, which has no singularity at c = 0 (the log's stiffness would bound
// the step by c). So the entropy part is taken in that form and the rest,
// mu'_m = sum_n chi_mn c_n + Z_m (T - T_m) / T_m (q(eta) - q(1 - eta)) - xi^2 lap c_m, through
// the matrix (the middle term is (25)'s phase part, for materials with a latent heat Z_m: above
// T_m a solid particle's material has the higher potential and moves into the liquid, which is
// how a solid dissolves): the pair sums are a gradient flow of the discrete free energy, which
// cannot rise. Laplacians are Brookshaw's (kernels/heat.h).
// Volume fractions make the paper's linear mixture of densities (23) exact: a particle keeps
// its rest volume V0 = m / rho0_mix while its concentrations change, and its mass and density
// follow its mixture's. Every pair's exchange is antisymmetric in V0 c_m, so each material's
// mass sum_i V0_i c_m,i rho0_m is conserved to float rounding.
#include <cstdint>

#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"

namespace mmsim {

/// At most this many materials carry concentrations (the paper's scenes have up to four).
constexpr int kMaxConcentrations = 8;

struct ConcentrationMaterial {
    float mobility;        // L_CH, m^5 / (J s); 0: its particles exchange nothing
    float molarVolume;     // V_M, m^3/mol
    float mixingEnergy;    // chi, J/m^3
    float gradientEnergy;  // xi^2, J/m
    float latentHeat;      // Z_m of (25), J/m^3 (negative for materials that set); 0: no phase part
    float transitionTemperature;   // T_m, K
    int smoothInterpolation;       // q = eta^2 (3 - 2 eta) (1) or q = eta (0)
};

/// q(eta) - q(1 - eta) of (25).
MM_INLINE float phaseContrast(float eta, int smooth) {
    auto q = [smooth](float e) { return smooth ? e * e * (3.0f - 2.0f * e) : e; };
    return q(eta) - q(1.0f - eta);
}

constexpr float kGasConstant = 8.314462618f;  // R_G, J / (mol K)

struct ConcentrationArgs {
    const Vec3* position;
    const float* mass;
    const float* density;
    const float* concentration;  // M per particle
    const float* temperature;    // null: ambientTemperature everywhere
    float ambientTemperature;    // K
    const float* solidFraction;  // eta; null: no phase part in the potential
    const ConcentrationMaterial* materials;
    const float* restDensity;    // rho0 of each material, kg/m^3
    int count;                   // M
    GridView grid;
    KernelParams kernel;
    float* scale;                // s_i of computeConcentrationScale
    float* potential;            // pass 1 out: mu'_m, M per particle, J/m^3
    float* rate;                 // pass 2 out: dc_m/dt, M per particle, 1/s
};

/// A particle's mixtures of the material constants, sum_m c_m A_m (23).
MM_INLINE ConcentrationMaterial mixtureOf(const float* c, const ConcentrationMaterial* materials, int count) {
    ConcentrationMaterial mix{0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0};
    for (int m = 0; m < count; ++m) {
        mix.mobility += c[m] * materials[m].mobility;
        mix.molarVolume += c[m] * materials[m].molarVolume;
        mix.mixingEnergy += c[m] * materials[m].mixingEnergy;
        mix.gradientEnergy += c[m] * materials[m].gradientEnergy;
    }
    return mix;
}

/// s_i of brookshawScale (kernels/sph_kernel.h) over the particles (walls carry no
/// concentrations); both passes scale each pair by (s_i + s_j) / 2.
MM_INLINE void computeConcentrationScale(int i, const ConcentrationArgs& a) {
    float moment = 0.0f;
    forEachNeighbour(a.grid, a.position, a.position[i], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 > 0.0f) moment += a.mass[j] / a.density[j] * brookshawMoment(a.kernel, xij, r2);
    });
    a.scale[i] = brookshawScale(moment);
}

/// Pass 1: mu'_m,i = sum_n chi_mn c_n,i + Z_m (T_i - T_m) / T_m (q(eta_i) - q(1 - eta_i)) - xi_i^2 lap c_m,i.
MM_INLINE void computeChemicalPotential(int i, const ConcentrationArgs& a) {
    const int M = a.count;
    const float* ci = a.concentration + i * M;
    float lap[kMaxConcentrations] = {};
    forEachNeighbour(a.grid, a.position, a.position[i], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;
        const float Vw = 0.5f * (a.scale[i] + a.scale[j]) * a.mass[j] / a.density[j] * brookshawWeight(a.kernel, xij, r2);
        const float* cj = a.concentration + j * M;
        for (int m = 0; m < M; ++m) lap[m] -= Vw * (ci[m] - cj[m]);
    });
    const float xi2 = mixtureOf(ci, a.materials, M).gradientEnergy;
    for (int m = 0; m < M; ++m) {
        float interaction = 0.0f;
        for (int n = 0; n < M; ++n)
            if (n != m) interaction += 0.5f * (a.materials[m].mixingEnergy + a.materials[n].mixingEnergy) * ci[n];
        const ConcentrationMaterial& cm = a.materials[m];
        if (a.solidFraction && cm.latentHeat != 0.0f) {
            const float T = a.temperature ? a.temperature[i] : a.ambientTemperature;
            interaction += cm.latentHeat * (T - cm.transitionTemperature) / cm.transitionTemperature *
                           phaseContrast(a.solidFraction[i], cm.smoothInterpolation);
        }
        a.potential[i * M + m] = interaction - xi2 * lap[m];
    }
}

MM_INLINE float harmonicMean(float x, float y) { return x + y > 0.0f ? 2.0f * x * y / (x + y) : 0.0f; }

/// The logarithmic mean (x - y) / (ln x - ln y), 0 where either is 0; near x = y its series
/// m (1 - d^2 / 3), m = (x + y) / 2, d = (x - y) / (x + y), which avoids 0 / 0.
MM_INLINE float logarithmicMean(float x, float y) {
    if (!(x > 0.0f && y > 0.0f)) return 0.0f;
    const float m = 0.5f * (x + y), d = (x - y) / (x + y);
    if (fabsf(d) < 1e-2f) return m * (1.0f - d * d / 3.0f);
    return (x - y) / (logf(x) - logf(y));
}

/// A particle's rest volume m / rho0_mix, which its concentrations do not change.
MM_INLINE float restVolume(const float* c, float mass, const float* restDensity, int M) {
    float rho0 = 0.0f;
    for (int m = 0; m < M; ++m) rho0 += c[m] * restDensity[m];
    return mass / rho0;
}

/// Pass 2: dc_m,i/dt = -sum_j V0_j w_ij [D_ij (c_m,i - c_m,j)
///                     + L_ij Lambda_m (dmu'_m - sum_n Lambda_n dmu'_n / sum_n Lambda_n)],
/// with D = L R T / V_M, each pair's L and D the harmonic means of its particles' mixtures (a
/// material of mobility 0 exchanges nothing), V0 the rest volumes, Lambda the logarithmic
/// means of c_i and c_j, and dmu' = mu'_i - mu'_j: V0_i dc_i = -V0_j dc_j for each pair.
MM_INLINE void computeConcentrationRate(int i, const ConcentrationArgs& a) {
    const int M = a.count;
    const float* ci = a.concentration + i * M;
    const float* mui = a.potential + i * M;
    auto coefficients = [&](const float* c, float T, float& L, float& D) {
        const ConcentrationMaterial mix = mixtureOf(c, a.materials, M);
        L = mix.mobility;
        D = L * kGasConstant * T / mix.molarVolume;
    };
    float Li, Di;
    coefficients(ci, a.temperature ? a.temperature[i] : a.ambientTemperature, Li, Di);
    float rate[kMaxConcentrations] = {};
    forEachNeighbour(a.grid, a.position, a.position[i], a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;
        const float* cj = a.concentration + j * M;
        const float* muj = a.potential + j * M;
        float Lj, Dj;
        coefficients(cj, a.temperature ? a.temperature[j] : a.ambientTemperature, Lj, Dj);
        const float L = harmonicMean(Li, Lj), D = harmonicMean(Di, Dj);
        if (L == 0.0f) return;
        const float weight = 0.5f * (a.scale[i] + a.scale[j]) * restVolume(cj, a.mass[j], a.restDensity, M) *
                             brookshawWeight(a.kernel, xij, r2);
        float lambda[kMaxConcentrations];
        float total = 0.0f, mean = 0.0f;  // sum_n Lambda_n, then sum_n Lambda_n dmu'_n / total
        for (int n = 0; n < M; ++n) {
            lambda[n] = logarithmicMean(ci[n], cj[n]);
            total += lambda[n];
            mean += lambda[n] * (mui[n] - muj[n]);
        }
        mean = total > 0.0f ? mean / total : 0.0f;
        for (int m = 0; m < M; ++m)
            rate[m] -= weight * (D * (ci[m] - cj[m]) + L * lambda[m] * ((mui[m] - muj[m]) - mean));
    });
    for (int m = 0; m < M; ++m) a.rate[i * M + m] = rate[m];
}

/// Pass 3: c += dt rate, then the post-correction of (21): each c_m in [0, 1] and sum_m c_m = 1.
/// The particle keeps its rest volume: its mass and density change with its mixture's rest
/// density (23), so that its compression rho / rho0 and its volume m / rho stay as they were.
/// (With its mass held, a particle that took in the denser material would read as dilated,
/// hold no pressure, and sink through the walls, which push by pressure.)
MM_INLINE void updateConcentration(int i, float* concentration, const float* rate, int M, float dt,
                                   const float* restDensity, float* mass, float* density) {
    float* c = concentration + i * M;
    // The rest densities relative to the first material's, so that materials of one density
    // give a ratio of exactly 1 (no rounding walk of the masses).
    const float reference = restDensity[0];
    float sum = 0.0f, before = reference, after = reference;
    for (int m = 0; m < M; ++m) {
        before += c[m] * (restDensity[m] - reference);
        const float v = c[m] + dt * rate[i * M + m];
        c[m] = v > 0.0f ? v : 0.0f;
        sum += c[m];
    }
    if (sum > 0.0f)
        for (int m = 0; m < M; ++m) after += (c[m] /= sum) * (restDensity[m] - reference);
    if (before > 0.0f && after > 0.0f) {
        mass[i] *= after / before;
        density[i] *= after / before;
    }
}

}  // namespace mmsim
