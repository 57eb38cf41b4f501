#include "driver/cost_estimate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/module.h"
#include "solver/parameters.h"

namespace mmsim {

namespace {
// A CUDA step launches some forty kernels whatever the particle count: its floor.
constexpr double kGpuStepFloorSeconds = 1.5e-4;
// The modules' costs were measured at the cubic spline's support, H = 2.6 spacings; their pair
// loops cost as the neighbours, (H / dp)^3.
constexpr double kCostSupportSpacings = 2.6;
}  // namespace

CostEstimate estimateCost(Simulation& sim, Backend backend, double fps, int frames) {
    CostEstimate e;
    e.firstTimeStep = sim.chooseTimeStep();
    e.firstBound = sim.lastStepBound();
    e.smallestTimeStep = e.firstTimeStep;
    e.smallestBound = e.firstBound;
    for (const Simulation::ActiveModule& m : sim.modules()) {
        const Module::StepBound b = m.module->smallestTimeStep(sim.kernel());
        if (b.dt < e.smallestTimeStep) e.smallestTimeStep = b.dt, e.smallestBound = b.name;
    }
    e.stepsPerFrame = 1.0 / (fps * e.firstTimeStep);
    e.fewestSteps = e.stepsPerFrame * frames;
    e.mostSteps = frames / (fps * e.smallestTimeStep);
    e.steps = std::sqrt(e.fewestSteps * e.mostSteps);
    double perParticle = 0.0;  // s per particle-step
    const bool gpu = backend == Backend::Cuda;
    for (const Simulation::ActiveModule& m : sim.modules()) {
        const StepCost extra = m.module->extraCost();
        perParticle += gpu ? 1e-9 * (m.spec->cost.gpuNanoseconds + extra.gpuNanoseconds)
                           : 1e-6 * (m.spec->cost.cpuThreadMicroseconds + extra.cpuThreadMicroseconds);
    }
    perParticle *= std::pow(sim.kernel().H / (kCostSupportSpacings * sim.particleSpacing()), 3.0);
    const double n = double(sim.particles().size());
    e.secondsPerStep = gpu ? std::max(kGpuStepFloorSeconds, perParticle * n) : perParticle * n / cpuThreadCount();
    e.wallSeconds = e.secondsPerStep * e.steps;
    e.assumption = std::string(e.mostSteps > e.fewestSteps
                                   ? "the steps at the geometric mean of the initial time step and the smallest the " +
                                         e.smallestBound + " bound can come to; "
                                   : "the initial time step holds for the whole run (faster motion shortens it); ") +
                   (gpu ? "an H100's cost per particle-step" : "this CPU's threads at the cost per thread of an AMD EPYC core") +
                   "; frame output not counted";
    return e;
}

std::string formatDuration(double seconds) {
    char text[32];
    if (seconds < 120) std::snprintf(text, sizeof text, "%.0f s", seconds);
    else if (seconds < 7200) std::snprintf(text, sizeof text, "%.0f min", seconds / 60);
    else std::snprintf(text, sizeof text, "%.1f h", seconds / 3600);
    return text;
}

std::string manyStepsWarning(const CostEstimate& e) {
    return "one frame needs " + std::to_string(std::lround(e.stepsPerFrame)) + " steps (a time step of " +
           formatNumber(e.firstTimeStep) + " s at the start, set by the " + e.firstBound +
           " bound): a value that shortens the step is likely mistyped (simulation.gravity, "
           "a speed of sound or stiffness, a velocity, particle_spacing)";
}

}  // namespace mmsim
