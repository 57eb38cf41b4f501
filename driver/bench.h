#pragma once
// `mmsim bench`: times solver steps of a scene, through the same start as `mmsim run`; no files.
#include "io/scene.h"
#include "solver/backend.h"

namespace mmsim {

struct BenchResult {
    int particles = 0, boundaryParticles = 0, steps = 0;
    double msPerStep = 0.0, particleStepsPerSecond = 0.0;
};

/// `warmup` untimed steps, then `steps` timed ones; the device is synchronised around the timing.
BenchResult benchScene(const Scene& scene, Backend backend, int steps, int warmup);

}  // namespace mmsim
