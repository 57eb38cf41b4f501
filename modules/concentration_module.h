#pragma once
// Concentrations (kernels/cahn_hilliard.h): the volume fractions of the scene's materials in
// every particle, exchanged between particles by the Cahn-Hilliard equations (18, 19) and
// kept on the simplex by the post-correction of (21). On in scenes that give a concentration
// key; each particle starts pure in its own material unless its source gives its concentrations.
// Runs in the diffusion substeps.
#include <vector>

#include "kernels/cahn_hilliard.h"
#include "solver/module.h"

namespace mmsim {

/// Whether a scene's particles carry concentrations: a material that exchanges them, or a source
/// that starts as a mixture.
bool carriesConcentrations(const SimulationSetup& s);

class ConcentrationModule : public Module {
public:
    /// `hottest`, `coldest`: the temperatures the scene can reach, for the step limit (K).
    ConcentrationModule(Backend backend, const std::vector<ConcentrationMaterial>& materials,
                        const std::vector<float>& restDensity, float hottest, float coldest);
    void diffuse(StepContext& ctx, float dt) override;
    /// dt <= 0.1 h^2 / (D + L (chi / 2 + 10 xi^2 / h^2))_max: the explicit limit of the
    /// second- and fourth-order parts (L c (1 - c) <= L / 4 for the mobility matrix); chi
    /// stands for the largest of the mixing energies and the phase part's contrast.
    float maxDiffusionStep(const StepContext& ctx) const override;
    std::size_t scratchBytesPerParticle() const override { return sizeof(float) * (2 * std::size_t(count_) + 1); }

private:
    DeviceArray<ConcentrationMaterial> materials_;
    DeviceArray<float> restDensity_;  // rho0 of each material, for the mixtures' (23)
    DeviceArray<float> potential_, rate_;  // M per particle, rebuilt every substep
    DeviceArray<float> scale_;             // s_i of computeConcentrationScale, once a step
    double scaledAt_ = -1.0;               // the step (its end time) scale_ holds
    int count_;
    float maxMobility_, maxDiffusivity_, maxMixingEnergy_, maxGradientEnergy_;
};

}  // namespace mmsim
