#include "modules/wcsph_module.h"

#include <algorithm>

#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

namespace {
template <bool Mixed, int Shape>
void densityRatePass(Backend backend, int n, const DensityRateArgs& rate) {
    parallelFor<4>(backend, "wcsph_density_rate", n, MM_DEVICE_LAMBDA(int i) { computeDensityRate<Mixed, Shape>(i, rate); });
}

template <bool Mixed, int Shape>
void forcePass(Backend backend, int n, const ForceArgs& args) {
    parallelFor(backend, "wcsph_forces", n, MM_DEVICE_LAMBDA(int i) { computeFluidAcceleration<Mixed, Shape>(i, args); });
}

template <bool Mixed, int Shape>
void wallPressurePass(Backend backend, int n, const WallPressureArgs& wall) {
    parallelFor(backend, "wcsph_wall_pressure", n, MM_DEVICE_LAMBDA(int b) { extrapolateWallPressure<Mixed, Shape>(b, wall); });
}

constexpr int kCubic = int(KernelShape::CubicSpline), kWendland = int(KernelShape::WendlandC2);
// [mixed][Wendland C2]
constexpr void (*densityRatePasses[2][2])(Backend, int, const DensityRateArgs&) = {
    {densityRatePass<false, kCubic>, densityRatePass<false, kWendland>},
    {densityRatePass<true, kCubic>, densityRatePass<true, kWendland>}};
constexpr void (*forcePasses[2][2])(Backend, int, const ForceArgs&) = {
    {forcePass<false, kCubic>, forcePass<false, kWendland>}, {forcePass<true, kCubic>, forcePass<true, kWendland>}};
constexpr void (*wallPressurePasses[2][2])(Backend, int, const WallPressureArgs&) = {
    {wallPressurePass<false, kCubic>, wallPressurePass<false, kWendland>},
    {wallPressurePass<true, kCubic>, wallPressurePass<true, kWendland>}};

int wendland(const StepContext& ctx) { return ctx.kernel.shape == KernelShape::WendlandC2 ? 1 : 0; }
}  // namespace

WcsphModule::WcsphModule(Backend backend, const std::vector<WcsphMaterial>& materials)
    : materials_(backend, 0), newRate_(backend, 0) {
    materials_.upload(materials);
    for (const WcsphMaterial& m : materials) maxKinematicViscosity_ = std::max(maxKinematicViscosity_, m.kinematicViscosity);
}

void WcsphModule::computeState(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (newRate_.size() < std::size_t(n)) newRate_.resize(std::size_t(p.capacity()));
    DensityRateArgs rate{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                         p.get<float>(field::density), p.get<uint32_t>(field::material), materials_.data(),
                         mixtureIn(p), ctx.grid, ctx.boundary, ctx.kernel, ctx.gravity,
                         p.find<Mat3>(field::solidVelocityGradient), p.find<float>(field::phase),
                         newRate_.data()};
    // Each neighbour loop is compiled four times: with the mixtures' blends (23) and without
    // them for a scene of pure materials, and for each kernel shape (BENCHMARKS.md, Where a
    // step's time goes). The cap takes the mixed density rate from 72 registers to 64 without
    // spills, four blocks an SM; the pure one needs 56.
    densityRatePasses[rate.mixture.concentration != nullptr][wendland(ctx)](ctx.backend, n, rate);

    float* density = p.get<float>(field::density);
    const float* newRate = newRate_.data();
    float* pressure = p.get<float>(field::pressure);
    const uint32_t* material = rate.material;
    const WcsphMaterial* materials = materials_.data();
    const float* solidFraction = rate.solidFraction;
    const MixtureView mixture = rate.mixture;
    const float dt = ctx.dt;
    parallelFor(ctx.backend, "wcsph_density_update", n, MM_DEVICE_LAMBDA(int i) {
        updateDensityPressure(i, density, newRate, pressure, material, materials, mixture, solidFraction, dt);
    });

    WallPressureArgs wall{ctx.boundary, rate.position, density, pressure, material,
                          materials, mixture, ctx.grid, ctx.kernel, ctx.gravity};
    wallPressurePasses[mixture.concentration != nullptr][wendland(ctx)](ctx.backend, ctx.boundary.count, wall);
}

void WcsphModule::addForces(StepContext& ctx) {
    ParticleStore& p = ctx.particles;
    ForceArgs args{p.get<Vec3>(field::position), p.get<Vec3>(field::velocity), p.get<float>(field::mass),
                   p.get<float>(field::density), p.get<float>(field::pressure), p.get<uint32_t>(field::material),
                   materials_.data(), mixtureIn(p), p.find<float>(field::phase), ctx.grid, ctx.boundary, ctx.kernel, ctx.gravity, ctx.dt,
                   p.get<Vec3>(field::acceleration)};
    forcePasses[args.mixture.concentration != nullptr][wendland(ctx)](ctx.backend, p.size(), args);
}

Module::StepBound WcsphModule::maxTimeStep(const StepContext& ctx) const {
    if (maxKinematicViscosity_ <= 0.0f) return Module::maxTimeStep(ctx);
    const float h = 0.5f * ctx.kernel.H;
    return {0.125f * h * h / maxKinematicViscosity_, "viscosity"};
}

ModuleSpec wcsphModuleSpec() {
    ModuleSpec m;
    m.name = "wcsph";
    m.summary = "weakly compressible SPH: continuity density, Tait pressure, viscosity, gravity, particle walls";
    m.cost = {5.8, 9};  // us per particle-step on one CPU thread, ns on an H100
    m.keysOn = KeysOn::Always;
    m.kinds = {"fluid"};
    m.forces = ForceRole::Writes;
    m.materialKeys = {
        requiredNumberKey("density", "kg/m^3", Range::positive(), "rest density rho0"),
        numberKey("speed_of_sound", "m/s", 0.0, Range::nonNegative(),
                  "c0 of the Tait equation; 0 = automatic: for liquids 10 x the free-fall speed over the scene's "
                  "height, or 10 x the fastest initial velocity if larger; for solids sqrt(K / rho0), so that the "
                  "Tait bulk modulus rho0 c0^2 is the material's K, and at least the liquids' value"),
        forKinds(numberKey("artificial_viscosity", "", 0.05, Range::closed(0.0, 10.0), "Monaghan's alpha"), {"fluid"}),
        numberKey("viscosity", "m^2/s", 0.0, Range::nonNegative(),
                  "kinematic viscosity nu (Morris et al. 1997); adds the limit dt <= 0.125 h^2 / nu. A material "
                  "that changes phase: its liquid's, weighed by the liquid fraction"),
    };
    m.sourceKeys = {choiceKey("initial_pressure", "zero", {"zero", "hydrostatic"},
                              "`hydrostatic`: each particle starts at the pressure of its depth below the source's top, "
                              "rho0 g depth, and the density the Tait equation gives for it (water at rest in a "
                              "container: no start-up transient)")};
    m.boundaryKeys = {
        numberKey("viscosity", "", 0.0, Range::closed(0.0, 10.0),
                  "Monaghan alpha against this boundary: a viscous wall drag (it weakens as the spacing shrinks); "
                  "0 = free slip"),
        numberKey("friction", "", 0.0, Range::closed(0.0, 10.0),
                  "Coulomb friction coefficient mu: the tangential deceleration is at most mu times the wall's "
                  "push, and never reverses a particle; what sand and solids resting on a floor need (tan 30 deg = "
                  "0.58)"),
    };
    FieldSpec viscosity{boundary_field::viscosity, FieldType::Float32, 1, "1", "artificial viscosity against the wall"};
    viscosity.initialKey = "viscosity";
    FieldSpec friction{boundary_field::friction, FieldType::Float32, 1, "1", "Coulomb friction coefficient"};
    friction.initialKey = "friction";
    FieldSpec densityRatio{boundary_field::densityRatio, FieldType::Float32, 1, "1", "density over rest density"};
    densityRatio.initialValue = 1.0f;
    m.boundaryFields = {viscosity, friction,
                        {boundary_field::pressure, FieldType::Float32, 1, "Pa", "pressure extrapolated from the fluid"},
                        densityRatio};
    m.reads = {field::solidVelocityGradient,  // the continuity of quadratic-fit solids
               field::phase,                  // the phase blend of tension and viscosity
               field::concentration};         // mixture densities and viscosities (23)
    m.create = [](const SimulationSetup& s) { return std::make_unique<WcsphModule>(s.backend, s.materials); };
    return m;
}

}  // namespace mmsim
