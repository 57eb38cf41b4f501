#pragma once
// Weakly compressible SPH (model.md section 1): density by summation, the Tait equation of
// state, symmetric pressure forces, Monaghan's artificial viscosity, Morris' laminar viscosity,
// gravity, and particle boundaries whose pressure is extrapolated from the fluid (Adami, Hu &
// Adams 2012), so that a wall carries the hydrostatic pressure of the water against it.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kernels/mixture.h"
#include "kernels/walls.h"
#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"

namespace mmsim {

/// Per-material constants of the WCSPH pass (equation of state, viscosities, density
/// diffusion); one entry per scene material, liquid or solid.
struct WcsphMaterial {
    float restDensity;          // rho0 (kg/m^3)
    int eosExponent;            // gamma: 7 for liquids (Tait), 1 for solids (linear)
    float taitStiffness;        // B = rho0 c0^2 / gamma (Pa)
    float soundSpeed;           // c0 (m/s)
    float artificialViscosity;  // Monaghan alpha (dimensionless)
    float kinematicViscosity;   // nu (m^2/s)
    float densityDiffusion;     // delta of delta-SPH for liquids (0.1: Molteni & Colagrossi); 0 for
                                // solids, whose density must follow their compression
    float pressureFloor;        // p >= floor: 0 for liquids (a free surface must not pull), the cone
                                // apex for granular tension cracking, -FLT_MAX for elastic solids
    float densityFloor;         // granular: the density at the pressure floor (0: none)
    int quadraticFitPairs;      // 1: a quadratic-fit solid, whose pairs within the material take
                                // their pressure force and continuity from kernels/solid_operators.h
    int changesPhase;           // 1: a solid that melts or sets (phase_change): its liquid share
                                // 1 - eta takes the viscosity and none of the tension
    int coulombOnNormalPush;    // 1: a solid, whose Coulomb limit against walls takes only their push
                                // along the walls' normal, where it presses (computeFluidAcceleration)
};

/// Particle i's constants: its material's, or with concentrations (23) the mixtures of rest
/// density, Tait stiffness, sound speed and viscosities, the rest its material's.
template <class View>
MM_INLINE WcsphMaterial wcsphMaterialAt(uint32_t i, const uint32_t* material, const WcsphMaterial* materials,
                                        const View& mix) {
    WcsphMaterial m = materials[material[i]];
    if (!mix.concentration) return m;
    const float* c = mix.concentration + i * uint32_t(mix.count);
    m.restDensity = m.taitStiffness = m.soundSpeed = m.artificialViscosity = m.kinematicViscosity = 0.0f;
    for (int k = 0; k < mix.count; ++k) {
        const WcsphMaterial& mk = materials[k];
        m.restDensity += c[k] * mk.restDensity;
        m.taitStiffness += c[k] * mk.taitStiffness;
        m.soundSpeed += c[k] * mk.soundSpeed;
        m.artificialViscosity += c[k] * mk.artificialViscosity;
        m.kinematicViscosity += c[k] * mk.kinematicViscosity;
    }
    return m;
}

/// Tait equation (Becker & Teschner 2007): p = B ((rho / rho0)^gamma - 1), gamma = 7 for
/// liquids. Solids take gamma = 1, p = rho0 c0^2 (rho / rho0 - 1), the linear equation of state
/// of Gray et al. 2001: with gamma = 7 the tension a solid can carry saturates at -B = -K / 7,
/// and a jelly landing on a corner tears apart. The power is written as products so that both
/// backends round it the same way. p is at least `floor` (WcsphMaterial::pressureFloor).
MM_INLINE float taitPressure(const WcsphMaterial& m, float rho, float floor) {
    const float r = rho / m.restDensity;
    const float r2 = r * r;
    const float rg = m.eosExponent == 7 ? r2 * r2 * r2 * r : r;
    const float p = m.taitStiffness * (rg - 1.0f);
    return p > floor ? p : floor;
}

/// A phase-changing solid's tension limit, density floor and viscosity blended by its solid
/// fraction eta (24): the solid's pressure floor weighed by eta (a melt pulls on nothing); the
/// liquid's share stops at the density of its pressure floor, rho0, as granular matter does
/// (a melt that spread would otherwise bank a dilation that pulls hard once it sets); the
/// liquid's viscosity weighed by 1 - eta.
MM_INLINE float pressureFloorOf(const WcsphMaterial& m, const float* solidFraction, uint32_t i) {
    return solidFraction && m.changesPhase ? solidFraction[i] * m.pressureFloor : m.pressureFloor;
}
MM_INLINE float densityFloorOf(const WcsphMaterial& m, const float* solidFraction, uint32_t i) {
    return solidFraction && m.changesPhase ? (1.0f - solidFraction[i]) * m.restDensity : m.densityFloor;
}
MM_INLINE float viscosityOf(const WcsphMaterial& m, const float* solidFraction, uint32_t i) {
    return solidFraction && m.changesPhase ? (1.0f - solidFraction[i]) * m.kinematicViscosity : m.kinematicViscosity;
}

/// B = rho0 c0^2 / gamma, so that the Tait bulk modulus at rest, rho0 c0^2, has sound speed c0.
inline float taitStiffnessOf(float rho0, float c0, int gamma) { return rho0 * c0 * c0 / float(gamma); }

/// The Tait equation solved for the density at pressure p: rho0 (p / B + 1)^(1 / gamma), and
/// 0 below the pressure -B where no density gives p (for the hydrostatic initial state and the
/// granular density floor).
inline float taitDensityAt(const WcsphMaterial& m, float p) {
    return m.restDensity * std::pow(std::max(0.0f, p / m.taitStiffness + 1.0f), 1.0f / float(m.eosExponent));
}

/// Weak compressibility: c0 = 10 u_max keeps density variations near 1 % (model.md section 1).
inline float weaklyCompressibleSoundSpeed(float expectedSpeed) { return 10.0f * expectedSpeed; }

/// A solid's c0 is sqrt(K / rho0), so that its Tait bulk modulus rho0 c0^2 is K, unless that
/// breaks the weak-compressibility bound (a soft jelly).
inline float solidSoundSpeed(float bulkModulus, double rho0, float expectedSpeed) {
    return std::max(weaklyCompressibleSoundSpeed(expectedSpeed), float(std::sqrt(bulkModulus / rho0)));
}

struct DensityRateArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const WcsphMaterial* materials;
    MixtureView mixture;
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    Vec3 gravity;
    const Mat3* solidGradient;  // (grad u)_i of solid particles; null without solids
    const float* solidFraction; // eta of the phase field; null without phase change
    float* densityRate;
};

/// Density evolves by the continuity equation D rho / Dt = -rho div u:
///   D rho_i = rho_i sum_j V_j u_ij . grad W_ij + rho_i sum_b V_b u_i . grad W_ib
///           + delta h c0 sum_j V_j psi_ij . grad W_ij,
/// with V_j = m_j / rho_j. The last term is delta-SPH density diffusion (Molteni & Colagrossi
/// 2009), psi_ij = 2 (rho_ji - rho_ji^H) x_ji / (r^2 + 0.01 h^2), where the hydrostatic density
/// difference rho_ji^H = rho0 g . x_ji / c0^2 is taken out (Fourtakas et al. 2019) so that the
/// diffusion does not erode a fluid at rest, and the difference is of density over rest density
/// so that it does not diffuse across an interface between materials. Only pairs of one
/// material diffuse, and only liquids: in a bent solid beam the density gradient across the
/// section is the bending stiffness's volumetric part, which diffusion would erase. A melt is a
/// liquid: a phase-changing pair diffuses by the product of its liquid shares (1 - eta), which
/// keeps the exchange symmetric (without it a melt's density, floored at rho0, can only ratchet up).
/// Continuity rather than summation: pressure then follows compression alone and not the
/// particles' arrangement. With c0 = 10 u_max a fluid is compressed by about 0.5 %, and the
/// summation's density error under disorder is of the same size, i.e. 100 % of rho g H; the
/// continuity density also has no deficit at a free surface.
/// A solid's pairs within its material take -rho_i tr (grad u)_i of the quadratic fit
/// (kernels/solid_operators.h) instead of the first sum, and so do its walls, which the fit
/// holds: it is exact for the bending field, and the pressure force of these pairs is its
/// adjoint.
/// Mixed: compiled for a scene with concentrations (a.mixture), else for pure materials; Shape:
/// the kernel's shape, or kShapeOfParams (kernels/sph_kernel.h).
template <bool Mixed, int Shape = kShapeOfParams>
MM_INLINE void computeDensityRate(int i, const DensityRateArgs& a) {
    const auto mixture = mixtureOf<Mixed>(a.mixture);
    const Vec3 xi = a.position[i];
    const Vec3 vi = a.velocity[i];
    const float rhoi = a.density[i];
    const uint32_t materialI = a.material[i];
    const WcsphMaterial mi = wcsphMaterialAt(uint32_t(i), a.material, a.materials, mixture);
    const float ratioi = rhoi / mi.restDensity;
    const float h = 0.5f * a.kernel.H;
    const float H2 = a.kernel.H * a.kernel.H;
    const float hydrostatic = mi.restDensity / (mi.soundSpeed * mi.soundSpeed);
    const bool melts = a.solidFraction && mi.changesPhase;
    const float liquidi = melts ? 1.0f - a.solidFraction[i] : 1.0f;
    float divergence = 0.0f, diffusion = 0.0f;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;
        const Vec3 grad = kernelGradW<Shape>(a.kernel, xij, sqrtf(r2));
        const float rhoj = a.density[j];
        const float Vj = a.mass[j] / rhoj;
        const uint32_t materialJ = a.material[j];
        const bool samePair = materialJ == materialI;
        if (!(samePair && mi.quadraticFitPairs)) divergence += Vj * dot(vi - a.velocity[j], grad);
        const float ratioj =
            rhoj / mixedProperty(mixture, materialJ, a.materials, j, [](const WcsphMaterial& m) { return m.restDensity; });
        // x_ji = -xij; rho_ji^H = rho0 g . x_ji / c0^2.
        const float rhoJI = mi.restDensity * (ratioj - ratioi) + hydrostatic * dot(a.gravity, xij);
        if (samePair) {
            const float share = melts ? liquidi * (1.0f - a.solidFraction[j]) : 1.0f;
            diffusion += share * Vj * 2.0f * rhoJI * dot(-1.0f * xij, grad) / (r2 + 0.01f * h * h);
        }
    });
    if (a.boundary.count > 0 && !mi.quadraticFitPairs)  // the fit holds the walls of a solid's own pairs
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            divergence += a.boundary.volume[b] * dot(vi, kernelGradW<Shape>(a.kernel, xib, sqrtf(r2)));
        });
    if (mi.quadraticFitPairs) {
        const Mat3& G = a.solidGradient[i];
        divergence -= G.m[0][0] + G.m[1][1] + G.m[2][2];
    }
    a.densityRate[i] = rhoi * divergence + mi.densityDiffusion * h * mi.soundSpeed * diffusion;
}

/// rho_{n+1} = rho_n + dt D rho(x_{n+1}, u_{n+1/2}): the density drifts with the half-step
/// velocity, exactly as the position does, which keeps the pair (rho, u) symplectic. (Averaging
/// the rates of two steps instead lags the velocity by half a step and makes the acoustic modes
/// grow by 1 + dt^2 / 4 per step.) Then the Tait pressure of the new density.
/// Granular matter stops at the density of its pressure floor too: spreading sand would
/// otherwise bank a dilation no pressure reflects, and a grain that lands on a wall from such a
/// state meets no pressure until it is deep inside the wall.
MM_INLINE void updateDensityPressure(int i, float* density, const float* rate, float* pressure,
                                     const uint32_t* material, const WcsphMaterial* materials,
                                     const MixtureView& mix, const float* solidFraction, float dt) {
    const WcsphMaterial m = wcsphMaterialAt(uint32_t(i), material, materials, mix);
    float rho = density[i] + dt * rate[i];
    const float floor = densityFloorOf(m, solidFraction, uint32_t(i));
    if (rho < floor) rho = floor;
    density[i] = rho;
    pressure[i] = taitPressure(m, rho, pressureFloorOf(m, solidFraction, uint32_t(i)));
}

struct ForceArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const float* pressure;
    const uint32_t* material;
    const WcsphMaterial* materials;
    MixtureView mixture;
    const float* solidFraction;  // eta of the phase field; null without phase change
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    Vec3 gravity;
    float dt;  // the step the accelerations will be applied over (0 at the initial state)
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
///           - sum_b rho_b V_b (p_i / rho_i^2 + p_b / rho_b^2 + Pi_ib) grad W_ib.
/// The symmetric pressure form conserves linear momentum; walls act as particles of the
/// extrapolated pressure p_b (extrapolateWallPressure); the viscous Laplacian is Morris et al.
/// (1997). Walls are free-slip unless their artificial viscosity or friction is set.
/// Pairs within one solid material leave out the pressure term: it is part of the total stress
/// that the stress module's force carries (kernels/solid_operators.h).
/// Coulomb friction against walls (wallFriction) takes the walls' pressure terms as their push.
/// A solid's limit takes the push's component along the walls' geometric normal
/// n = -sum_b V_b grad W_ib, and only where it presses: the push also has a tangential share,
/// the walls standing in for the body's missing half of the pressure gradient (Adami et al.
/// 2012), which is no normal load; where it resists the sliding it counts against the limit.
/// Mixed and Shape: as for computeDensityRate.
template <bool Mixed, int Shape = kShapeOfParams>
MM_INLINE void computeFluidAcceleration(int i, const ForceArgs& a) {
    const auto mixture = mixtureOf<Mixed>(a.mixture);
    const Vec3 xi = a.position[i];
    const Vec3 vi = a.velocity[i];
    const float rhoi = a.density[i];
    const float pi = a.pressure[i];
    const uint32_t materialI = a.material[i];
    const WcsphMaterial mi = wcsphMaterialAt(uint32_t(i), a.material, a.materials, mixture);
    const float h = 0.5f * a.kernel.H;
    const float H2 = a.kernel.H * a.kernel.H;
    const float pri = pi / (rhoi * rhoi);
    const float nui = viscosityOf(mi, a.solidFraction, uint32_t(i));

    Vec3 acc = a.gravity;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f) return;  // self
        const float r = sqrtf(r2);
        const Vec3 grad = kernelGradW<Shape>(a.kernel, xij, r);
        const uint32_t materialJ = a.material[j];
        const WcsphMaterial mj = wcsphMaterialAt(j, a.material, a.materials, mixture);
        const float rhoj = a.density[j];
        const Vec3 vij = vi - a.velocity[j];
        const float alpha = 0.5f * (mi.artificialViscosity + mj.artificialViscosity);
        const float c = 0.5f * (mi.soundSpeed + mj.soundSpeed);
        const float Pi = artificialViscosity(alpha, c, 0.5f * (rhoi + rhoj), h, vij, xij, r2);
        // A solid's own pairs carry their pressure in the total stress (solid_operators.h).
        // Pairs of two materials take (p_i + p_j) / (rho_i rho_j), which conserves momentum
        // as well and does not weigh the light side's pressure by the density ratio
        // (Colagrossi & Landrini 2003).
        const bool sameMaterial = materialJ == materialI;
        const bool solidPair = mi.quadraticFitPairs && sameMaterial;
        const float pressureTerm = solidPair      ? 0.0f
                                   : sameMaterial ? pri + a.pressure[j] / (rhoj * rhoj)
                                                  : (pi + a.pressure[j]) / (rhoi * rhoj);
        const float massj = a.mass[j];
        acc -= (massj * (pressureTerm + Pi)) * grad;
        const float nu = nui + viscosityOf(mj, a.solidFraction, j);
        if (nu > 0.0f)
            acc += (massj / rhoj * nu * dot(xij, grad) / (r2 + 0.01f * h * h)) * vij;
    });
    if (a.boundary.count > 0) {
        Vec3 push{0.0f, 0.0f, 0.0f}, normal{0.0f, 0.0f, 0.0f};
        float mu = 0.0f;
        // A solid with the fit takes the walls' push, and its friction, from its stress
        // (solid_operators.h); only the walls' artificial viscosity is left to this pass.
        const bool pushes = !mi.quadraticFitPairs;
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            const float r = sqrtf(r2);
            const Vec3 grad = kernelGradW<Shape>(a.kernel, xib, r);
            const float rhob = mi.restDensity * a.boundary.densityRatio[b];
            const float Pi = artificialViscosity(a.boundary.viscosity[b], mi.soundSpeed, 0.5f * (rhoi + rhob), h,
                                                 vi, xib, r2);
            const float scale = rhob * a.boundary.volume[b];
            acc -= (scale * Pi) * grad;
            if (pushes) {
                push -= (scale * (pri + a.boundary.pressure[b] / (rhob * rhob))) * grad;
                if (mi.coulombOnNormalPush) normal -= a.boundary.volume[b] * grad;
                mu = mu > a.boundary.friction[b] ? mu : a.boundary.friction[b];
            }
        });
        if (pushes) {
            acc += push;
            const float n2 = dot(normal, normal), pressing = n2 > 0.0f ? dot(push, normal) / n2 : 0.0f;
            if (!mi.coulombOnNormalPush) acc += wallFriction(push, vi, mu, a.dt);
            else if (pressing > 0.0f) acc += wallFriction(pressing * normal, vi, mu, a.dt, push);
        }
    }
    a.acceleration[i] = acc;
}

struct WallPressureArgs {
    BoundaryView boundary;
    const Vec3* position;
    const float* density;
    const float* pressure;
    const uint32_t* material;
    const WcsphMaterial* materials;
    MixtureView mixture;
    GridView grid;  // of the simulated particles
    KernelParams kernel;
    Vec3 gravity;
};

/// Pressure of a static wall particle, extrapolated from the fluid around it (Adami et al. 2012,
/// equation 27, wall acceleration zero):
///   p_b = (sum_f p_f W_bf + g . sum_f rho_f (x_b - x_f) W_bf) / sum_f W_bf,
/// and its density ratio (p_b / B + 1)^(1/gamma) through the Tait equation with the neighbours'
/// mean stiffness and mean 1 / gamma. A wall pushes but never pulls: p_b >= 0, also against a solid in tension.
/// Without neighbours the wall is at rest: p_b = 0, ratio 1.
/// Mixed and Shape: as for computeDensityRate.
template <bool Mixed, int Shape = kShapeOfParams>
MM_INLINE void extrapolateWallPressure(int b, const WallPressureArgs& a) {
    const auto mixture = mixtureOf<Mixed>(a.mixture);
    const Vec3 xb = a.boundary.position[b];
    const float H2 = a.kernel.H * a.kernel.H;
    float sumW = 0.0f, sumP = 0.0f, sumB = 0.0f, sumInvGamma = 0.0f;
    Vec3 sumRhoR{0.0f, 0.0f, 0.0f};
    forEachNeighbour(a.grid, a.position, xb, H2, [&](uint32_t f, Vec3 xbf, float r2) {
        const float w = kernelW<Shape>(a.kernel, sqrtf(r2));
        const WcsphMaterial m = wcsphMaterialAt(f, a.material, a.materials, mixture);
        sumW += w;
        sumP += a.pressure[f] * w;
        sumB += m.taitStiffness * w;
        sumInvGamma += w / float(m.eosExponent);
        sumRhoR += (a.density[f] * w) * xbf;
    });
    float p = 0.0f, ratio = 1.0f;
    if (sumW > 0.0f) {
        p = (sumP + dot(a.gravity, sumRhoR)) / sumW;
        if (p < 0.0f) p = 0.0f;
        const float base = p / (sumB / sumW) + 1.0f;
        ratio = base > 0.0f ? powf(base, sumInvGamma / sumW) : 0.0f;
    }
    a.boundary.pressure[b] = p;
    a.boundary.densityRatio[b] = ratio;
}

}  // namespace mmsim
