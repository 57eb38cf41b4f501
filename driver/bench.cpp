#include "driver/bench.h"

#include <chrono>

#include "driver/run_scene.h"
#include "solver/pass_timing.h"

namespace mmsim {

BenchResult benchScene(const Scene& scene, Backend backend, int steps, int warmup, bool passes) {
    const std::unique_ptr<Simulation> sim = startSimulation(scene, backend);
    for (int i = 0; i < warmup; ++i) sim->step(sim->chooseTimeStep());
    synchronize(backend);
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) sim->step(sim->chooseTimeStep());
    synchronize(backend);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    BenchResult r;
    r.particles = sim->particles().size();
    r.boundaryParticles = sim->boundaryParticles().size();
    r.steps = steps;
    r.msPerStep = 1e3 * seconds / steps;
    r.particleStepsPerSecond = double(r.particles) * steps / seconds;
    if (passes) {
        setPassTiming(true);
        for (int i = 0; i < steps; ++i) sim->step(sim->chooseTimeStep());
        for (const auto& [name, s] : passTimes()) r.passMsPerStep.emplace_back(name, 1e3 * s / steps);
        setPassTiming(false);
    }
    return r;
}

}  // namespace mmsim
