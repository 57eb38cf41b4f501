#pragma once
// The step loop: kick-drift-kick leapfrog, the neighbour sort, the modules in order, the
// adaptive time step, and advancing to exact frame times. Knows nothing of JSON or files: it is
// built from a SimulationSetup (io/scene_setup.cpp makes one from a scene).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kernels/elastoplastic.h"
#include "kernels/wcsph.h"
#include "solver/energy.h"
#include "solver/module.h"
#include "solver/neighbour_grid.h"

namespace mmsim {

/// Limits of the adaptive time step (model.md section 1).
struct TimeStepLimits {
    float cfl = 0.4f;          // dt <= cfl * h / (c_max + |u|_max)
    float forceFactor = 0.25f; // dt <= forceFactor * sqrt(h / |a|_max)
    float dtMax = 1e-3f;       // s
    float dtMin = 1e-9f;       // s; a step below this is a numerical failure
};

/// Everything the solver needs, in SI units, already sampled into particles.
struct SimulationSetup {
    Backend backend = Backend::Cpu;
    float particleSpacing = 0.0f;
    float supportRadius = 0.0f;  // H
    KernelShape kernelShape = KernelShape::CubicSpline;
    Vec3 gravity{0.0f, -9.81f, 0.0f};
    Vec3 domainLower{}, domainUpper{};
    // The box the scene happens in: a particle outside it at the end of a frame is removed
    // (it fell off the scene and would fall on, shortening every step). Off when not set.
    bool hasKeepBox = false;
    Vec3 keepLower{}, keepUpper{};
    TimeStepLimits timeStep;
    std::vector<WcsphMaterial> materials;  // every material's equation of state and viscosities
    std::vector<SolidMaterial> solids;     // one per material; SolidModel::None for liquids
    float maxSignalSpeed = 0.0f;           // fastest wave (sound in liquids, P wave in solids), m/s

    // The modules the scene's keys turned on, in registration order (those whose `needed`
    // says no are not run), and the values each scene object resolved to.
    std::vector<const ModuleSpec*> modules;
    std::vector<std::string> materialKinds, materialNames;
    std::vector<ParameterValues> materialValues, sourceValues, boundaryValues;

    // Simulated particles.
    std::vector<Vec3> position, velocity;
    std::vector<float> mass, density;
    std::vector<uint32_t> material;
    std::vector<uint32_t> sourceOf;  // index of the source each particle came from

    // Static boundary particles.
    std::vector<Vec3> boundaryPosition;
    std::vector<float> boundaryVolume;
    std::vector<uint32_t> boundaryOf;  // index of the boundary each boundary particle belongs to
};

struct StepStats {
    long long steps = 0;
    double dtMin = 0.0, dtMax = 0.0, dtSum = 0.0;
    double maxCompression = 0.0;  // the largest rho / rho0 - 1 any particle reached
    long long removed = 0;        // particles that left the keep box, and their mass (kg)
    double removedMass = 0.0;
};

/// Everything a run needs to continue exactly where it was: every field of both particle
/// stores as raw words, in their current (sorted) order, the time and the step statistics.
/// Scratch arrays of the modules are rebuilt each step and are not part of it.
struct SimulationState {
    double time = 0.0;
    StepStats stats;
    int particleCount = 0, boundaryCount = 0;
    std::map<std::string, std::vector<uint32_t>> particles, boundary;
};

class Simulation {
public:
    /// The largest compression rho / rho0 - 1 a particle may reach before the run stops as exploded.
    static constexpr float kMaxCompression = 0.5f;

    explicit Simulation(const SimulationSetup& setup);

    /// Densities and accelerations of the initial state (the first half kick needs a).
    void initialize();
    /// The step the limits allow now.
    float chooseTimeStep();
    void step(float dt);
    /// Steps until time() == t exactly; the last steps are shortened to land on t. With `stop`,
    /// returns false after the first step that ends with *stop set (a signal), true at t.
    /// At t, the particles outside the keep box are removed (StepStats::removed).
    bool advanceTo(double t, const volatile int* stop = nullptr);

    SimulationState saveState() const;
    /// Replaces the state; throws SolverFailure if its fields are not this setup's.
    void restoreState(const SimulationState& state);

    double time() const { return time_; }
    const StepStats& stats() const { return stats_; }
    /// How many of advanceTo's steps each bound of chooseTimeStep set ("cfl", "force", "dt_max",
    /// a module's "viscosity", ...) since construction, and the bound the last call took.
    const std::map<std::string, long long>& stepBounds() const { return stepBounds_; }
    const char* lastStepBound() const { return lastStepBound_; }
    /// The particles' kinetic, gravitational and elastic energy now (a host copy: per frame).
    Energy energy() const { return measureEnergy(particles_, gravity_, shearModulus_); }
    ParticleStore& particles() { return particles_; }
    const ParticleStore& particles() const { return particles_; }
    const ParticleStore& boundaryParticles() const { return boundary_; }
    Backend backend() const { return backend_; }
    const KernelParams& kernel() const { return kernel_; }
    float particleSpacing() const { return particleSpacing_; }

    struct ActiveModule {
        const ModuleSpec* spec;
        std::unique_ptr<Module> module;
        std::vector<FieldSpec> particleFields;  // the spec's, with this scene's component counts
    };
    /// The modules a setup runs, in registration order.
    static std::vector<ActiveModule> makeModules(const SimulationSetup& setup);
    const std::vector<ActiveModule>& modules() const { return modules_; }
    /// Bytes per particle a module adds: its particle fields and its scratch arrays.
    static std::size_t bytesPerParticle(const ActiveModule& m);
    /// Device memory a run of this setup takes: particle fields, boundary, grids, scratch.
    static std::size_t estimateBytes(const SimulationSetup& setup);

private:
    StepContext context(float dt);
    void removeParticlesOutside();
    /// "velocity 3.2e4 at particle id 17 (material 0) at (x, y, z) m, ..." for the particle
    /// with the largest of `norms` (non-finite first): what a failure report names.
    std::string describeWorst(const char* quantity, const DeviceArray<float>& norms) const;
    /// The modules' kinematics, state and force phases at the new positions.
    void computeRatesAndForces(StepContext& ctx);
    /// Fills every field a module declared with its initial value or its source's key.
    void initializeModuleFields(const SimulationSetup& setup);

    Backend backend_;
    KernelParams kernel_;
    Vec3 gravity_;
    TimeStepLimits limits_;
    float maxSignalSpeed_ = 0.0f;
    float particleSpacing_ = 0.0f;  // also the walls' lattice spacing (keepOutOfWalls)
    bool hasKeepBox_ = false;
    Vec3 keepLower_{}, keepUpper_{};
    ParticleStore particles_, boundary_;
    NeighbourGrid grid_, boundaryGrid_;
    std::vector<ActiveModule> modules_;
    std::map<std::string, long long> stepBounds_;
    const char* lastStepBound_ = "";
    std::vector<Module*> forceOrder_;  // by ForceRole: Writes, Adds, Constrains
    DeviceArray<float> restDensity_;                   // per material, kg/m^3
    std::vector<float> shearModulus_;                  // per material, Pa; 0 for liquids
    DeviceArray<float> speed_, accel_, compression_;  // per-step reduction inputs
    DeviceArray<uint8_t> nearWall_;                    // per cell: a wall's lattice cell overlaps it
    double time_ = 0.0;
    StepStats stats_;
};

}  // namespace mmsim
