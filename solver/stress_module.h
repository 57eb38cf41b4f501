#pragma once
// Elastoplastic solids (kernels/elastoplastic.h, kernels/solid_operators.h): the velocity
// gradient of the quadratic fit, the deviatoric stress per particle integrated with the step,
// and the force of the total stress in the momentum equation. On only in scenes with a solid
// material: a fluid-only scene allocates no stress.
#include <vector>

#include "kernels/elastoplastic.h"
#include "kernels/solid_operators.h"
#include "solver/module.h"

namespace mmsim {

namespace field {
inline const char* const stress = "stress";
}

class StressModule : public Module {
public:
    StressModule(Backend backend, const std::vector<SolidMaterial>& solids, float particleSpacing, float cfl);
    std::string name() const override { return "elastoplastic"; }
    std::vector<FieldSpec> fields() const override;
    /// Before the densities: the fit and the velocity gradient, whose trace the solids'
    /// continuity equation takes.
    void computeKinematics(StepContext& ctx) override;
    /// After the pressures: the stress update, artificial stress.
    void computeState(StepContext& ctx) override;
    void addForces(StepContext& ctx) override;
    float maxTimeStep(const StepContext& ctx) const override;

    /// True when any material of the list carries stress.
    static bool needed(const std::vector<SolidMaterial>& solids);

private:
    DeviceArray<SolidMaterial> solids_;
    bool anyQuadraticFit_;  // rows_ and waveRate_ exist only for the fit
    // Per particle, this step only:
    DeviceArray<SolidOperatorRows> rows_;  // B_i of the fit; sigma_i B_i once the forces begin
    DeviceArray<Mat3> gradient_;
    DeviceArray<SymTensor> artificial_;
    DeviceArray<float> waveRate_;
    float spacing_;
    float cfl_;
};

}  // namespace mmsim
