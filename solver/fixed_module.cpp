#include "solver/fixed_module.h"

#include "solver/launch.h"

namespace mmsim {

void FixedModule::addForces(StepContext& ctx) {
    const uint32_t* fixed = ctx.particles.get<uint32_t>(field::fixed);
    Vec3* acceleration = ctx.particles.get<Vec3>(field::acceleration);
    parallelFor(ctx.backend, "fixed_hold", ctx.particles.size(), MM_DEVICE_LAMBDA(int i) {
        if (fixed[i]) acceleration[i] = Vec3{0.0f, 0.0f, 0.0f};
    });
}

}  // namespace mmsim
