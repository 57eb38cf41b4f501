#pragma once
// Heat conduction between particles (paper eq. 22 without the latent term, model.md section 4):
// the SPH Laplacian of Brookshaw 1985 with the harmonic mean of the conductivities across each
// pair (Cleary & Monaghan 1999), which gives the right flux across an interface of two materials:
//   rho_i c_i dT_i/dt = sum_j V_j k_ij (T_i - T_j) x_ij . grad W_ij / (r_ij^2 + 0.01 h^2),
//   k_ij = 4 k_i k_j / (k_i + k_j),  V_j = m_j / rho_j.
// Each pair's exchange m_i c_i dT_i = -m_j c_j dT_j is antisymmetric, so heat is conserved.
// Each pair's term is scaled by (s_i + s_j) / 2 so that the sum stays the Laplacian at free
// surfaces and insulated walls (brookshawScale, kernels/sph_kernel.h).
// Walls take part as neighbours at their held temperature with their own conductivity; a wall
// of conductivity 0 is insulated. With concentrations, k and c are each particle's mixtures (23).
#include "kernels/mixture.h"
#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"
#include "kernels/walls.h"

namespace mmsim {

struct HeatMaterial {
    float conductivity;  // k, W/(m K)
    float heatCapacity;  // c, J/(kg K)
    float restDensity;   // rho0, kg/m^3: a mixture's c is weighed by its materials' mass shares
};

/// Twice the harmonic mean, 4 k_i k_j / (k_i + k_j): the pair's conductance in Brookshaw's
/// sum; 0 when either side does not conduct.
MM_INLINE float pairConductance(float ki, float kj) { return ki + kj > 0.0f ? 4.0f * ki * kj / (ki + kj) : 0.0f; }

struct HeatRateArgs {
    const Vec3* position;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const float* temperature;
    const HeatMaterial* materials;
    MixtureView mixture;
    GridView grid;
    BoundaryView boundary;
    const float* wallTemperature;   // held temperature of each boundary particle, K
    const float* wallConductivity;  // W/(m K); 0: insulated
    KernelParams kernel;
    float* scale;                   // s_i of computeHeatScale
    float* temperatureRate;         // out: dT/dt, K/s
};

MM_INLINE float conductivityAt(uint32_t i, const HeatRateArgs& a) {
    return mixedProperty(a.mixture, a.material, a.materials, i, [](const HeatMaterial& m) { return m.conductivity; });
}

/// c of particle i; a mixture's is sum c_m rho0_m c_m / sum c_m rho0_m (volume fractions c_m).
MM_INLINE float specificHeatAt(uint32_t i, const HeatRateArgs& a) {
    if (!a.mixture.concentration) return a.materials[a.material[i]].heatCapacity;
    const float capacity = mixedProperty(a.mixture, a.material, a.materials, i,
                                         [](const HeatMaterial& m) { return m.restDensity * m.heatCapacity; });
    return capacity / mixedProperty(a.mixture, a.material, a.materials, i, [](const HeatMaterial& m) { return m.restDensity; });
}

/// s_i of brookshawScale (kernels/sph_kernel.h) over the neighbours heat flows to: the
/// particles and the conducting walls.
MM_INLINE void computeHeatScale(int i, const HeatRateArgs& a) {
    const Vec3 xi = a.position[i];
    const float H2 = a.kernel.H * a.kernel.H;
    float moment = 0.0f;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 > 0.0f) moment += a.mass[j] / a.density[j] * brookshawMoment(a.kernel, xij, r2);
    });
    if (a.boundary.count > 0)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 > 0.0f && a.wallConductivity[b] > 0.0f) moment += a.boundary.volume[b] * brookshawMoment(a.kernel, xib, r2);
        });
    a.scale[i] = brookshawScale(moment);
}

MM_INLINE void computeTemperatureRate(int i, const HeatRateArgs& a) {
    const Vec3 xi = a.position[i];
    const float Ti = a.temperature[i];
    const float ki = conductivityAt(uint32_t(i), a);
    const float h = 0.5f * a.kernel.H;
    const float H2 = a.kernel.H * a.kernel.H, eps2 = 0.01f * h * h;
    float flux = 0.0f;  // sum of V_j k_ij (T_i - T_j) x_ij . grad W_ij / (r^2 + eps^2), W/m^3
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;
        const float kij = pairConductance(ki, conductivityAt(j, a));
        const float Vj = a.mass[j] / a.density[j];
        const float sij = 0.5f * (a.scale[i] + a.scale[j]);
        flux += sij * Vj * kij * (Ti - a.temperature[j]) * dot(xij, kernelGradW(a.kernel, xij, sqrtf(r2))) / (r2 + eps2);
    });
    if (a.boundary.count > 0)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            const float kib = pairConductance(ki, a.wallConductivity[b]);
            flux += a.scale[i] * a.boundary.volume[b] * kib * (Ti - a.wallTemperature[b]) *
                    dot(xib, kernelGradW(a.kernel, xib, sqrtf(r2))) / (r2 + eps2);
        });
    a.temperatureRate[i] = flux / (a.density[i] * specificHeatAt(uint32_t(i), a));
}

}  // namespace mmsim
