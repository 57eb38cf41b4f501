#include "driver/run_scene.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "io/checkpoint.h"
#include "io/frame_writer.h"
#include "driver/cost_estimate.h"
#include "driver/output_folder.h"
#include "io/particle_frame.h"
#include "io/scene_setup.h"
#include "io/vdb_cache.h"
#include "io/xdmf.h"
#include "modules/registry.h"
#include "solver/errors.h"
#include "solver/field_sampler.h"

namespace mmsim {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

VdbOptions vdbOptions(const Scene& scene) {
    VdbOptions o;
    o.voxelSize = scene.output.voxelSize;
    o.halfFloat = scene.output.halfFloat;
    o.zUp = scene.output.upAxis == "z";
    o.density = false;
    for (const std::string& g : scene.output.grids) {
        if (g == "density") o.density = true;
        if (g == "vel") o.velocity = true;
        if (g == "concentration")
            for (const MaterialConfig& m : scene.materials) o.concentration.push_back(m.name);
        for (const std::string& name : scene.modules)
            for (const GridSpec& spec : moduleSpec(name).grids)
                if (spec.name == g) o.averaged.push_back({spec.name, spec.field, spec.units});
    }
    return o;
}

/// The XDMF entries of frames already in the folder (an earlier run of the same scene, or
/// frames outside this run's --frames range), so that the index names every frame on disk.
std::map<int, XdmfFrame> existingFrames(const std::string& dir, const std::string& name) {
    namespace fs = std::filesystem;
    std::map<int, XdmfFrame> frames;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
        const std::string file = e.path().filename().string();
        if (frameNumberOf(file, name, ".h5") < 0) continue;
        try {
            const ParticleFrame f = readParticleFrameHdf5(e.path().string(), /*withData=*/false);
            XdmfFrame x{file, f.frame, f.time, f.count, {}};
            for (const FrameField& field : f.fields) x.fields.push_back(field.spec);
            frames[f.frame] = x;
        } catch (const Error&) {
            spdlog::warn("{}: not a readable frame; left out of the XDMF index", e.path().string());
        }
    }
    return frames;
}

/// Restores the newest checkpoint at or before frame `atOrBefore` that reads back whole and
/// belongs to this scene and build; the others are refused with the reason. Returns its
/// frame, or -1 (start from frame 0).
int resumeFromCheckpoint(Simulation& sim, const std::string& dir, const std::string& name, const std::string& hash,
                         int atOrBefore) {
    for (const std::string& path : listCheckpoints(dir, name)) {
        try {
            const Checkpoint c = readCheckpoint(path);
            if (c.frame > atOrBefore) continue;  // --frames A-B: start at or before A
            if (c.sceneHash != hash) {
                spdlog::warn("{}: refused: written for other scene settings (scene hash {}, this run {})", path,
                             c.sceneHash, hash);
                continue;
            }
            if (c.version != MMSIM_VERSION) {
                spdlog::warn("{}: refused: written by mmsim {}, this is {}", path, c.version, MMSIM_VERSION);
                continue;
            }
            sim.restoreState(c.state);
            spdlog::info("resuming from {} (frame {}, t = {:.6f} s, step {})", path, c.frame, c.state.time,
                         c.state.stats.steps);
            return c.frame;
        } catch (const Error& e) {
            spdlog::warn("{}; trying an older checkpoint", e.what());
        }
    }
    spdlog::warn("{}: no valid checkpoint of scene '{}'; starting from frame 0", dir, name);
    return -1;
}

}  // namespace

Backend resolveBackend(const std::string& requested) {
    if (requested == "cpu") return Backend::Cpu;
    const bool gpu = cudaAvailable();
    if (requested == "cuda" && !gpu)
        throw Error(ErrorKind::CudaUnavailable, "--backend cuda: no usable CUDA device (" + deviceName(Backend::Cuda) + ")");
    return gpu ? Backend::Cuda : Backend::Cpu;
}

std::unique_ptr<Simulation> startSimulation(const Scene& scene, Backend backend) {
    auto sim = std::make_unique<Simulation>(buildSetup(scene, backend));
    spdlog::info("scene '{}': {} particles, {} boundary particles, backend {} ({})", scene.name, sim->particles().size(),
                 sim->boundaryParticles().size(), backendName(backend), deviceName(backend));
    sim->initialize();
    return sim;
}

void runScene(const Scene& scene, const RunOptions& options, RunResult& result) {
    namespace fs = std::filesystem;
    const int lastFrame = options.lastFrame < 0 ? scene.simulation.frames : options.lastFrame;
    if (options.firstFrame > lastFrame || lastFrame > scene.simulation.frames)
        throw Error(ErrorKind::Usage, "--frames " + std::to_string(options.firstFrame) + "-" + std::to_string(lastFrame) +
                                         ": must lie within 0-" + std::to_string(scene.simulation.frames) +
                                         " (simulation.frames)");
    std::error_code ec;
    fs::create_directories(options.outputDir, ec);
    if (ec || !fs::is_directory(options.outputDir))
        throw Error(ErrorKind::CannotCreateOutput, options.outputDir + ": cannot create the output folder: " + ec.message());

    const auto start = std::chrono::steady_clock::now();
    // run.json records the wall time however the run ends: its last frame, a signal or a failure.
    struct WallClock {
        RunResult& result;
        std::chrono::steady_clock::time_point start;
        ~WallClock() { result.wallSeconds = secondsSince(start); }
    } wallClock{result, start};
    const std::string sceneJson = scene.resolved.dump();
    result.sceneHash = sceneHash(sceneJson);
    const OutputLock lock(options.outputDir);
    removeStaleTemporaries(options.outputDir);
    checkOwnership(options.outputDir, scene.name, result.sceneHash, options.force);
    const std::unique_ptr<Simulation> simulation = startSimulation(scene, options.backend);
    Simulation& sim = *simulation;
    if (options.resume)
        result.resumedFrom = resumeFromCheckpoint(sim, options.outputDir, scene.name, result.sceneHash,
                                                  options.firstFrame > 0 ? options.firstFrame : lastFrame);
    // Said before the first step, so that a mistyped value that makes a frame take a million
    // steps shows at once, not after hours.
    const CostEstimate cost =
        estimateCost(sim, options.backend, scene.simulation.fps, lastFrame - std::max(result.resumedFrom, 0));
    spdlog::info("estimate: {} steps, about {} on this backend (time step {} s at the start, set by the {} bound: {} "
                 "steps a frame)",
                 std::lround(cost.steps), formatDuration(cost.wallSeconds), formatNumber(cost.firstTimeStep),
                 cost.firstBound, std::lround(cost.stepsPerFrame));
    if (cost.mostSteps > cost.fewestSteps)
        spdlog::info("estimate: between {} steps at the initial time step and {} at the smallest the {} bound allows "
                     "({} s)",
                     std::lround(cost.fewestSteps), std::lround(cost.mostSteps), cost.smallestBound,
                     formatNumber(cost.smallestTimeStep));
    if (cost.stepsPerFrame > kManyStepsPerFrame) spdlog::warn("{}", manyStepsWarning(cost));

    std::vector<std::string> materialNames;
    for (const MaterialConfig& m : scene.materials) materialNames.push_back(m.name);
    const std::vector<std::string> fieldNames = cachedFieldNames(scene);
    const VdbOptions vdb = vdbOptions(scene);
    const bool writeGrids = !scene.output.grids.empty();
    std::unique_ptr<FieldSampler> sampler;
    if (writeGrids) sampler = std::make_unique<FieldSampler>(options.backend, sim.kernel());

    // The XDMF index is touched by the writer thread only.
    const std::string xdmfPath = (fs::path(options.outputDir) / (scene.name + ".xmf")).string();
    auto xdmfFrames = std::make_shared<std::map<int, XdmfFrame>>();
    if (scene.output.particles && scene.output.xdmf) *xdmfFrames = existingFrames(options.outputDir, scene.name);

    result.particles = sim.particles().size();
    result.boundaryParticles = sim.boundaryParticles().size();
    auto totalMass = [&] {
        double sum = 0.0;
        for (float m : sim.particles().downloadFloats(field::mass)) sum += m;
        return sum;
    };
    const double massAtStart = totalMass(), removedAtStart = sim.stats().removedMass;
    FrameWriter writer;
    // Waits for the writer, then records what the run moved and what its output cost.
    auto finishOutput = [&] {
        writer.finish();
        result.stats = sim.stats();
        const double removedInRun = sim.stats().removedMass - removedAtStart;
        result.massRelativeChange = massAtStart > 0.0 ? (totalMass() + removedInRun - massAtStart) / massAtStart : 0.0;
        result.writeSeconds = writer.busySeconds();
        result.waitSeconds = writer.blockedSeconds();
    };
    // A checkpoint goes through the writer after the frames before it, so that a checkpoint on
    // disk means its frames are too. All are kept: --frames A-B --resume starts from the newest
    // at or before A.
    int lastCheckpoint = -1;
    auto writeCheckpointAfter = [&](int frame) {
        auto c = std::make_shared<Checkpoint>();
        c->frame = frame;
        c->sceneHash = result.sceneHash;
        c->version = MMSIM_VERSION;
        c->state = sim.saveState();
        const std::string dir = options.outputDir, name = scene.name;
        writer.submit([c, dir, name] { writeCheckpoint(checkpointPath(dir, name, c->frame), *c); });
        lastCheckpoint = frame;
    };
    auto writeFrame = [&](int frame) {
        if (frame < options.firstFrame || (!scene.output.particles && !writeGrids)) return;
        const auto captureStart = std::chrono::steady_clock::now();
        auto f = std::make_shared<ParticleFrame>(captureFrame(sim.particles(), fieldNames));
        f->sceneName = scene.name;
        f->frame = frame;
        f->time = sim.time();
        f->materialNames = materialNames;
        f->sceneJson = sceneJson;
        const Energy e = sim.energy();
        f->scalars = {{"energy_kinetic", e.kinetic}, {"energy_gravitational", e.gravitational}, {"energy_elastic", e.elastic}};
        result.energies.push_back({frame, sim.time(), e});
        std::shared_ptr<VdbFrame> grids;
        if (writeGrids) grids = buildVdbFrame(*f, *sampler, sim.kernel().H, vdb);
        result.captureSeconds += secondsSince(captureStart);

        const std::string h5 = framePath(options.outputDir, scene.name, frame, ".h5");
        const std::string vdbPath = framePath(options.outputDir, scene.name, frame, ".vdb");
        const bool particles = scene.output.particles, xdmf = scene.output.particles && scene.output.xdmf;
        writer.submit([f, grids, h5, vdbPath, particles, xdmf, xdmfPath, xdmfFrames] {
            if (particles) writeParticleFrameHdf5(h5, *f);
            if (grids) writeVdbFrame(vdbPath, *grids);
            if (xdmf) {
                XdmfFrame x{fs::path(h5).filename().string(), f->frame, f->time, f->count, {}};
                for (const FrameField& field : f->fields) x.fields.push_back(field.spec);
                (*xdmfFrames)[f->frame] = x;
                std::vector<XdmfFrame> list;
                for (const auto& entry : *xdmfFrames) list.push_back(entry.second);
                writeXdmf(xdmfPath, f->sceneName, list);
            }
        });
        if (particles) result.files.push_back(h5);
        if (grids) result.files.push_back(vdbPath);
        ++result.framesWritten;
        result.lastFrame = frame;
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
    const int startFrame = std::max(result.resumedFrom, 0);
    if (result.resumedFrom < 0) writeFrame(0);
    const long long stepsAtStart = sim.stats().steps;
    long long stepsBefore = stepsAtStart;
    const int every = scene.output.checkpointEvery;
    for (int frame = startFrame + 1; frame <= lastFrame; ++frame) {
        const auto frameStart = std::chrono::steady_clock::now();
        const std::map<std::string, long long> boundsBefore = sim.stepBounds();
        const long long removedBefore = sim.stats().removed;
        const bool reached = sim.advanceTo(double(frame) / scene.simulation.fps, options.stop);
        synchronize(options.backend);
        if (sim.stats().removed > removedBefore)
            spdlog::warn("frame {}: {} particles left the scene's box (simulation.domain) and were removed ({} in all, "
                         "{:.3g} % of the mass)",
                         frame, sim.stats().removed - removedBefore, sim.stats().removed,
                         100.0 * sim.stats().removedMass / (massAtStart + removedAtStart));
        result.stepSeconds += secondsSince(frameStart);
        result.stats = sim.stats();
        result.steps = sim.stats().steps - stepsAtStart;
        result.stepBounds = sim.stepBounds();
        if (!reached) {
            // A signal: the state between frames goes into the checkpoint of the last frame
            // written; a resume steps on from it exactly as this run would have.
            writeCheckpointAfter(frame - 1);
            finishOutput();
            throw Error(ErrorKind::Interrupted, "stopped by a signal at t = " + std::to_string(sim.time()) +
                                                   " s; checkpoint written, rerun with --resume to continue");
        }
        const double ms = 1e3 * secondsSince(frameStart);
        const long long steps = sim.stats().steps - stepsBefore;
        stepsBefore = sim.stats().steps;
        writeFrame(frame);
        if (every > 0 && frame % every == 0) writeCheckpointAfter(frame);
        std::string bound;  // the one that set most of this frame's steps
        long long most = 0;
        for (const auto& [name, count] : sim.stepBounds()) {
            const auto before = boundsBefore.find(name);
            const long long inFrame = count - (before == boundsBefore.end() ? 0 : before->second);
            if (inFrame > most) most = inFrame, bound = name;
        }
        const FrameProgress progress{frame, lastFrame, startFrame, sim.time(), steps,
                                     steps > 0 ? ms / double(steps) : 0.0, bound};
        if (options.onFrame) options.onFrame(progress);
    }
    if (lastCheckpoint != lastFrame && lastFrame > startFrame) writeCheckpointAfter(lastFrame);
    finishOutput();  // the run ends only when the last frame is on disk
    if (scene.output.particles && scene.output.xdmf) result.files.push_back(xdmfPath);
}

}  // namespace mmsim
