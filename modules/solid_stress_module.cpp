#include "modules/solid_stress_module.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "solver/errors.h"
#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

namespace {
bool usesHourglassStiffness(const std::vector<SolidMaterial>& solids) {
    return std::any_of(solids.begin(), solids.end(), [](const SolidMaterial& m) {
        return m.model != SolidModel::None && m.quadraticFit && m.hourglassStiffness > 0.0f;
    });
}
}  // namespace

SolidStressModule::SolidStressModule(Backend backend, const std::vector<SolidMaterial>& solids,
                                     const std::vector<uint32_t>& particleMaterials, float particleSpacing, float cfl)
    : solids_(backend, 0),
      anyQuadraticFit_(std::any_of(solids.begin(), solids.end(),
                                   [](const SolidMaterial& m) { return m.model != SolidModel::None && m.quadraticFit; })),
      anyArtificialStress_(std::any_of(solids.begin(), solids.end(),
                                       [](const SolidMaterial& m) { return m.model != SolidModel::None && m.artificialStress > 0.0f; })),
      anyHourglassControl_(std::any_of(solids.begin(), solids.end(),
                                       [](const SolidMaterial& m) {
                                           return m.model != SolidModel::None && m.quadraticFit &&
                                                  (m.hourglassControl > 0.0f || m.hourglassStiffness > 0.0f);
                                       })),
      anyHourglassStiffness_(usesHourglassStiffness(solids)),
      rows_(backend, 0), artificial_(backend, 0), waveRate_(backend, 0), artificialRate_(backend, 0),
      hourglassStress_(backend, 0), restGradient_(backend, 0),
      spacing_(particleSpacing), cfl_(cfl) {
    solids_.upload(solids);
    std::vector<bool> present(solids.size(), false);
    std::size_t onFit = 0;
    for (uint32_t m : particleMaterials) {
        present[m] = true;
        onFit += solids[m].model != SolidModel::None && solids[m].quadraticFit;
    }
    for (std::size_t m = 0; m < solids.size(); ++m)
        if (present[m]) presentSolids_.push_back(solids[m]);
    if (!particleMaterials.empty()) fitShare_ = double(onFit) / double(particleMaterials.size());
}

StepCost SolidStressModule::extraCost() const {
    // A particle on the fit with its hourglass passes, over one on `sph`: the jelly at 8 mm on
    // one CPU thread, and at 4 mm on an H100 and an H200 (BENCHMARKS.md, Cost before the run).
    const StepCost perFitParticle{5.7, 40};
    return {fitShare_ * perFitParticle.cpuThreadMicroseconds, fitShare_ * perFitParticle.gpuNanoseconds};
}

std::size_t SolidStressModule::scratchBytesPerParticle() const {
    return sizeof(SymTensor) + (anyQuadraticFit_ ? sizeof(SolidOperatorRows) + sizeof(float) : 0) +
           (anyArtificialStress_ ? sizeof(float) : 0) + (anyHourglassControl_ ? sizeof(Mat3) : 0) +
           (anyHourglassStiffness_ ? sizeof(Mat3) : 0);
}

void SolidStressModule::computeKinematics(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (artificial_.size() < std::size_t(n)) {
        const std::size_t capacity = std::size_t(p.capacity());
        artificial_.resize(capacity);
        if (anyQuadraticFit_) {
            rows_.resize(capacity);
            waveRate_.resize(capacity);
        }
        if (anyArtificialStress_) artificialRate_.resize(capacity);
        if (anyHourglassControl_) hourglassStress_.resize(capacity);
        if (anyHourglassStiffness_) restGradient_.resize(capacity);
    }
    SolidOperatorArgs g{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                        p.get<float>(field::density), p.get<uint32_t>(field::material), solids_.data(),
                        p.get<SymTensor>(field::stress), p.get<float>(field::pressure), p.find<float>(field::phase),
                        ctx.grid, ctx.boundary,
                        spacing_, ctx.kernel,
                        anyQuadraticFit_ ? rows_.data() : nullptr, p.get<Mat3>(field::solidVelocityGradient),
                        anyQuadraticFit_ ? waveRate_.data() : nullptr};
    // At 192 registers one block an SM; two hold twice the threads despite the spills (BENCHMARKS.md,
    // Launch bounds).
    parallelFor<2>(ctx.backend, "solid_operator", n, MM_DEVICE_LAMBDA(int i) { computeSolidOperator(i, g); });
    if (anyHourglassStiffness_) {
        RestGradientArgs r{g.position, p.get<Vec3>(field::referencePosition), g.mass, g.density, g.material, g.solids,
                           ctx.grid, ctx.kernel, restGradient_.data()};
        parallelFor(ctx.backend, "solid_rest_gradient", n, MM_DEVICE_LAMBDA(int i) { computeRestGradient(i, r); });
    }
}

void SolidStressModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    StressUpdateArgs u{p.get<uint32_t>(field::material), solids_.data(), p.get<float>(field::pressure),
                       p.get<Mat3>(field::solidVelocityGradient), p.find<float>(field::phase), p.get<SymTensor>(field::stress),
                       ctx.dt};
    parallelFor(ctx.backend, "solid_stress_update", n, MM_DEVICE_LAMBDA(int i) { updateDeviatoricStress(i, u); });

    const SolidMaterial* solids = solids_.data();
    const uint32_t* material = u.material;
    const SymTensor* stress = u.stress;
    const float* pressure = u.pressure;
    const float* density = p.get<float>(field::density);
    SymTensor* artificial = artificial_.data();
    parallelFor(ctx.backend, "solid_artificial_stress", n, MM_DEVICE_LAMBDA(int i) {
        const SolidMaterial m = solids[material[i]];
        artificial[i] = m.model == SolidModel::None ? SymTensor{0, 0, 0, 0, 0, 0}
                                     : artificialStressOf(m.artificialStress, stress[i], pressure[i], density[i]);
    });
}

void SolidStressModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    SolidOperatorRows* rows = rows_.data();
    const SymTensor* stress = p.get<SymTensor>(field::stress);
    const float* pressure = p.get<float>(field::pressure);
    const uint32_t* material = p.get<uint32_t>(field::material);
    const SolidMaterial* solids = solids_.data();
    Mat3* hourglassStress = anyHourglassControl_ ? hourglassStress_.data() : nullptr;
    if (anyHourglassControl_) {
        HourglassArgs h{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                        p.get<float>(field::density), material, solids, rows, p.get<Mat3>(field::solidVelocityGradient),
                        p.find<Vec3>(field::referencePosition), anyHourglassStiffness_ ? restGradient_.data() : nullptr,
                        ctx.grid, ctx.kernel, p.get<Vec3>(field::acceleration), hourglassStress, waveRate_.data()};
        parallelFor(ctx.backend, "solid_hourglass_control", n, MM_DEVICE_LAMBDA(int i) { addHourglassControl(i, h); });
    }
    if (anyQuadraticFit_)
        parallelFor(ctx.backend, "solid_stress_rows", n, MM_DEVICE_LAMBDA(int i) {
            multiplyStressIntoRows(i, rows, stress, pressure, hourglassStress, material, solids);
        });
    SolidForceArgs f{p.get<Vec3>(field::position), p.get<float>(field::mass), p.get<float>(field::density),
                     material, solids, rows, stress, artificial_.data(), p.find<float>(field::phase), ctx.grid, ctx.boundary,
                     ctx.kernel,
                     1.0f / kernelW(ctx.kernel, spacing_), p.get<Vec3>(field::velocity), ctx.dt,
                     p.get<Vec3>(field::acceleration), anyArtificialStress_ ? artificialRate_.data() : nullptr};
    // 95 registers to 80, with a few spills: three blocks an SM instead of two (BENCHMARKS.md, Launch bounds).
    parallelFor<3>(ctx.backend, "solid_stress_force", n, MM_DEVICE_LAMBDA(int i) { addSolidStressForce(i, f); });
}

std::vector<Module::RateBound> SolidStressModule::rateBounds(const StepContext& ctx) const {
    const std::size_t n = std::size_t(ctx.particles.size());
    std::vector<RateBound> bounds;
    if (anyQuadraticFit_ && waveRate_.size() >= n)
        bounds.push_back({waveRate_.data(), cfl_ * kSolidWaveStepFactor, "quadratic_fit_waves"});
    if (anyArtificialStress_ && artificialRate_.size() >= n)
        bounds.push_back({artificialRate_.data(), cfl_, "artificial_stress"});
    return bounds;
}

Module::StepBound SolidStressModule::smallestTimeStep(const KernelParams& kernel) const {
    // Coincident, a pair weighs f = W(0) / W(dp), its largest.
    const float f = kernelW(kernel, 0.0f) / kernelW(kernel, spacing_), f4 = f * f * f * f;
    StepBound bound;
    for (const SolidMaterial& m : presentSolids_) {
        if (m.model == SolidModel::None || !(m.artificialStress > 0.0f)) continue;
        const float dt = cfl_ / artificialStressRate(m, artificialStressWeight(f4, m.quadraticFit), kernel);
        if (dt < bound.dt) bound = {dt, "artificial_stress"};
    }
    return bound;
}

namespace {
const std::vector<std::string> kSolidKinds = {"elastic", "plastic", "granular"};
}  // namespace

ModuleSpec solidStressModuleSpec() {
    ModuleSpec m;
    m.name = "solid_stress";
    m.summary = "deviatoric stress of elastic, plastic (Drucker-Prager) and granular solids, with the Jaumann rate";
    m.cost = {5, 13};  // us per particle-step on one CPU thread, ns on an H100
    m.keysOn = KeysOn::ForKinds;
    m.kinds = kSolidKinds;
    m.forces = ForceRole::Adds;
    const std::vector<std::string> plasticAndGranular = {"plastic", "granular"};
    ParameterSpec returnMapping =
        booleanKey("return_mapping", true, "scale the stress back onto the yield cone after each update (Bui et al. 2008)");
    returnMapping.computedDefault = [](const ParameterValues& v) { return v.number("cohesion") == 0.0 ? 1.0 : 0.0; };
    returnMapping.computedDefaultText = "true when cohesion is 0 (the paper uses it for dry sand, not for wet)";
    ParameterSpec operators = forKinds(
        choiceKey("stress_operators", "quadratic_fit", {"sph", "quadratic_fit"},
                  "`sph`: the paper's SPH sums, which read rigid spin as strain at edges and corners. "
                  "`quadratic_fit`: quadratic moving-least-squares gradient and its adjoint force, exact for spin "
                  "and bending at edges and corners (rotating cube, cantilever 3.9 %); walls take part in the fit "
                  "as a free-slip mirror while in contact; its gain capped at corners, so that it takes at most "
                  "1.5 times the steps of `sph` (README, Solids)"),
        {"elastic", "plastic"});
    // The fit carries the total stress in its pairs, which a melt must not (phase_change_module.cpp).
    operators.computedChoice = [](const ParameterValues& v) {
        return v.has("phase_mobility") && v.number("phase_mobility") > 0.0 ? std::string("sph")
                                                                           : std::string("quadratic_fit");
    };
    operators.computedDefaultText = "`quadratic_fit`; `sph` where phase_mobility > 0 (the fit cannot change phase)";
    m.materialKeys = {
        numberKey("artificial_viscosity", "", 0.1, Range::closed(0.0, 10.0), "Monaghan's alpha"),
        requiredNumberKey("youngs_modulus", "Pa", Range::positive(),
                          "E; K = E / (3 (1 - 2 nu)), G = E / (2 (1 + nu)) (paper eq. 7)"),
        requiredNumberKey("poisson_ratio", "", Range::open(-1.0, 0.5), "nu"),
        numberKey("artificial_stress", "", 0.3, Range::closed(0.0, 1.0),
                  "epsilon of Monaghan's artificial stress against the tensile instability (Gray et al. 2001)"),
        operators,
        forKinds(numberKey("hourglass_control", "", 0.3, Range::closed(0.0, 1.0),
                           "xi of the quadratic fit's hourglass damping: the part of a pair's relative velocity "
                           "that the fitted gradients do not explain is damped at viscosity xi c_P h"),
                 {"elastic", "plastic"}),
        forKinds(numberKey("hourglass_stiffness", "", 0.5, Range::closed(0.0, 10.0),
                           "alpha of the quadratic fit's hourglass stiffness: the part of a pair's offset that "
                           "the deformation gradients from the rest state do not explain is held by a spring of "
                           "alpha G; it keeps a body at rest from pairing up, where the damping has no velocity to act on"),
                 {"elastic"}),
        // A plastic body's rest lattice is not where it flows to: flattened to half its height,
        // the springs would hold its vertical pairs at half a spacing (README, Solids).
        forKinds(numberKey("hourglass_stiffness", "", 0.0, Range::closed(0.0, 10.0),
                           "as for elastic bodies; off by default, since the springs hold the image of the rest "
                           "lattice, which a plastic flow does not keep"),
                 {"plastic"}),
        // Granular matter breaks into sheets and grains, where the quadratic fit has no bound.
        forKinds(choiceKey("stress_operators", "sph", {"sph"}, "the paper's SPH sums"), {"granular"}),
        forKinds(requiredNumberKey("cohesion", "Pa", Range::positive(),
                                   "k_c of Drucker-Prager; with phi = 0 the yield stress is sqrt(J2) = 2 k_c / sqrt 3"),
                 {"plastic"}),
        forKinds(numberKey("friction_angle", "degrees", 0.0, Range{0.0, 90.0, false, true}, "phi"), {"plastic"}),
        forKinds(requiredNumberKey("friction_angle", "degrees", Range{0.0, 90.0, true, true}, "phi"), {"granular"}),
        forKinds(numberKey("cohesion", "Pa", 0.0, Range::nonNegative(), "k_c of Drucker-Prager (wet sand)"), {"granular"}),
        forKinds(returnMapping, {"granular"}),
        forKinds(booleanKey("tension_cracking", true,
                            "pressure never below the cone's apex -gamma_c / (3 alpha) (0 for dry sand); false "
                            "reproduces the paper's figure 7e"),
                 {"granular"}),
        forKinds(numberKey("dilatancy_angle", "degrees", 0.0, Range{0.0, 90.0, false, true},
                           "psi, at most friction_angle (0 in the paper)"),
                 plasticAndGranular),
    };
    // The keys are a solid's: a liquid beside it (water around a dissolving bunny) reads none.
    for (ParameterSpec& p : m.materialKeys)
        if (p.kinds.empty()) p.kinds = kSolidKinds;
    m.checkMaterial = [](const std::string& kind, const ParameterValues& v, const std::string& path) {
        if ((kind != "plastic" && kind != "granular") || v.number("dilatancy_angle") <= v.number("friction_angle")) return;
        throw Error(ErrorKind::InvalidScene, path + ".dilatancy_angle: = " + std::to_string(v.number("dilatancy_angle")) +
                                                 " must not exceed friction_angle (" +
                                                 std::to_string(v.number("friction_angle")) + ")");
    };
    FieldSpec stress{field::stress, FieldType::Float32, 6, "Pa",
                     "deviatoric stress s of solids, components xx, yy, zz, xy, yz, xz (zero in liquids)",
                     FieldExport::OnRequest};
    FieldSpec gradient{field::solidVelocityGradient, FieldType::Float32, 9, "1/s",
                       "velocity gradient (grad u)_ij of solid particles (zero in liquids)"};
    gradient.scratch = true;
    FieldSpec reference{field::referencePosition, FieldType::Float32, 3, "m",
                        "each particle's position in the rest state its hourglass stiffness measures from"};
    reference.needed = [](const SimulationSetup& s) { return usesHourglassStiffness(s.solids); };
    m.particleFields = {stress, gradient, reference};
    m.initializeFields = [](const SimulationSetup& s, ParticleStore& p) {
        if (!p.has(field::referencePosition)) return;
        std::vector<uint32_t> words(s.position.size() * 3);
        std::memcpy(words.data(), s.position.data(), words.size() * 4);
        p.uploadWords(field::referencePosition, words);
    };
    m.reads = {field::phase};  // the phase blend of (24, 26)
    m.create = [](const SimulationSetup& s) {
        return std::make_unique<SolidStressModule>(s.backend, s.solids, s.material, s.particleSpacing, s.timeStep.cfl);
    };
    return m;
}

}  // namespace mmsim
