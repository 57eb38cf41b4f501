#pragma once
// Heat (kernels/heat.h): a temperature per particle, conducted between particles and to walls
// held at a temperature, integrated after each step. On only in scenes that give a
// heat key (a material's conductivity, a source's or boundary's temperature). Runs in
// substeps where its diffusion limit is shorter than the motion's step.
#include <vector>

#include "kernels/heat.h"
#include "solver/module.h"

namespace mmsim {

namespace field {
inline const char* const temperature = "temperature";
}
namespace boundary_field {
inline const char* const temperature = "temperature";
inline const char* const conductivity = "conductivity";
}  // namespace boundary_field

class HeatModule : public Module {
public:
    HeatModule(Backend backend, const std::vector<HeatMaterial>& materials, float maxDiffusivity);
    /// Conduction over dt (a substep of the step: solver/module.h).
    void diffuse(StepContext& ctx, float dt) override;
    /// Explicit diffusion: dt <= 0.1 h^2 / (k_pair / (rho c))_max, k_pair the largest harmonic mean
    /// of a material's conductivity with any it can touch.
    float maxDiffusionStep(const StepContext& ctx) const override;
    std::size_t scratchBytesPerParticle() const override { return 2 * sizeof(float); }

private:
    DeviceArray<HeatMaterial> materials_;
    DeviceArray<float> rate_;  // dT/dt, kept apart so that every particle reads the old temperatures
    DeviceArray<float> scale_;  // s_i of computeHeatScale, once a step
    double scaledAt_ = -1.0;    // the step (its end time) scale_ holds
    float maxDiffusivity_;     // m^2/s
};

}  // namespace mmsim
