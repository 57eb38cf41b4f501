#include "solver/material_constants.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernels/elastoplastic.h"
#include "kernels/wcsph.h"

namespace mmsim {

namespace {
constexpr double kDegree = 3.14159265358979323846 / 180.0;

/// The largest speed the scene can be expected to reach, for the default c0 = 10 u_max
/// (model.md section 1): free fall over the scene's height along gravity, or the fastest
/// initial velocity, and at least 0.1 m/s.
float largestExpectedSpeed(const SimulationSetup& s) {
    const float g = length(s.gravity);
    float fall = 0.0f, fastest = 0.0f;
    if (g > 0.0f && !s.position.empty()) {
        const Vec3 down = (1.0f / g) * s.gravity;
        float top = 1e30f, bottom = -1e30f;
        for (const Vec3& p : s.position) top = std::min(top, dot(p, down)), bottom = std::max(bottom, dot(p, down));
        for (const Vec3& p : s.boundaryPosition) bottom = std::max(bottom, dot(p, down));
        fall = std::sqrt(2.0f * g * std::max(0.0f, bottom - top));
    }
    for (const Vec3& v : s.velocity) fastest = std::max(fastest, length(v));
    return std::max({fall, fastest, 0.1f});
}
}  // namespace

void deriveMaterialConstants(SimulationSetup& s, float deltaSph) {
    s.materials.clear();
    s.solids.clear();
    s.maxSignalSpeed = 0.0f;
    const float expected = largestExpectedSpeed(s);
    std::vector<std::size_t> ownSpeed;  // liquids whose c0 is the default's

    for (std::size_t k = 0; k < s.materialValues.size(); ++k) {
        const ParameterValues& v = s.materialValues[k];
        const std::string& kind = s.materialKinds[k];
        const double rho0 = v.number("density");
        const bool liquid = kind == "fluid";
        WcsphMaterial f{};
        SolidMaterial solid{};
        solid.model = liquid ? SolidModel::None : kind == "elastic" ? SolidModel::Elastic : SolidModel::DruckerPrager;
        solid.jaumann = 1;
        f.pressureFloor = 0.0f;
        float bulkSpeed = 0.0f;
        if (!liquid) {
            const double E = v.number("youngs_modulus"), nu = v.number("poisson_ratio");
            const bool plastic = solid.model == SolidModel::DruckerPrager;
            solid.shearModulus = float(shearModulusOf(E, nu));
            solid.bulkModulus = float(bulkModulusOf(E, nu));
            const DruckerPrager dp = plastic ? druckerPragerConstants(v.number("friction_angle") * kDegree,
                                                                      v.number("dilatancy_angle") * kDegree,
                                                                      v.number("cohesion"))
                                             : druckerPragerConstants(0.0, 0.0, 0.0);
            solid.alpha = dp.alpha;
            solid.beta = dp.beta;
            solid.cohesion = dp.gammaC;
            solid.returnMapping = kind == "granular" && v.flag("return_mapping") ? 1 : 0;
            solid.artificialStress = float(v.number("artificial_stress"));
            solid.quadraticFit = v.choice("stress_operators") == "quadratic_fit" ? 1 : 0;
            solid.hourglassControl = kind == "granular" ? 0.0f : float(v.number("hourglass_control"));
            solid.hourglassStiffness = kind == "granular" ? 0.0f : float(v.number("hourglass_stiffness"));
            f.quadraticFitPairs = solid.quadraticFit;
            // Solids may carry tension, except granular matter beyond its cone's apex.
            f.pressureFloor = -3.0e38f;
            if (kind == "granular" && v.flag("tension_cracking")) f.pressureFloor = tensionCrackingPressure(solid);
            bulkSpeed = solidSoundSpeed(solid.bulkModulus, rho0, expected);
        }
        f.restDensity = float(rho0);
        f.eosExponent = liquid ? 7 : 1;
        f.coulombOnNormalPush = liquid ? 0 : 1;
        const double c0 = v.number("speed_of_sound");
        f.soundSpeed = c0 > 0.0 ? float(c0) : liquid ? weaklyCompressibleSoundSpeed(expected) : bulkSpeed;
        solid.waveSpeed = pWaveSpeed(f.soundSpeed, solid.shearModulus, f.restDensity);
        s.maxSignalSpeed = std::max(s.maxSignalSpeed, solid.waveSpeed);
        f.taitStiffness = taitStiffnessOf(f.restDensity, f.soundSpeed, f.eosExponent);
        // Granular matter: a density floor where the pressure floor binds. (Liquids keep their
        // dilation: delta-SPH diffuses it away, and a floor there speeds the dam-break front by 2 %.)
        f.densityFloor = kind == "granular" && f.pressureFloor > -1e37f ? taitDensityAt(f, f.pressureFloor) : 0.0f;
        f.artificialViscosity = float(v.number("artificial_viscosity"));
        f.kinematicViscosity = float(v.number("viscosity"));
        // phase_change's switch (modules/phase_change_module.cpp): the melt's share is a liquid,
        // and diffuses density by that share (computeDensityRate).
        f.changesPhase = !liquid && v.has("phase_mobility") && v.number("phase_mobility") > 0.0 ? 1 : 0;
        f.densityDiffusion = liquid || f.changesPhase ? deltaSph : 0.0f;
        s.materials.push_back(f);
        s.solids.push_back(solid);
        if (liquid && !(c0 > 0.0)) ownSpeed.push_back(k);
    }
    // Liquids of different densities share the stiffest one's B (Colagrossi & Landrini 2003):
    // a light liquid under a heavy one is then compressed as little as the heavy one by the
    // same pressure, not the density ratio times more.
    float stiffest = 0.0f;
    for (std::size_t k : ownSpeed) stiffest = std::max(stiffest, s.materials[k].taitStiffness);
    for (std::size_t k : ownSpeed) {
        WcsphMaterial& f = s.materials[k];
        f.taitStiffness = stiffest;
        f.soundSpeed = std::sqrt(float(f.eosExponent) * stiffest / f.restDensity);
        s.solids[k].waveSpeed = f.soundSpeed;
        s.maxSignalSpeed = std::max(s.maxSignalSpeed, f.soundSpeed);
    }
}

void startHydrostatic(SimulationSetup& s) {
    const float g = length(s.gravity);
    // Sources at rest in a container start at their hydrostatic pressure, p = rho0 |g| depth
    // below the source's top (half a spacing above its highest particles), with the density
    // the Tait equation gives for it: no acoustic transient from a column released at p = 0.
    if (g > 0.0f) {
        const Vec3 down = (1.0f / g) * s.gravity;
        std::vector<float> top(s.sourceValues.size(), 1e30f);
        for (std::size_t i = 0; i < s.position.size(); ++i)
            top[s.sourceOf[i]] = std::min(top[s.sourceOf[i]], dot(s.position[i], down));
        for (std::size_t i = 0; i < s.position.size(); ++i) {
            if (s.sourceValues[s.sourceOf[i]].choice("initial_pressure") != "hydrostatic") continue;
            const WcsphMaterial& m = s.materials[s.material[i]];
            const float depth = dot(s.position[i], down) - top[s.sourceOf[i]] + 0.5f * s.particleSpacing;
            s.density[i] = taitDensityAt(m, m.restDensity * g * depth);
        }
    }
}

}  // namespace mmsim
