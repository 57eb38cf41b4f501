#include "io/run_scene.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "io/particle_frame.h"
#include "io/scene_setup.h"
#include "solver/errors.h"

namespace mmsim {

Backend resolveBackend(const std::string& requested) {
    if (requested == "cpu") return Backend::Cpu;
    const bool gpu = cudaAvailable();
    if (requested == "cuda" && !gpu)
        throw Error(ExitCode::CudaUnavailable, "--backend cuda: no usable CUDA device (" + deviceName(Backend::Cuda) + ")");
    return gpu ? Backend::Cuda : Backend::Cpu;
}

std::vector<std::string> cachedFieldNames() {
    return {field::position, field::velocity, field::density, field::pressure, field::mass, field::id, field::material};
}

RunResult runScene(const Scene& scene, const RunOptions& options) {
    namespace fs = std::filesystem;
    const int lastFrame = options.lastFrame < 0 ? scene.simulation.frames : options.lastFrame;
    if (options.firstFrame > lastFrame || lastFrame > scene.simulation.frames)
        throw Error(ExitCode::Usage, "--frames " + std::to_string(options.firstFrame) + "-" + std::to_string(lastFrame) +
                                         ": must lie within 0-" + std::to_string(scene.simulation.frames) +
                                         " (simulation.frames)");
    std::error_code ec;
    fs::create_directories(options.outputDir, ec);
    if (ec || !fs::is_directory(options.outputDir))
        throw Error(ExitCode::CannotCreateOutput, options.outputDir + ": cannot create the output folder: " + ec.message());

    const auto start = std::chrono::steady_clock::now();
    Simulation sim(buildSetup(scene, options.backend));
    spdlog::info("scene '{}': {} particles, {} boundary particles, backend {} ({})", scene.name, sim.particles().size(),
                 sim.boundaryParticles().size(), backendName(options.backend), deviceName(options.backend));
    sim.initialize();

    std::vector<std::string> materialNames;
    for (const MaterialConfig& m : scene.materials) materialNames.push_back(m.name);
    const std::string sceneJson = scene.resolved.dump();

    RunResult result;
    result.particles = sim.particles().size();
    auto writeFrame = [&](int frame) {
        if (!scene.output.particles || frame < options.firstFrame) return;
        ParticleFrame f = captureFrame(sim.particles(), cachedFieldNames());
        f.sceneName = scene.name;
        f.frame = frame;
        f.time = sim.time();
        f.materialNames = materialNames;
        f.sceneJson = sceneJson;
        const std::string path = framePath(options.outputDir, scene.name, frame, ".h5");
        writeParticleFrameHdf5(path, f);
        result.files.push_back(path);
        ++result.framesWritten;
    };

    if (scene.output.boundary && sim.boundaryParticles().size() > 0) {
        // Boundaries are static: one file, beside the frames.
        ParticleFrame b = captureFrame(sim.boundaryParticles(), {field::position, "volume"});
        b.sceneName = scene.name;
        b.sceneJson = sceneJson;
        const std::string path = (fs::path(options.outputDir) / (scene.name + ".boundary.h5")).string();
        writeParticleFrameHdf5(path, b);
        result.files.push_back(path);
    }
    writeFrame(0);
    long long stepsBefore = 0;
    for (int frame = 1; frame <= lastFrame; ++frame) {
        const auto frameStart = std::chrono::steady_clock::now();
        sim.advanceTo(double(frame) / scene.simulation.fps);
        synchronize(options.backend);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - frameStart).count();
        const long long steps = sim.stats().steps - stepsBefore;
        stepsBefore = sim.stats().steps;
        writeFrame(frame);
        spdlog::info("frame {}/{}  t = {:.4f} s  {} steps  {:.3f} ms/step", frame, lastFrame, sim.time(), steps,
                     steps > 0 ? ms / double(steps) : 0.0);
    }
    result.steps = sim.stats().steps;
    result.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace mmsim
