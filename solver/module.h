#pragma once
// A physics module: the fields it needs and what it does at fixed points of the step. A scene
// turns on only the modules it uses, so a scene without (say) heat has no temperature array
// and runs no heat kernel. A new module is a new pair of files plus one line where the scene
// builder decides which modules a scene needs.
//
// The step (solver/simulation.cpp), kick-drift-kick:
//   v += dt/2 a;  x += dt v;  sort + neighbour grid;
//   computeKinematics (velocity gradients, which the densities may need)
//   computeState   (densities, pressures, mixture properties, stresses)
//   addForces      (the first module, WCSPH, writes a; the others add to it)
//   v += dt/2 a;
//   endStep        (stress, phase and heat updates at the new state)
#include <limits>
#include <string>
#include <vector>

#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"
#include "kernels/wcsph.h"
#include "solver/particle_store.h"

namespace mmsim {

struct StepContext {
    Backend backend;
    ParticleStore& particles;
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    Vec3 gravity;
    double time;  // at the end of the step being taken
    float dt;
    /// Set by the stress module in computeKinematics: (grad u)_i of solid particles, whose
    /// continuity equation takes its trace (kernels/solid_operators.h); null without solids.
    const Mat3* solidVelocityGradient = nullptr;
};

class Module {
public:
    virtual ~Module() = default;
    virtual std::string name() const = 0;
    virtual std::vector<FieldSpec> fields() const { return {}; }
    virtual void computeKinematics(StepContext&) {}
    virtual void computeState(StepContext&) {}
    virtual void addForces(StepContext&) {}
    virtual void endStep(StepContext&) {}
    /// The largest time step this module's physics allows (viscous, elastic-wave, diffusion).
    virtual float maxTimeStep(const StepContext&) const { return std::numeric_limits<float>::infinity(); }
};

}  // namespace mmsim
