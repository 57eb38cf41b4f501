#include "solver/wcsph_module.h"

#include <algorithm>

#include "solver/launch.h"

namespace mmsim {

WcsphModule::WcsphModule(Backend backend, const std::vector<FluidMaterial>& materials)
    : materials_(backend, 0) {
    materials_.upload(materials);
    for (const FluidMaterial& m : materials) maxKinematicViscosity_ = std::max(maxKinematicViscosity_, m.kinematicViscosity);
}

void WcsphModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    DensityArgs args{p.get<Vec3>(field::position), p.get<float>(field::mass), p.get<uint32_t>(field::material),
                     materials_.data(), ctx.grid, ctx.boundary, ctx.kernel, p.get<float>(field::density),
                     p.get<float>(field::pressure)};
    parallelFor(ctx.backend, "wcsph_density", p.size(), MM_DEVICE_LAMBDA(int i) { computeDensityPressure(i, args); });
}

void WcsphModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    ForceArgs args{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                   p.get<float>(field::density), p.get<float>(field::pressure), p.get<uint32_t>(field::material),
                   materials_.data(), ctx.grid, ctx.boundary, ctx.kernel, ctx.gravity,
                   p.get<Vec3>(field::acceleration)};
    parallelFor(ctx.backend, "wcsph_forces", p.size(), MM_DEVICE_LAMBDA(int i) { computeFluidAcceleration(i, args); });
}

float WcsphModule::maxTimeStep(const StepContext& ctx) const {
    if (maxKinematicViscosity_ <= 0.0f) return Module::maxTimeStep(ctx);
    const float h = 0.5f * ctx.kernel.H;
    return 0.125f * h * h / maxKinematicViscosity_;
}

}  // namespace mmsim
