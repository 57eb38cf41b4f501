#pragma once
// A physics module owns its part of a scene end to end: the scene keys it reads, the particle
// and boundary fields it allocates (and which of them reach the caches and checkpoints), the
// render grids it can sample, its time-step limit, and what it does at fixed points of the
// step. It is declared once, as a ModuleSpec in its own files, and registered with one line in
// modules/modules.def; readers, writers, `mmsim check` and `mmsim keys` loop over what is
// registered. A scene turns on only the modules its materials, sources and boundaries use.
//
// The step (solver/simulation.cpp), kick-drift-kick:
//   v += dt/2 a;  x += dt v;  sort + neighbour grid;
//   computeKinematics (velocity gradients, which the densities may need)
//   computeState      (densities, pressures, mixture properties, stresses)
//   addForces         (in ForceRole order: the one Writes module sets a, Adds modules add to
//                      it, Constrains modules (held particles) override it last)
//   v += dt/2 a;
//   endStep           (stress updates at the new state)
//   diffuse x n       (heat, then phase: n substeps where their diffusion limit is below dt)
// Modules couple only through named fields of the particle store: a module that needs another's
// result reads the field by name (kernels get null where the scene does not have it).
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"
#include "kernels/walls.h"
#include "solver/parameters.h"
#include "solver/particle_store.h"

namespace mmsim {

struct SimulationSetup;

struct StepContext {
    Backend backend;
    ParticleStore& particles;
    ParticleStore& boundaryParticles;  // the walls' own fields, by name
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    Vec3 gravity;
    double time;  // at the end of the step being taken
    float dt;
};

/// What one particle-step costs, for the estimate `mmsim check` prints (measured on the
/// paper's scenes: BENCHMARKS.md, "Cost before the run").
struct StepCost {
    double cpuThreadMicroseconds = 0.0;  // on one CPU thread (the work splits over threads)
    double gpuNanoseconds = 0.0;         // on an H100
};

class Module {
public:
    struct StepBound {
        float dt = std::numeric_limits<float>::infinity();
        const char* name = "";
    };
    virtual ~Module() = default;
    virtual void computeKinematics(StepContext&) {}
    virtual void computeState(StepContext&) {}
    virtual void addForces(StepContext&) {}
    virtual void endStep(StepContext&) {}
    /// The largest time step this module's physics allows (viscous, elastic-wave), and the name
    /// of that bound, under which a run's summary counts the steps it set.
    virtual StepBound maxTimeStep(const StepContext&) const { return {}; }
    /// A bound dt = numerator / max_i rate[i] over the particles' rates (1/s) of the last force
    /// evaluation. The simulation reduces them with its own limits in one device round trip.
    struct RateBound {
        const float* rate;
        float numerator;
        const char* name;
    };
    virtual std::vector<RateBound> rateBounds(const StepContext&) const { return {}; }
    /// The shortest step maxTimeStep can come to in this scene whatever the motion, where the
    /// physics stiffens as the run goes (artificial stress where a pair in tension closes in):
    /// the other end of the cost estimate (driver/cost_estimate.h). Unbounded by default.
    virtual StepBound smallestTimeStep(const KernelParams&) const { return {}; }
    /// Explicit diffusion (heat, phase) whose stable step is shorter than the motion's runs in
    /// substeps of at most this length after endStep, so that it does not shorten the step.
    virtual float maxDiffusionStep(const StepContext&) const { return std::numeric_limits<float>::infinity(); }
    /// One diffusion substep of length dt (ctx.dt is the whole step's).
    virtual void diffuse(StepContext&, float /*dt*/) {}
    /// Bytes per particle of the arrays the module keeps for itself within a step.
    virtual std::size_t scratchBytesPerParticle() const { return 0; }
    /// What this scene's options add to ModuleSpec::cost, averaged over all particles (the
    /// solids' quadratic fit, on the share of particles that take it).
    virtual StepCost extraCost() const { return {}; }
};

/// The stable step of explicit SPH diffusion at diffusivity D (m^2/s): 0.1 h^2 / D, h = H / 2;
/// unbounded where nothing diffuses.
inline float explicitDiffusionStep(const KernelParams& kernel, float diffusivity) {
    if (!(diffusivity > 0.0f)) return std::numeric_limits<float>::infinity();
    const float h = 0.5f * kernel.H;
    return 0.1f * h * h / diffusivity;
}

/// What a module does to the acceleration in addForces; the solver runs Writes, then Adds,
/// then Constrains, whatever the registration order.
enum class ForceRole { None, Writes, Adds, Constrains };

/// When a module's scene keys are read (and the module considered on).
enum class KeysOn {
    Always,     // every scene (the WCSPH core, held particles)
    ForKinds,   // a material of one of its kinds is in the scene (solids)
    WhenGiven,  // any of its keys is given in a material, source or boundary (heat)
};

/// A render grid a module can sample: the mass-weighted SPH average sum m A W / sum m W of one
/// of its scalar particle fields at each voxel centre.
struct GridSpec {
    std::string name;   // the grid's name in the .vdb (Houdini's and Blender's names)
    std::string field;  // the particle field it averages
    std::string units;
    bool byDefault = false;  // written unless output.grids says otherwise
};

struct ModuleSpec {
    std::string name;
    std::string summary;  // one line: what it simulates, for `mmsim check` and the docs
    KeysOn keysOn = KeysOn::Always;
    std::vector<std::string> kinds;  // material kinds this module brings
    ForceRole forces = ForceRole::None;
    std::vector<ParameterSpec> materialKeys, sourceKeys, boundaryKeys;
    std::vector<FieldSpec> particleFields, boundaryFields;
    /// Fields of other modules it reads where the scene has them (a coupling; null where not).
    std::vector<std::string> reads;
    /// Modules a scene must also have on for this one to run (phase change needs heat); the
    /// scene reader refuses a scene without them, naming their keys.
    std::vector<std::string> requires;
    std::vector<GridSpec> grids;
    /// What one particle-step of this module costs with its default options (Module::extraCost
    /// adds what a scene's options do).
    StepCost cost;
    /// Rules between a material's keys ("dilatancy_angle must not exceed friction_angle");
    /// throws a scene error naming the key under `path`.
    std::function<void(const std::string& kind, const ParameterValues&, const std::string& path)> checkMaterial;
    /// Whether a scene whose keys turned this module on needs it running (default: yes).
    std::function<bool(const SimulationSetup&)> needed;
    std::function<std::unique_ptr<Module>(const SimulationSetup&)> create;
    /// Initial values that neither a key nor a constant gives (they depend on the particle's
    /// material); runs after the declared initial values are in place.
    std::function<void(const SimulationSetup&, ParticleStore&)> initializeFields;
};

}  // namespace mmsim
