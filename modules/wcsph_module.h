#pragma once
// The weakly compressible SPH core (kernels/wcsph.h): continuity density with delta-SPH, Tait
// pressure, wall pressure, and the momentum equation with gravity, viscosity and particle
// boundaries. Every scene has it; it writes the acceleration that the other modules add to.
#include <vector>

#include "kernels/wcsph.h"
#include "solver/module.h"

namespace mmsim {

class WcsphModule : public Module {
public:
    WcsphModule(Backend backend, const std::vector<WcsphMaterial>& materials);
    void computeState(StepContext& ctx) override;
    void addForces(StepContext& ctx) override;
    /// Viscous limit 0.125 h^2 / nu (Monaghan 1992); the CFL and force limits are the solver's.
    StepBound maxTimeStep(const StepContext& ctx) const override;
    std::size_t scratchBytesPerParticle() const override { return sizeof(float); }

private:
    DeviceArray<WcsphMaterial> materials_;
    DeviceArray<float> newRate_;  // D rho, kept apart so the diffusion term reads the old densities
    float maxKinematicViscosity_ = 0.0f;
};

}  // namespace mmsim
