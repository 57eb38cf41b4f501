#include "solver/wcsph_module.h"

#include <algorithm>

#include "solver/launch.h"

namespace mmsim {

WcsphModule::WcsphModule(Backend backend, const std::vector<FluidMaterial>& materials)
    : materials_(backend, 0), newRate_(backend, 0) {
    materials_.upload(materials);
    for (const FluidMaterial& m : materials) maxKinematicViscosity_ = std::max(maxKinematicViscosity_, m.kinematicViscosity);
}

void WcsphModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (newRate_.size() < std::size_t(n)) newRate_.resize(std::size_t(p.capacity()));
    DensityRateArgs rate{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                         p.get<float>(field::density), p.get<uint32_t>(field::material), materials_.data(),
                         ctx.grid, ctx.boundary, ctx.kernel, ctx.gravity, ctx.solidVelocityGradient,
                         newRate_.data()};
    parallelFor(ctx.backend, "wcsph_density_rate", n, MM_DEVICE_LAMBDA(int i) { computeDensityRate(i, rate); });

    float* density = p.get<float>(field::density);
    const float* newRate = newRate_.data();
    float* pressure = p.get<float>(field::pressure);
    const uint32_t* material = rate.material;
    const FluidMaterial* materials = materials_.data();
    const float dt = ctx.dt;
    parallelFor(ctx.backend, "wcsph_density_update", n, MM_DEVICE_LAMBDA(int i) {
        updateDensityPressure(i, density, newRate, pressure, material, materials, dt);
    });

    WallPressureArgs wall{ctx.boundary, rate.position, density, pressure, material,
                          materials, ctx.grid, ctx.kernel, ctx.gravity};
    parallelFor(ctx.backend, "wcsph_wall_pressure", ctx.boundary.count,
                MM_DEVICE_LAMBDA(int b) { extrapolateWallPressure(b, wall); });
}

void WcsphModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    ForceArgs args{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                   p.get<float>(field::density), p.get<float>(field::pressure), p.get<uint32_t>(field::material),
                   materials_.data(), ctx.grid, ctx.boundary, ctx.kernel, ctx.gravity, ctx.dt,
                   p.get<Vec3>(field::acceleration)};
    parallelFor(ctx.backend, "wcsph_forces", p.size(), MM_DEVICE_LAMBDA(int i) { computeFluidAcceleration(i, args); });
}

float WcsphModule::maxTimeStep(const StepContext& ctx) const {
    if (maxKinematicViscosity_ <= 0.0f) return Module::maxTimeStep(ctx);
    const float h = 0.5f * ctx.kernel.H;
    return 0.125f * h * h / maxKinematicViscosity_;
}

}  // namespace mmsim
