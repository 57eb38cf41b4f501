#include "modules/fixed_module.h"

#include <algorithm>

#include "solver/launch.h"
#include "solver/simulation.h"

namespace mmsim {

void FixedModule::addForces(StepContext& ctx) {
    const uint32_t* fixed = ctx.particles.get<uint32_t>(field::fixed);
    Vec3* acceleration = ctx.particles.get<Vec3>(field::acceleration);
    parallelFor(ctx.backend, "fixed_hold", ctx.particles.size(), MM_DEVICE_LAMBDA(int i) {
        if (fixed[i]) acceleration[i] = Vec3{0.0f, 0.0f, 0.0f};
    });
}

ModuleSpec fixedModuleSpec() {
    ModuleSpec m;
    m.name = "fixed";
    m.summary = "particles held still (clamps and supports that carry a body's stress)";
    m.keysOn = KeysOn::Always;
    m.forces = ForceRole::Constrains;
    m.sourceKeys = {booleanKey("fixed", false,
                               "particles held still: clamps and supports that carry a solid's stress (boundaries "
                               "carry only pressure)")};
    FieldSpec fixed{field::fixed, FieldType::UInt32, 1, "1", "1 for particles held still"};
    fixed.initialKey = "fixed";
    m.particleFields = {fixed};
    m.needed = [](const SimulationSetup& s) {
        return std::any_of(s.sourceValues.begin(), s.sourceValues.end(),
                           [](const ParameterValues& v) { return v.flag("fixed"); });
    };
    m.create = [](const SimulationSetup&) { return std::make_unique<FixedModule>(); };
    return m;
}

}  // namespace mmsim
