#pragma once
// The step loop: kick-drift-kick leapfrog, the neighbour sort, the modules in order, the
// adaptive time step, and advancing to exact frame times. Knows nothing of JSON or files: it is
// built from a SimulationSetup (io/scene_setup.cpp makes one from a scene).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "kernels/elastoplastic.h"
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
    Vec3 gravity{0.0f, -9.81f, 0.0f};
    Vec3 domainLower{}, domainUpper{};
    TimeStepLimits timeStep;
    std::vector<FluidMaterial> materials;
    std::vector<SolidMaterial> solids;  // one per material; model 0 for fluids
    float maxSignalSpeed = 0.0f;        // fastest wave (sound in fluids, P wave in solids), m/s

    // Simulated particles.
    std::vector<Vec3> position, velocity;
    std::vector<float> mass, density;
    std::vector<uint32_t> material;

    std::vector<SymTensor> stress;  // initial deviatoric stress; empty = zero
    std::vector<uint32_t> fixed;    // 1 for particles held still; empty = none

    // Static boundary particles.
    std::vector<Vec3> boundaryPosition;
    std::vector<float> boundaryVolume, boundaryViscosity, boundaryFriction;
};

struct StepStats {
    long long steps = 0;
    double dtMin = 0.0, dtMax = 0.0, dtSum = 0.0;
    double maxCompression = 0.0;  // the largest rho / rho0 - 1 any particle reached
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
    bool advanceTo(double t, const volatile int* stop = nullptr);

    SimulationState saveState() const;
    /// Replaces the state; throws SolverFailure if its fields are not this setup's.
    void restoreState(const SimulationState& state);

    double time() const { return time_; }
    const StepStats& stats() const { return stats_; }
    ParticleStore& particles() { return particles_; }
    const ParticleStore& particles() const { return particles_; }
    const ParticleStore& boundaryParticles() const { return boundary_; }
    Backend backend() const { return backend_; }
    const KernelParams& kernel() const { return kernel_; }

    /// The modules a setup turns on, in step order.
    static std::vector<std::unique_ptr<Module>> makeModules(const SimulationSetup& setup);
    /// Device memory a run of this setup takes: particle fields, boundary, grids, scratch.
    static std::size_t estimateBytes(const SimulationSetup& setup);

private:
    StepContext context(float dt);
    /// "velocity 3.2e4 at particle id 17 (material 0) at (x, y, z) m, ..." for the particle
    /// with the largest of `norms` (non-finite first): what a failure report names.
    std::string describeWorst(const char* quantity, const DeviceArray<float>& norms) const;
    void computeForces(StepContext& ctx);

    Backend backend_;
    KernelParams kernel_;
    Vec3 gravity_;
    TimeStepLimits limits_;
    float maxSignalSpeed_ = 0.0f;
    ParticleStore particles_, boundary_;
    NeighbourGrid grid_, boundaryGrid_;
    std::vector<std::unique_ptr<Module>> modules_;
    DeviceArray<float> restDensity_;                   // per material, kg/m^3
    DeviceArray<float> speed_, accel_, compression_;  // per-step reduction inputs
    double time_ = 0.0;
    StepStats stats_;
};

}  // namespace mmsim
