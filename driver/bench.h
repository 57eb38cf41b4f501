#pragma once
// `mmsim bench`: times solver steps of a scene, through the same start as `mmsim run`; no files.
#include <string>
#include <utility>
#include <vector>

#include "io/scene.h"
#include "solver/backend.h"

namespace mmsim {

struct BenchResult {
    int particles = 0, boundaryParticles = 0, steps = 0;
    double msPerStep = 0.0, particleStepsPerSecond = 0.0;
    /// With pass timing: each pass's ms/step, in launch order, from a second, synchronised
    /// round of the same number of steps (msPerStep stays the untimed round's).
    std::vector<std::pair<std::string, double>> passMsPerStep;
};

/// `warmup` untimed steps, then `steps` timed ones; the device is synchronised around the timing.
/// `passes`: then `steps` more with every launch timed (solver/pass_timing.h).
BenchResult benchScene(const Scene& scene, Backend backend, int steps, int warmup, bool passes = false);

}  // namespace mmsim
