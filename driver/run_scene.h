#pragma once
// The frame loop of `mmsim run`: steps the scene's solver to each frame time, writes the frames
// asked for, checkpoints on its cadence and stops cleanly on a signal. The layer between the
// solver and the command line; io/ holds only the formats it writes.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "driver/progress.h"
#include "io/scene.h"
#include "solver/simulation.h"

namespace mmsim {

/// "auto" | "cpu" | "cuda" -> a backend; "cuda" without a GPU is exit 69, "auto" falls back.
Backend resolveBackend(const std::string& requested);

/// The solver of a scene on a backend, initialised (densities and accelerations of the first
/// state): what `mmsim run` and `mmsim bench` both step.
std::unique_ptr<Simulation> startSimulation(const Scene& scene, Backend backend);

struct RunOptions {
    std::string outputDir;
    int firstFrame = 0;   // frames [firstFrame, lastFrame] are written
    int lastFrame = -1;   // -1: the scene's simulation.frames
    Backend backend = Backend::Cpu;
    bool resume = false;  // continue from the newest valid checkpoint in outputDir
    bool force = false;   // write into a folder that holds another scene's (or settings') caches
    const volatile int* stop = nullptr;  // set by a signal: checkpoint and stop after this step
    std::function<void(const FrameProgress&)> onFrame;  // after each frame (driver/progress.h reports it)
};

struct RunResult {
    std::string sceneHash;
    int resumedFrom = -1;  // the checkpoint's frame, or -1
    int lastFrame = -1;    // the last frame on disk from this run
    int framesWritten = 0;
    StepStats stats;       // of the whole simulation, across resumes
    long long steps = 0;   // taken by this run
    std::map<std::string, long long> stepBounds;  // this run's steps by the bound that set them
    double wallSeconds = 0.0, stepSeconds = 0.0;
    int particles = 0, boundaryParticles = 0;
    std::vector<std::string> files;
    // Where output time went: copies and grid sampling on the step thread, compression and
    // writing on the writer thread, and how long the step loop waited for the writer.
    double captureSeconds = 0.0, writeSeconds = 0.0, waitSeconds = 0.0;
    // Conservation: relative change of the total particle mass over the run, the mass of the
    // particles that left the scene's box counted as kept (0 while no module moves mass between
    // particles; emitters and dissolution will). Those particles: stats.removed, stats.removedMass.
    double massRelativeChange = 0.0;
    // The energy of each frame this run wrote: a run that gains energy beyond the work of
    // gravity and the walls shows here.
    struct FrameEnergy {
        int frame;
        double time;
        Energy energy;
    };
    std::vector<FrameEnergy> energies;
};

/// Runs the scene; `result` is filled as it goes, so that a run that throws still reports what
/// it did (the run summary).
void runScene(const Scene& scene, const RunOptions& options, RunResult& result);

}  // namespace mmsim
