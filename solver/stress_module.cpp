#include "solver/stress_module.h"

#include <algorithm>

#include "solver/launch.h"

namespace mmsim {

StressModule::StressModule(Backend backend, const std::vector<SolidMaterial>& solids, float particleSpacing)
    : solids_(backend, 0), gradient_(backend, 0), artificial_(backend, 0), spacing_(particleSpacing) {
    solids_.upload(solids);
    for (const SolidMaterial& m : solids) maxArtificialStress_ = std::max(maxArtificialStress_, m.artificialStress);
}

bool StressModule::needed(const std::vector<SolidMaterial>& solids) {
    return std::any_of(solids.begin(), solids.end(), [](const SolidMaterial& m) { return m.model != 0; });
}

std::vector<FieldSpec> StressModule::fields() const {
    return {{field::stress, FieldType::Float32, 6, "Pa",
             "deviatoric stress s of solids, components xx, yy, zz, xy, yz, xz (zero in fluids)"}};
}

void StressModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (gradient_.size() < std::size_t(n)) {
        gradient_.resize(std::size_t(p.capacity()));
        artificial_.resize(std::size_t(p.capacity()));
    }
    VelocityGradientArgs g{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                           p.get<float>(field::density), p.get<uint32_t>(field::material), solids_.data(),
                           ctx.grid, ctx.kernel, gradient_.data()};
    parallelFor(ctx.backend, "solid_velocity_gradient", n, MM_DEVICE_LAMBDA(int i) { computeVelocityGradient(i, g); });

    StressUpdateArgs u{g.material, solids_.data(), p.get<float>(field::pressure), gradient_.data(),
                       p.get<SymTensor>(field::stress), ctx.dt};
    parallelFor(ctx.backend, "solid_stress_update", n, MM_DEVICE_LAMBDA(int i) { updateDeviatoricStress(i, u); });

    const SolidMaterial* solids = solids_.data();
    const uint32_t* material = g.material;
    const SymTensor* stress = u.stress;
    const float* pressure = u.pressure;
    const float* density = g.density;
    SymTensor* artificial = artificial_.data();
    parallelFor(ctx.backend, "solid_artificial_stress", n, MM_DEVICE_LAMBDA(int i) {
        const SolidMaterial m = solids[material[i]];
        artificial[i] = m.model == 0 ? SymTensor{0, 0, 0, 0, 0, 0}
                                     : artificialStressOf(m.artificialStress, stress[i], pressure[i], density[i]);
    });
}

void StressModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    StressForceArgs f{p.get<Vec3>(field::position), p.get<float>(field::mass), p.get<float>(field::density),
                      p.get<uint32_t>(field::material), solids_.data(), p.get<SymTensor>(field::stress),
                      artificial_.data(), ctx.grid, ctx.kernel, 1.0f / cubicW(ctx.kernel, spacing_),
                      p.get<Vec3>(field::acceleration)};
    parallelFor(ctx.backend, "solid_stress_force", p.size(), MM_DEVICE_LAMBDA(int i) { addStressDivergence(i, f); });
}

}  // namespace mmsim
