#pragma once
// The weakly compressible SPH core (kernels/wcsph.h): continuity density with delta-SPH, Tait
// pressure, wall pressure, and the momentum equation with gravity, viscosity and particle
// boundaries. Every scene has it, first.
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
    DeviceArray<float> newRate_;  // D rho, kept apart so the diffusion term reads the old densities
    float maxKinematicViscosity_ = 0.0f;
};

}  // namespace mmsim
