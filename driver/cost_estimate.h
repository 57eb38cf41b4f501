#pragma once
// What a run will cost, said before it starts (`mmsim check`, the first lines of `mmsim run`):
// the steps from the time step the initial state allows, the wall time from what each of the
// scene's modules costs per particle-step on the backend (ModuleSpec::cost). Where a module's
// step can shrink as the run goes (Module::smallestTimeStep), the run's steps lie between the
// initial step's count and the smallest's, and the estimate takes their geometric mean.

#include <string>

#include "solver/simulation.h"

namespace mmsim {

struct CostEstimate {
    double firstTimeStep = 0.0;  // s, what the limits allow in the initial state
    std::string firstBound;      // the limit that sets it ("cfl", "force", ...)
    double smallestTimeStep = 0.0;  // s, the shortest the modules' bounds can come to: <= firstTimeStep
    std::string smallestBound;      // its limit, or firstBound where none is shorter
    double stepsPerFrame = 0.0;     // at the initial step
    double fewestSteps = 0.0;       // over the frames asked for, at the initial step
    double mostSteps = 0.0;         // at the smallest step
    double steps = 0.0;             // the estimate: sqrt(fewestSteps mostSteps)
    double secondsPerStep = 0.0;
    double wallSeconds = 0.0;
    std::string assumption;       // what the numbers take for granted, for the reader
};

/// One frame needing more steps than this is most likely a mistyped value: run warns.
constexpr double kManyStepsPerFrame = 1e5;

/// "40 s", "12 min", "3.5 h".
std::string formatDuration(double seconds);

/// What run and check say when a frame needs more than kManyStepsPerFrame steps.
std::string manyStepsWarning(const CostEstimate& e);

/// The cost of `frames` frames at `fps` on `backend`, from `sim`'s initial state (it must be
/// initialized, on any backend; its state is not changed).
CostEstimate estimateCost(Simulation& sim, Backend backend, double fps, int frames);

}  // namespace mmsim
