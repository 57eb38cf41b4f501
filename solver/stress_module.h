#pragma once
// Elastoplastic solids (kernels/elastoplastic.h): deviatoric stress per particle, integrated
// with the step, and its divergence in the momentum equation. On only in scenes with a solid
// material: a fluid-only scene allocates no stress.
#include <vector>

#include "kernels/elastoplastic.h"
#include "solver/module.h"

namespace mmsim {

namespace field {
inline const char* const stress = "stress";
}

class StressModule : public Module {
public:
    StressModule(Backend backend, const std::vector<SolidMaterial>& solids, float particleSpacing);
    std::string name() const override { return "elastoplastic"; }
    std::vector<FieldSpec> fields() const override;
    /// After the pressures: velocity gradients, the stress update, artificial stress.
    void computeState(StepContext& ctx) override;
    void addForces(StepContext& ctx) override;

    /// True when any material of the list carries stress.
    static bool needed(const std::vector<SolidMaterial>& solids);

private:
    DeviceArray<SolidMaterial> solids_;
    DeviceArray<Mat3> gradient_;          // per particle, this step only
    DeviceArray<SymTensor> artificial_;   // per particle, this step only
    float spacing_;
    float maxArtificialStress_ = 0.0f;
};

}  // namespace mmsim
