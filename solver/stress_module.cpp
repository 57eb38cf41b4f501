#include "solver/stress_module.h"

#include <algorithm>
#include <limits>

#include "solver/launch.h"

namespace mmsim {

StressModule::StressModule(Backend backend, const std::vector<SolidMaterial>& solids, float particleSpacing, float cfl)
    : solids_(backend, 0),
      anyQuadraticFit_(std::any_of(solids.begin(), solids.end(),
                                   [](const SolidMaterial& m) { return m.model != 0 && m.quadraticFit; })),
      rows_(backend, 0), gradient_(backend, 0), artificial_(backend, 0), waveRate_(backend, 0),
      spacing_(particleSpacing), cfl_(cfl) {
    solids_.upload(solids);
}

bool StressModule::needed(const std::vector<SolidMaterial>& solids) {
    return std::any_of(solids.begin(), solids.end(), [](const SolidMaterial& m) { return m.model != 0; });
}

std::vector<FieldSpec> StressModule::fields() const {
    return {{field::stress, FieldType::Float32, 6, "Pa",
             "deviatoric stress s of solids, components xx, yy, zz, xy, yz, xz (zero in fluids)"}};
}

void StressModule::computeKinematics(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (gradient_.size() < std::size_t(n)) {
        const std::size_t capacity = std::size_t(p.capacity());
        gradient_.resize(capacity);
        artificial_.resize(capacity);
        if (anyQuadraticFit_) {
            rows_.resize(capacity);
            waveRate_.resize(capacity);
        }
    }
    SolidOperatorArgs g{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                        p.get<float>(field::density), p.get<uint32_t>(field::material), solids_.data(),
                        p.get<SymTensor>(field::stress), p.get<float>(field::pressure), ctx.grid, ctx.boundary,
                        kWallContactSpacings * spacing_, ctx.kernel, anyQuadraticFit_ ? rows_.data() : nullptr,
                        gradient_.data(), anyQuadraticFit_ ? waveRate_.data() : nullptr};
    parallelFor(ctx.backend, "solid_operator", n, MM_DEVICE_LAMBDA(int i) { computeSolidOperator(i, g); });
    ctx.solidVelocityGradient = gradient_.data();
}

void StressModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    StressUpdateArgs u{p.get<uint32_t>(field::material), solids_.data(), p.get<float>(field::pressure),
                       gradient_.data(), p.get<SymTensor>(field::stress), ctx.dt};
    parallelFor(ctx.backend, "solid_stress_update", n, MM_DEVICE_LAMBDA(int i) { updateDeviatoricStress(i, u); });

    const SolidMaterial* solids = solids_.data();
    const uint32_t* material = u.material;
    const SymTensor* stress = u.stress;
    const float* pressure = u.pressure;
    const float* density = p.get<float>(field::density);
    SymTensor* artificial = artificial_.data();
    parallelFor(ctx.backend, "solid_artificial_stress", n, MM_DEVICE_LAMBDA(int i) {
        const SolidMaterial m = solids[material[i]];
        artificial[i] = m.model == 0 ? SymTensor{0, 0, 0, 0, 0, 0}
                                     : artificialStressOf(m.artificialStress, stress[i], pressure[i], density[i]);
    });
}

void StressModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    SolidOperatorRows* rows = rows_.data();
    const SymTensor* stress = p.get<SymTensor>(field::stress);
    const float* pressure = p.get<float>(field::pressure);
    const uint32_t* material = p.get<uint32_t>(field::material);
    const SolidMaterial* solids = solids_.data();
    if (anyQuadraticFit_)
        parallelFor(ctx.backend, "solid_stress_rows", n, MM_DEVICE_LAMBDA(int i) {
            multiplyStressIntoRows(i, rows, stress, pressure, material, solids);
        });
    SolidForceArgs f{p.get<Vec3>(field::position), p.get<float>(field::mass), p.get<float>(field::density),
                     material, solids, rows, stress, artificial_.data(), ctx.grid, ctx.boundary, ctx.kernel,
                     1.0f / cubicW(ctx.kernel, spacing_), p.get<Vec3>(field::velocity), ctx.dt,
                     p.get<Vec3>(field::acceleration)};
    parallelFor(ctx.backend, "solid_stress_force", n, MM_DEVICE_LAMBDA(int i) { addSolidStressForce(i, f); });
}

float StressModule::maxTimeStep(const StepContext& ctx) const {
    if (!anyQuadraticFit_ || waveRate_.size() < std::size_t(ctx.particles.size())) return std::numeric_limits<float>::infinity();
    const float rate = reduceMax(ctx.backend, waveRate_.data(), ctx.particles.size());
    if (!(rate > 0.0f)) return std::numeric_limits<float>::infinity();
    return cfl_ * kSolidWaveStepFactor / rate;
}

}  // namespace mmsim
