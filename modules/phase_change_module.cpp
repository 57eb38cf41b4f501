#include "modules/phase_change_module.h"

#include <algorithm>
#include <limits>

#include "modules/heat_module.h"
#include "solver/errors.h"
#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

PhaseChangeModule::PhaseChangeModule(Backend backend, const std::vector<PhaseMaterial>& materials)
    : materials_(backend, 0), laplacian_(backend, 0), scale_(backend, 0) {
    materials_.upload(materials);
    // A mixture's L_AC and xi^2 (23) are at most the largest of each.
    float mobility = 0.0f, xi2 = 0.0f;
    for (const PhaseMaterial& m : materials)
        if (m.evolves) {
            mobility = std::max(mobility, m.mobility);
            xi2 = std::max(xi2, m.gradientEnergy);
        }
    maxDiffusivity_ = mobility * xi2;
}

void PhaseChangeModule::diffuse(StepContext& ctx, float dt) {
    ParticleStore& p = ctx.particles;
    const int n = p.size();
    if (laplacian_.size() < std::size_t(n)) {
        laplacian_.resize(std::size_t(p.capacity()));
        scale_.resize(std::size_t(p.capacity()));
    }
    PhaseRateArgs a{p.get<Vec3>(field::position), p.get<float>(field::mass), p.get<float>(field::density),
                    p.get<uint32_t>(field::material), p.get<float>(field::phase), materials_.data(), ctx.grid,
                    ctx.kernel, scale_.data(), laplacian_.data()};
    if (ctx.time != scaledAt_) {  // the positions hold through a step's substeps
        parallelFor(ctx.backend, "phase_scale", n, MM_DEVICE_LAMBDA(int i) { computePhaseScale(i, a); });
        scaledAt_ = ctx.time;
    }
    parallelFor(ctx.backend, "phase_laplacian", n, MM_DEVICE_LAMBDA(int i) { computePhaseLaplacian(i, a); });
    const uint32_t* material = a.material;
    const PhaseMaterial* materials = a.materials;
    const float* laplacian = a.laplacian;
    const MixtureView mix = mixtureIn(p);
    float* solidFraction = p.get<float>(field::phase);
    float* temperature = p.get<float>(field::temperature);
    parallelFor(ctx.backend, "phase_update", n, MM_DEVICE_LAMBDA(int i) {
        updatePhase(i, material, materials, mix, laplacian, solidFraction, temperature, dt);
    });
}

float PhaseChangeModule::maxDiffusionStep(const StepContext& ctx) const {
    return explicitDiffusionStep(ctx.kernel, maxDiffusivity_);
}

namespace {
const std::vector<std::string> kPhaseKinds = {"elastic", "plastic"};

bool changesPhase(const std::string& kind, const ParameterValues& v) {
    return std::count(kPhaseKinds.begin(), kPhaseKinds.end(), kind) && v.number("phase_mobility") > 0.0;
}
}  // namespace

ModuleSpec phaseChangeModuleSpec() {
    ModuleSpec m;
    m.name = "phase_change";
    m.summary = "solid fraction that melts or sets at a transition temperature, with latent heat (paper eqs. 20, 22, 25)";
    m.cost = {1, 1.5};  // us per particle-step on one CPU thread, ns on an H100
    m.keysOn = KeysOn::WhenGiven;
    m.requires = {"heat"};
    m.materialKeys = {
        forKinds(numberKey("phase_mobility", "m^3/(J s)", 0.0, Range::nonNegative(),
                           "L_AC of the Allen-Cahn equation (20): how fast the phase follows the temperature; 0 = "
                           "this material's phase is held"),
                 kPhaseKinds),
        forKinds(numberKey("transition_temperature", "K", 0.0, Range::positive(),
                           "T_m of the unified free energy (25): the melting (or setting) point; required when "
                           "phase_mobility > 0"),
                 kPhaseKinds),
        forKinds(numberKey("latent_heat", "J/kg", 0.0, Range::nonNegative(),
                           "latent heat of the transition per mass, Z / rho of (22, 25): it both drives the phase "
                           "towards the temperature's and is taken from the temperature; 0 = the phase only diffuses"),
                 kPhaseKinds),
        forKinds(choiceKey("phase_change", "melts", {"melts", "sets"},
                           "`melts`: solid below transition_temperature, liquid above it (butter, ice). `sets`: "
                           "liquid below, solid above (egg white and yolk coagulate): Z_01 < 0 in (25). Both take "
                           "heat from the temperature"),
                 kPhaseKinds),
        forKinds(choiceKey("phase_interpolation", "linear", {"linear", "smooth"},
                           "q of (25): `linear` q = eta, so that a body in one phase starts to change everywhere "
                           "(melting, setting); `smooth` q = eta^2 (3 - 2 eta), whose slope is 0 at pure phases, so "
                           "that change starts at phase interfaces"),
                 kPhaseKinds),
        forKinds(booleanKey("irreversible", false,
                            "the phase moves only towards the one stable above transition_temperature: cooked "
                            "egg does not uncook"),
                 kPhaseKinds),
        forKinds(numberKey("interface_energy", "(J/m)^0.5", 0.01, Range::nonNegative(),
                           "xi of (19, 20); L_AC xi^2 is the diffusivity of the phase, which runs in substeps of at "
                           "most 0.1 h^2 / (L_AC xi^2)"),
                 kPhaseKinds),
    };
    m.sourceKeys = {numberKey("solid_fraction", "", 1.0, Range::closed(0.0, 1.0),
                              "initial solid fraction eta of a phase-changing material's particles: 1 solid, 0 liquid "
                              "(other materials: 1 for solids, 0 for fluids)")};
    m.checkMaterial = [](const std::string& kind, const ParameterValues& v, const std::string& path) {
        if (!changesPhase(kind, v)) return;
        if (!(v.number("transition_temperature") > 0.0))
            throw Error(ErrorKind::InvalidScene, path + ".transition_temperature: required when phase_mobility > 0");
        // The quadratic fit's pairs carry the total stress, which a melt must not.
        if (v.choice("stress_operators") != "sph")
            throw Error(ErrorKind::InvalidScene,
                        path + ".stress_operators: = " + v.choice("stress_operators") +
                            " cannot change phase; allowed with phase_mobility > 0: sph");
    };
    FieldSpec phase{field::phase, FieldType::Float32, 1, "1",
                    "solid fraction eta (paper eq. 20): 1 solid, 0 liquid", FieldExport::Always};
    m.particleFields = {phase};
    m.reads = {field::temperature, field::concentration};
    m.grids = {{"phase_solid", field::phase, "1", true}};
    m.initializeFields = [](const SimulationSetup& s, ParticleStore& p) {
        std::vector<float> eta(s.position.size());
        for (std::size_t i = 0; i < eta.size(); ++i) {
            const uint32_t k = s.material[i];
            if (changesPhase(s.materialKinds[k], s.materialValues[k]))
                eta[i] = float(s.sourceValues[s.sourceOf[i]].number("solid_fraction"));
            else
                eta[i] = s.materialKinds[k] == "fluid" ? 0.0f : 1.0f;
        }
        p.uploadFloats(field::phase, eta);
    };
    m.create = [](const SimulationSetup& s) {
        std::vector<PhaseMaterial> materials;
        for (std::size_t k = 0; k < s.materialValues.size(); ++k) {
            const ParameterValues& v = s.materialValues[k];
            PhaseMaterial pm{};
            pm.volumetricHeatCapacity = float(v.number("heat_capacity") * v.number("density"));
            if (changesPhase(s.materialKinds[k], v)) {
                const double sign = v.choice("phase_change") == "sets" ? -1.0 : 1.0;
                const double xi = v.number("interface_energy");
                pm.evolves = 1;
                pm.interpolation = v.choice("phase_interpolation") == "smooth" ? PhaseInterpolation::Smooth
                                                                             : PhaseInterpolation::Linear;
                pm.transitionTemperature = float(v.number("transition_temperature"));
                pm.latentHeat = float(sign * v.number("latent_heat") * v.number("density"));
                pm.latentOverCapacity = float(sign * v.number("latent_heat") / v.number("heat_capacity"));
                pm.mobility = float(v.number("phase_mobility"));
                pm.gradientEnergy = float(xi * xi);
                pm.irreversible = v.flag("irreversible") ? 1 : 0;
            }
            materials.push_back(pm);
        }
        return std::make_unique<PhaseChangeModule>(s.backend, materials);
    };
    return m;
}

}  // namespace mmsim
