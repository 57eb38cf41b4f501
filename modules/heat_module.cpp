#include "modules/heat_module.h"

#include <algorithm>
#include <limits>

#include "modules/concentration_module.h"
#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

HeatModule::HeatModule(Backend backend, const std::vector<HeatMaterial>& materials, float maxDiffusivity)
    : materials_(backend, 0), rate_(backend, 0), scale_(backend, 0), maxDiffusivity_(maxDiffusivity) {
    materials_.upload(materials);
}

void HeatModule::diffuse(StepContext& ctx, float dt) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (rate_.size() < std::size_t(n)) {
        rate_.resize(std::size_t(p.capacity()));
        scale_.resize(std::size_t(p.capacity()));
    }
    ParticleStore& walls = ctx.boundaryParticles;
    const bool anyWalls = walls.size() > 0;
    HeatRateArgs a{p.get<Vec3>(field::position),
                   p.get<float>(field::mass),
                   p.get<float>(field::density),
                   p.get<uint32_t>(field::material),
                   p.get<float>(field::temperature),
                   materials_.data(),
                   mixtureIn(p),
                   ctx.grid,
                   ctx.boundary,
                   anyWalls ? walls.get<float>(boundary_field::temperature) : nullptr,
                   anyWalls ? walls.get<float>(boundary_field::conductivity) : nullptr,
                   ctx.kernel,
                   scale_.data(),
                   rate_.data()};
    if (ctx.time != scaledAt_) {  // the positions hold through a step's substeps
        parallelFor(ctx.backend, "heat_scale", n, MM_DEVICE_LAMBDA(int i) { computeHeatScale(i, a); });
        scaledAt_ = ctx.time;
    }
    parallelFor(ctx.backend, "heat_rate", n, MM_DEVICE_LAMBDA(int i) { computeTemperatureRate(i, a); });
    float* temperature = p.get<float>(field::temperature);
    const float* rate = rate_.data();
    parallelFor(ctx.backend, "heat_update", n, MM_DEVICE_LAMBDA(int i) { temperature[i] += dt * rate[i]; });
}

float HeatModule::maxDiffusionStep(const StepContext& ctx) const {
    return explicitDiffusionStep(ctx.kernel, maxDiffusivity_);
}

ModuleSpec heatModuleSpec() {
    ModuleSpec m;
    m.name = "heat";
    m.summary = "temperature conducted between particles and to walls held at a temperature (paper eq. 22)";
    m.cost = {1, 1.5};  // us per particle-step on one CPU thread, ns on an H100
    m.keysOn = KeysOn::WhenGiven;
    m.materialKeys = {
        requiredNumberKey("conductivity", "W/(m K)", Range::nonNegative(),
                          "thermal conductivity k; pairs of two materials conduct with the harmonic mean"),
        requiredNumberKey("heat_capacity", "J/(kg K)", Range::positive(), "specific heat capacity c"),
    };
    m.sourceKeys = {numberKey("temperature", "K", 293.15, Range::positive(), "initial temperature")};
    m.boundaryKeys = {
        numberKey("temperature", "K", 293.15, Range::positive(), "the temperature the boundary is held at"),
        numberKey("conductivity", "W/(m K)", 0.0, Range::nonNegative(),
                  "the boundary's thermal conductivity; 0 = insulated (no heat crosses it)"),
    };
    FieldSpec temperature{field::temperature, FieldType::Float32, 1, "K", "temperature", FieldExport::Always};
    temperature.initialKey = "temperature";
    m.particleFields = {temperature};
    FieldSpec wallTemperature{boundary_field::temperature, FieldType::Float32, 1, "K", "held temperature"};
    wallTemperature.initialKey = "temperature";
    FieldSpec wallConductivity{boundary_field::conductivity, FieldType::Float32, 1, "W/(m K)",
                               "thermal conductivity (0: insulated)"};
    wallConductivity.initialKey = "conductivity";
    m.boundaryFields = {wallTemperature, wallConductivity};
    m.grids = {{"temperature", field::temperature, "K", true}};
    m.reads = {field::concentration};
    m.create = [](const SimulationSetup& s) {
        std::vector<HeatMaterial> materials;
        float wallConductivity = 0.0f, partners = 0.0f, maxDiffusivity = 0.0f;
        for (const ParameterValues& b : s.boundaryValues)
            wallConductivity = std::max(wallConductivity, float(b.number("conductivity")));
        for (std::size_t k = 0; k < s.materialValues.size(); ++k) {
            const ParameterValues& v = s.materialValues[k];
            const HeatMaterial h{float(v.number("conductivity")), float(v.number("heat_capacity")),
                                 s.materials[k].restDensity};
            materials.push_back(h);
            partners = std::max(partners, h.conductivity);
        }
        // A pair conducts with the harmonic mean 2 k_i k_j / (k_i + k_j), which grows with k_j:
        // each material's fastest pair is with the best conductor it can touch. A mixture (23)
        // conducts no better than its best conductor and stores no less than its least capacity.
        const bool mixtures = carriesConcentrations(s);
        float leastCapacity = std::numeric_limits<float>::infinity();
        for (std::size_t k = 0; k < materials.size(); ++k)
            leastCapacity = std::min(leastCapacity, s.materials[k].restDensity * materials[k].heatCapacity);
        for (std::size_t k = 0; k < materials.size(); ++k) {
            const float ki = mixtures ? partners : materials[k].conductivity, kj = std::max(partners, wallConductivity);
            const float pair = ki + kj > 0.0f ? 2.0f * ki * kj / (ki + kj) : 0.0f;
            const float capacity = mixtures ? leastCapacity : s.materials[k].restDensity * materials[k].heatCapacity;
            maxDiffusivity = std::max(maxDiffusivity, pair / capacity);
        }
        return std::make_unique<HeatModule>(s.backend, materials, maxDiffusivity);
    };
    return m;
}

}  // namespace mmsim
