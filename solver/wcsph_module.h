#pragma once
// The weakly compressible SPH core (kernels/wcsph.h): summation density, Tait pressure and the
// momentum equation with gravity, viscosity and particle boundaries. Every scene has it, first.
#include <vector>

#include "solver/module.h"

namespace mmsim {

class WcsphModule : public Module {
public:
    WcsphModule(Backend backend, const std::vector<FluidMaterial>& materials);
    std::string name() const override { return "wcsph"; }
    void computeState(StepContext& ctx) override;
    void addForces(StepContext& ctx) override;
    /// Viscous limit 0.125 h^2 / nu (Monaghan 1992); the CFL and force limits are the solver's.
    float maxTimeStep(const StepContext& ctx) const override;

private:
    DeviceArray<FluidMaterial> materials_;
    float maxKinematicViscosity_ = 0.0f;
};

}  // namespace mmsim
