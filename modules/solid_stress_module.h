#pragma once
// Solid stress (kernels/elastoplastic.h, kernels/solid_operators.h): elastic, plastic and
// granular materials. The velocity gradient of each solid particle (written to the store as
// solid_velocity_gradient, whose trace the WCSPH continuity takes), the deviatoric stress
// integrated with the step, and the force of the total stress in the momentum equation. On
// only in scenes with a solid material: a liquid-only scene allocates no stress.
#include <vector>

#include "kernels/elastoplastic.h"
#include "kernels/solid_operators.h"
#include "solver/module.h"

namespace mmsim {

namespace field {
inline const char* const stress = "stress";
// The hourglass stiffness's rest state X (addHourglassControl).
inline const char* const referencePosition = "reference_position";
}

class SolidStressModule : public Module {
public:
    /// `particleMaterials`: each particle's material, so that a material no particle has sets
    /// no bound.
    SolidStressModule(Backend backend, const std::vector<SolidMaterial>& solids,
                      const std::vector<uint32_t>& particleMaterials, float particleSpacing, float cfl);
    /// Before the densities: the fit and the velocity gradient, whose trace the solids'
    /// continuity equation takes.
    void computeKinematics(StepContext& ctx) override;
    /// After the pressures: the stress update, artificial stress.
    void computeState(StepContext& ctx) override;
    void addForces(StepContext& ctx) override;
    std::vector<RateBound> rateBounds(const StepContext& ctx) const override;
    /// The artificial stress's bound with a pair closed to one point.
    StepBound smallestTimeStep(const KernelParams& kernel) const override;
    std::size_t scratchBytesPerParticle() const override;
    /// The quadratic fit and its hourglass passes, on the share of particles that take them.
    StepCost extraCost() const override;

private:
    DeviceArray<SolidMaterial> solids_;
    std::vector<SolidMaterial> presentSolids_;  // those some particle has, for smallestTimeStep
    double fitShare_ = 0.0;  // of all particles, those whose material takes the quadratic fit
    bool anyQuadraticFit_;  // rows_ and waveRate_ exist only for the fit
    bool anyArtificialStress_;  // artificialRate_ exists only with it
    bool anyHourglassControl_;  // hourglassStress_ exists only with it (damping or stiffness)
    bool anyHourglassStiffness_;  // reference_position and restGradient_ exist only with it
    // Per particle, this step only:
    DeviceArray<SolidOperatorRows> rows_;  // B_i of the fit; sigma_i B_i once the forces begin
    DeviceArray<SymTensor> artificial_;
    DeviceArray<float> waveRate_;
    DeviceArray<float> artificialRate_;  // artificialStressRate (1/s)
    DeviceArray<Mat3> hourglassStress_;  // the hourglass damping's stress (addHourglassControl)
    DeviceArray<Mat3> restGradient_;     // F from the rest state (computeRestGradient)
    float spacing_;
    float cfl_;
};

}  // namespace mmsim
