#include "modules/concentration_module.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "modules/heat_module.h"
#include "solver/errors.h"
#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

namespace {
/// Without heat, the temperature of the entropy term R T / V_M (the paper holds it constant
/// where it plays no part).
constexpr float kAmbientTemperature = 293.15f;
}  // namespace

ConcentrationModule::ConcentrationModule(Backend backend, const std::vector<ConcentrationMaterial>& materials,
                                         const std::vector<float>& restDensity, float hottest, float coldest)
    : materials_(backend, 0), restDensity_(backend, 0), potential_(backend, 0), rate_(backend, 0), scale_(backend, 0),
      count_(int(materials.size())) {
    materials_.upload(materials);
    restDensity_.upload(restDensity);
    maxMobility_ = maxDiffusivity_ = maxMixingEnergy_ = maxGradientEnergy_ = 0.0f;
    for (const ConcentrationMaterial& m : materials) {
        maxMobility_ = std::max(maxMobility_, m.mobility);
        maxDiffusivity_ = std::max(maxDiffusivity_, m.mobility * kGasConstant * hottest / m.molarVolume);
        maxMixingEnergy_ = std::max(maxMixingEnergy_, std::abs(m.mixingEnergy));
        maxGradientEnergy_ = std::max(maxGradientEnergy_, m.gradientEnergy);
        // The phase part's contrast between a solid and a liquid particle, 2 |Z (T - T_m) / T_m|.
        if (m.latentHeat != 0.0f)
            for (const float T : {hottest, coldest})
                maxMixingEnergy_ = std::max(maxMixingEnergy_, 2.0f * std::abs(m.latentHeat * (T - m.transitionTemperature) /
                                                                               m.transitionTemperature));
    }
}

void ConcentrationModule::diffuse(StepContext& ctx, float dt) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    const std::size_t words = std::size_t(p.capacity()) * std::size_t(count_);
    if (rate_.size() < std::size_t(n) * std::size_t(count_)) {
        potential_.resize(words);
        rate_.resize(words);
        scale_.resize(std::size_t(p.capacity()));
    }
    ConcentrationArgs a{p.get<Vec3>(field::position),
                        p.get<float>(field::mass),
                        p.get<float>(field::density),
                        p.getFloats(field::concentration),
                        p.find<float>(field::temperature),
                        kAmbientTemperature,
                        p.find<float>(field::phase),
                        materials_.data(),
                        restDensity_.data(),
                        count_,
                        ctx.grid,
                        ctx.kernel,
                        scale_.data(),
                        potential_.data(),
                        rate_.data()};
    if (ctx.time != scaledAt_) {  // the positions hold through a step's substeps
        parallelFor(ctx.backend, "concentration_scale", n, MM_DEVICE_LAMBDA(int i) { computeConcentrationScale(i, a); });
        scaledAt_ = ctx.time;
    }
    parallelFor(ctx.backend, "concentration_potential", n, MM_DEVICE_LAMBDA(int i) { computeChemicalPotential(i, a); });
    parallelFor(ctx.backend, "concentration_rate", n, MM_DEVICE_LAMBDA(int i) { computeConcentrationRate(i, a); });
    float* concentration = p.getFloats(field::concentration);
    const float* rate = rate_.data();
    const float* restDensity = restDensity_.data();
    float* mass = p.get<float>(field::mass);
    float* density = p.get<float>(field::density);
    const int M = count_;
    parallelFor(ctx.backend, "concentration_update", n, MM_DEVICE_LAMBDA(int i) {
        updateConcentration(i, concentration, rate, M, dt, restDensity, mass, density);
    });
}

float ConcentrationModule::maxDiffusionStep(const StepContext& ctx) const {
    const float h = 0.5f * ctx.kernel.H;
    return explicitDiffusionStep(
        ctx.kernel, maxDiffusivity_ + maxMobility_ * (0.5f * maxMixingEnergy_ + 10.0f * maxGradientEnergy_ / (h * h)));
}

bool carriesConcentrations(const SimulationSetup& s) {
    const bool mobile = std::any_of(s.materialValues.begin(), s.materialValues.end(),
                                    [](const ParameterValues& v) {
                                        return v.has("concentration_mobility") && v.number("concentration_mobility") > 0.0;
                                    });
    const bool mixedAtStart = std::any_of(s.sourceValues.begin(), s.sourceValues.end(),
                                          [](const ParameterValues& v) { return !v.fractions("concentration").empty(); });
    return mobile || mixedAtStart;
}

ModuleSpec concentrationModuleSpec() {
    ModuleSpec m;
    m.name = "concentration";
    m.summary = "volume fractions of the scene's materials, exchanged by Cahn-Hilliard (paper eqs. 18, 19, 21, 25)";
    m.cost = {3, 5};  // us per particle-step on one CPU thread, ns on an H100
    m.keysOn = KeysOn::WhenGiven;
    m.materialKeys = {
        numberKey("concentration_mobility", "m^5/(J s)", 0.0, Range::nonNegative(),
                  "L_CH of the Cahn-Hilliard equation (18), weighed by each particle's concentrations (23); the "
                  "diffusivity is D = L_CH R T / V_M. 0 = its particles exchange nothing (materials that do not mix)"),
        numberKey("molar_volume", "m^3/mol", 1.8e-5, Range::positive(),
                  "V_M of the entropy term (R T / V_M) c ln c of (25) (water: 1.8e-5)"),
        numberKey("mixing_energy", "J/m^3", 0.0, Range::any(),
                  "chi of the regular-solution term sum chi_mn c_m c_n added to (25), chi_mn the mean of the two "
                  "materials' values: above 2 R T / V_M a half-and-half mixture separates (spinodal decomposition), "
                  "below it mixes"),
        numberKey("concentration_interface_energy", "(J/m)^0.5", 0.01, Range::nonNegative(),
                  "xi of (19): the interface's gradient energy xi^2 |grad c|^2 / 2"),
    };
    FieldSpec concentration{field::concentration, FieldType::Float32, 1, "1",
                            "volume fraction of each material (columns: material_names); each row sums to 1 (paper eq. 21)",
                            FieldExport::Always};
    concentration.perMaterial = true;
    m.sourceKeys = {fractionsKey("concentration", "pure: 1 of the source's material",
                                 "initial volume fractions of its particles, by material name, e.g. {\"water\": 0.7, "
                                 "\"sugar\": 0.3}; the particles' density, viscosity, heat capacity, latent heat, "
                                 "conductivity and transition temperature are the mixtures (23), and their mass is the "
                                 "mixture's density times their volume")};
    m.particleFields = {concentration};
    m.reads = {field::temperature, field::phase};
    m.needed = carriesConcentrations;
    m.initializeFields = [](const SimulationSetup& s, ParticleStore& p) {
        const std::size_t M = s.materialValues.size(), n = s.position.size();
        // Each source's normalised fractions, by material index; empty: pure in its material.
        std::vector<std::vector<float>> bySource(s.sourceValues.size());
        for (std::size_t k = 0; k < bySource.size(); ++k) {
            const std::map<std::string, double> given = s.sourceValues[k].fractions("concentration");
            if (given.empty()) continue;
            bySource[k].assign(M, 0.0f);
            float sum = 0.0f;
            for (const auto& [name, value] : given) {
                const std::size_t m = std::size_t(std::find(s.materialNames.begin(), s.materialNames.end(), name) -
                                                  s.materialNames.begin());
                bySource[k][m] = float(value);
                sum += float(value);
            }
            for (float& v : bySource[k]) v /= sum;
        }
        std::vector<float> c(n * M, 0.0f), mass = p.downloadFloats(field::mass), density = p.downloadFloats(field::density);
        for (std::size_t i = 0; i < n; ++i) {
            float* ci = &c[i * M];
            const std::vector<float>& given = bySource[s.sourceOf[i]];
            if (given.empty()) {
                ci[s.material[i]] = 1.0f;
                continue;
            }
            float rho = 0.0f, B = 0.0f;
            for (std::size_t k = 0; k < M; ++k) {
                rho += (ci[k] = given[k]) * s.materials[k].restDensity;
                B += given[k] * s.materials[k].taitStiffness;
            }
            // The sampled mass is the own material's: a mixture's is rho_mix / rho0 of it. The
            // sampled density holds the own material's hydrostatic start (or rest): the mixture
            // starts at rho_mix / rho0 times that pressure, through its own Tait stiffness.
            const WcsphMaterial& own = s.materials[s.material[i]];
            const float scale = rho / own.restDensity;
            const float pressure = scale * own.taitStiffness * (std::pow(density[i] / own.restDensity, float(own.eosExponent)) - 1.0f);
            mass[i] *= scale;
            density[i] = rho * std::pow(1.0f + pressure / B, 1.0f / float(own.eosExponent));
        }
        p.uploadFloats(field::concentration, c);
        p.uploadFloats(field::mass, mass);
        p.uploadFloats(field::density, density);
    };
    m.create = [](const SimulationSetup& s) {
        if (s.materialValues.size() > std::size_t(kMaxConcentrations))
            throw Error(ErrorKind::InvalidScene, "materials: concentrations are carried for at most " +
                                                     std::to_string(kMaxConcentrations) + " materials, not " +
                                                     std::to_string(s.materialValues.size()));
        std::vector<ConcentrationMaterial> materials;
        for (std::size_t k = 0; k < s.materialValues.size(); ++k) {
            const ParameterValues& v = s.materialValues[k];
            const double xi = v.number("concentration_interface_energy");
            ConcentrationMaterial cm{float(v.number("concentration_mobility")), float(v.number("molar_volume")),
                                     float(v.number("mixing_energy")), float(xi * xi), 0.0f, 0.0f, 0};
            // The phase part of (25) where the material has a transition (phase_change keys).
            if (v.has("transition_temperature") && v.number("transition_temperature") > 0.0 &&
                v.number("latent_heat") > 0.0) {
                const double sign = v.choice("phase_change") == "sets" ? -1.0 : 1.0;
                cm.latentHeat = float(sign * v.number("latent_heat") * v.number("density"));
                cm.transitionTemperature = float(v.number("transition_temperature"));
                cm.smoothInterpolation = v.choice("phase_interpolation") == "smooth" ? 1 : 0;
            }
            materials.push_back(cm);
        }
        // The hottest and coldest the scene can get: its sources and walls (heat has no other source).
        float hottest = kAmbientTemperature, coldest = kAmbientTemperature;
        for (const std::vector<ParameterValues>* objects : {&s.sourceValues, &s.boundaryValues})
            for (const ParameterValues& v : *objects)
                if (v.has("temperature")) {
                    hottest = std::max(hottest, float(v.number("temperature")));
                    coldest = std::min(coldest, float(v.number("temperature")));
                }
        std::vector<float> restDensity;
        for (const WcsphMaterial& w : s.materials) restDensity.push_back(w.restDensity);
        return std::make_unique<ConcentrationModule>(s.backend, materials, restDensity, hottest, coldest);
    };
    return m;
}

}  // namespace mmsim
