#pragma once
// Phase change (kernels/phase_field.h): a solid fraction per particle that melts or sets by the
// Allen-Cahn equation (20) at the material's transition temperature, taking its latent heat
// from the temperature (22). On in scenes that give a phase key; needs heat. The stress
// (solid_stress) and the pressure and viscosity (wcsph) of a half-melted particle are blended
// by this fraction (24, 26).
#include <vector>

#include "kernels/phase_field.h"
#include "solver/module.h"

namespace mmsim {

class PhaseChangeModule : public Module {
public:
    PhaseChangeModule(Backend backend, const std::vector<PhaseMaterial>& materials);
    /// Runs after heat's substep (registration order): conduction first, then the latent exchange.
    void diffuse(StepContext& ctx, float dt) override;
    /// Explicit phase diffusion: dt <= 0.1 h^2 / (L_AC xi^2)_max.
    float maxDiffusionStep(const StepContext& ctx) const override;
    std::size_t scratchBytesPerParticle() const override { return 2 * sizeof(float); }

private:
    DeviceArray<PhaseMaterial> materials_;
    DeviceArray<float> laplacian_;  // lap eta at the step's start, so that every particle reads the old fractions
    DeviceArray<float> scale_;      // s_i of computePhaseScale, once a step
    double scaledAt_ = -1.0;        // the step (its end time) scale_ holds
    float maxDiffusivity_ = 0.0f;   // L_AC xi^2, m^2/s
};

}  // namespace mmsim
