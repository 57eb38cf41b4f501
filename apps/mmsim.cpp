// mmsim command line: run, check, bench, info, keys. Wiring only; the work is in
// driver/ (run and bench), io/ (formats) and solver/.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <unistd.h>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <optional>
#include <regex>

#include "io/cache_info.h"
#include "driver/bench.h"
#include "driver/cost_estimate.h"
#include "driver/run_scene.h"
#include "driver/run_summary.h"
#include "io/scene.h"
#include "io/scene_keys.h"
#include "io/scene_setup.h"
#include "driver/exit_codes.h"

using namespace mmsim;

namespace {

struct CommonOptions {
    std::string scenePath;
    std::vector<std::string> overrides;
    int wedge = -1;
    std::string backend = "auto";
    int threads = 0;
};

void addCommon(CLI::App* cmd, CommonOptions& o) {
    cmd->add_option("scene", o.scenePath, "scene file (JSON)")->required();
    cmd->add_option("--set", o.overrides, "override a scene value: dotted.path=value (JSON), repeatable");
    cmd->add_option("--wedge", o.wedge, "apply entry K of the scene's \"wedges\" list (before --set)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--backend", o.backend, "auto | cpu | cuda (auto takes the GPU when there is one)")
        ->check(CLI::IsMember({"auto", "cpu", "cuda"}));
    cmd->add_option("--threads", o.threads, "CPU worker threads (0 = all)")->check(CLI::NonNegativeNumber);
}

void parseFrameRange(const std::string& text, int& first, int& last) {
    std::smatch m;
    if (!std::regex_match(text, m, std::regex(R"((\d+)(?:-(\d+))?)")))
        throw Error(ErrorKind::Usage, "--frames " + text + ": expected A-B or A, like 10-20");
    first = std::stoi(m[1]);
    last = m[2].matched ? std::stoi(m[2]) : first;
    if (last < first) throw Error(ErrorKind::Usage, "--frames " + text + ": the last frame comes before the first");
}

std::string megabytes(std::size_t bytes) {
    char s[32];
    std::snprintf(s, sizeof s, "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return s;
}

/// -o with {name} and {wedge} filled in; by default out/{name}, or out/{name}_wedge{wedge}.
std::string outputFolder(std::string pattern, const std::string& name, int wedge) {
    if (pattern.empty()) pattern = wedge >= 0 ? "out/{name}_wedge{wedge}" : "out/{name}";
    auto replaceAll = [&](const std::string& key, const std::string& value) {
        for (std::size_t at = pattern.find(key); at != std::string::npos; at = pattern.find(key, at + value.size()))
            pattern.replace(at, key.size(), value);
    };
    if (wedge < 0 && pattern.find("{wedge}") != std::string::npos)
        throw Error(ErrorKind::Usage, "-o " + pattern + ": {wedge} needs --wedge");
    replaceAll("{name}", name);
    replaceAll("{wedge}", std::to_string(wedge));
    return pattern;
}

int cmdCheck(const CommonOptions& o) {
    const Scene scene = loadScene(o.scenePath, o.overrides, o.wedge);
    const SimulationSetup setup = buildSetup(scene, Backend::Cpu);
    nlohmann::json report;
    report["scene"] = scene.resolved;
    // The modules the scene runs, with what each adds per particle (its fields and scratch).
    nlohmann::json modules = nlohmann::json::array();
    for (const Simulation::ActiveModule& m : Simulation::makeModules(setup))
        modules.push_back({{"name", m.spec->name},
                           {"summary", m.spec->summary},
                           {"bytes_per_particle", Simulation::bytesPerParticle(m)}});
    report["modules"] = modules;
    report["particles"] = setup.position.size();
    report["boundary_particles"] = setup.boundaryPosition.size();
    report["support_radius_m"] = setup.supportRadius;
    for (std::size_t i = 0; i < scene.materials.size(); ++i)
        report["speed_of_sound_m_per_s"][scene.materials[i].name] = setup.materials[i].soundSpeed;
    report["memory_bytes"] = Simulation::estimateBytes(setup);
    report["memory"] = megabytes(Simulation::estimateBytes(setup));
    // The run's cost on each backend, from the initial state's time step.
    Simulation sim(setup);
    sim.initialize();
    nlohmann::json estimate;
    CostEstimate e;
    for (const Backend b : {Backend::Cpu, Backend::Cuda}) {
        e = estimateCost(sim, b, scene.simulation.fps, scene.simulation.frames);
        estimate["first_time_step_s"] = e.firstTimeStep;
        estimate["first_time_step_bound"] = e.firstBound;
        estimate["steps_per_frame"] = std::lround(e.stepsPerFrame);
        estimate["smallest_time_step_s"] = e.smallestTimeStep;
        estimate["smallest_time_step_bound"] = e.smallestBound;
        estimate["steps"] = std::lround(e.steps);
        estimate["steps_range"] = {std::lround(e.fewestSteps), std::lround(e.mostSteps)};
        estimate[backendName(b)] = {{"seconds_per_step", e.secondsPerStep}, {"wall_s", e.wallSeconds},
                                    {"assumption", e.assumption}};
    }
    if (e.stepsPerFrame > kManyStepsPerFrame) estimate["warning"] = manyStepsWarning(e);
    report["estimate"] = estimate;
    std::cout << report.dump(2) << std::endl;
    return 0;
}

// Signals: the first SIGTERM / SIGINT asks the step loop to checkpoint and stop (exit 75); a
// second one exits at once. Every file is renamed into place whole, so that loses nothing.
volatile int g_stopRequested = 0;

void onStopSignal(int) {
    if (g_stopRequested) {
        const char msg[] = "mmsim: second signal, exiting now\n";
        ssize_t ignored = write(2, msg, sizeof msg - 1);
        (void)ignored;
        _exit(exitCodeOf(ErrorKind::Interrupted));
    }
    g_stopRequested = 1;
}

void installStopHandlers() {
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGINT, &sa, nullptr);
}

struct RunFlags {
    std::string outDir, frames, summary, progress = "auto";
    bool resume = false, force = false;
};

int cmdRun(const CommonOptions& o, const RunFlags& flags) {
    const auto started = std::chrono::system_clock::now();
    const Scene scene = loadScene(o.scenePath, o.overrides, o.wedge);
    RunOptions run;
    run.backend = resolveBackend(o.backend);
    run.outputDir = outputFolder(flags.outDir, scene.name, o.wedge);
    if (!flags.frames.empty()) parseFrameRange(flags.frames, run.firstFrame, run.lastFrame);
    run.resume = flags.resume;
    run.force = flags.force;
    run.stop = &g_stopRequested;
    installStopHandlers();
    ProgressReporter progress(ProgressReporter::parse(flags.progress));
    run.onFrame = [&](const FrameProgress& p) { progress.report(p); };
    RunResult r;
    std::optional<ErrorKind> failure;
    std::string message = "done";
    try {
        runScene(scene, run, r);
    } catch (const Error& e) {
        failure = e.kind();
        message = e.what();
    } catch (const std::exception& e) {
        failure = ErrorKind::SolverFailure;
        message = std::string("internal error: ") + e.what();
    }
    progress.finish();
    // The summary goes out whatever happened, unless the folder itself was the problem.
    const int exitCode = failure ? exitCodeOf(*failure) : kExitOk;
    const nlohmann::json summary = runSummary(scene, run, r, exitCode, message, started);
    if (failure != ErrorKind::CannotCreateOutput) writeRunSummary(run.outputDir + "/run.json", summary);
    if (!flags.summary.empty()) writeRunSummary(flags.summary, summary);
    if (failure) throw Error(*failure, message);
    spdlog::info("done: {} frames written to {}, {} steps, {:.2f} s wall", r.framesWritten, run.outputDir, r.steps,
                 r.wallSeconds);
    if (r.framesWritten > 0)
        spdlog::info("output: {:.1f} ms/frame copying and sampling grids in the step loop, {:.1f} ms/frame writing "
                     "(writer thread); the step loop waited {:.2f} s for the writer ({:.1f} % of wall)",
                     1e3 * r.captureSeconds / r.framesWritten, 1e3 * r.writeSeconds / r.framesWritten, r.waitSeconds,
                     100.0 * (r.captureSeconds + r.waitSeconds) / r.wallSeconds);
    return 0;
}

/// The modules' scene-key tables, or configs/README.md (or another file) with its generated
/// blocks brought up to date.
int cmdKeys(const std::string& updatePath) {
    if (updatePath.empty()) {
        for (const char* where : {"materials", "sources", "boundaries"}) std::cout << sceneKeysBlock(where) << "\n\n";
        return 0;
    }
    std::ifstream in(updatePath);
    if (!in) throw Error(ErrorKind::MissingInput, updatePath + ": cannot open");
    std::stringstream text;
    text << in.rdbuf();
    const std::string updated = updateSceneKeyTables(text.str());
    std::ofstream out(updatePath);
    out << updated;
    if (!out) throw Error(ErrorKind::IoError, updatePath + ": cannot write");
    return 0;
}

int cmdInfo(const std::string& path, bool asJson) {
    const nlohmann::json info = describeCache(path);
    std::cout << (asJson ? info.dump(2) + "\n" : formatCacheInfo(info)) << std::flush;
    return 0;
}

int cmdBench(const CommonOptions& o, int steps, int warmup, bool asJson, bool passes) {
    const Scene scene = loadScene(o.scenePath, o.overrides, o.wedge);
    const Backend backend = resolveBackend(o.backend);
    const BenchResult b = benchScene(scene, backend, steps, warmup, passes);
    nlohmann::json r{{"scene", scene.name},
                     {"backend", backendName(backend)},
                     {"device", deviceName(backend)},
                     {"particles", b.particles},
                     {"boundary_particles", b.boundaryParticles},
                     {"steps", b.steps},
                     {"ms_per_step", b.msPerStep},
                     {"particle_steps_per_s", b.particleStepsPerSecond}};
    if (passes) {
        nlohmann::json p = nlohmann::json::array();  // in launch order
        for (const auto& [name, ms] : b.passMsPerStep) p.push_back({{"pass", name}, {"ms_per_step", ms}});
        r["passes"] = p;
    }
    if (asJson)
        std::cout << r.dump() << std::endl;
    else
        std::printf("%s  %s  %d particles (+%d boundary)  %.3f ms/step  %.3g particle-steps/s  [%s]\n",
                    scene.name.c_str(), backendName(backend), b.particles, b.boundaryParticles, b.msPerStep,
                    b.particleStepsPerSecond, deviceName(backend).c_str());
    if (passes && !asJson) {
        double sum = 0.0;
        for (const auto& pass : b.passMsPerStep) sum += pass.second;
        std::printf("passes, each launch synchronised (%.3f ms/step in all):\n", sum);
        for (const auto& [name, ms] : b.passMsPerStep)
            std::printf("  %-32s %8.4f ms/step  %5.1f %%\n", name.c_str(), ms, 100.0 * ms / sum);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    // A file-size limit (ulimit -f, a quota) must fail the write with EFBIG, and so exit 74
    // with the file named, instead of killing the process mid-frame.
    std::signal(SIGXFSZ, SIG_IGN);
    auto logger = spdlog::stderr_color_mt("mmsim");
    spdlog::set_default_logger(logger);
    spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

    CLI::App app{"mmsim: unified SPH solver for solids, sands, liquids and their mixtures"};
    app.require_subcommand(1);
    std::string logLevel = "info", logFile;
    app.add_option("--log-level", logLevel, "trace | debug | info | warn | error")
        ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
    app.add_option("--log-file", logFile, "also append the log to this file");

    CommonOptions runOpts, checkOpts, benchOpts;
    RunFlags runFlags;
    CLI::App* run = app.add_subcommand("run", "simulate a scene and write its caches");
    addCommon(run, runOpts);
    run->add_option("-o,--output", runFlags.outDir, "output folder; {name} and {wedge} are filled in (default out/{name})");
    run->add_option("--frames", runFlags.frames, "write only frames A-B (simulates from frame 0, or from the checkpoint with --resume)");
    run->add_flag("--resume", runFlags.resume, "continue from the newest valid checkpoint in the output folder");
    run->add_flag("--force", runFlags.force, "write into a folder that holds caches of other scene settings");
    run->add_option("--summary", runFlags.summary, "also write the run summary (OUT/run.json) to this file");
    run->add_option("--progress", runFlags.progress, "auto (a bar on a terminal, log lines otherwise) | bar | lines | alf | none")
        ->check(CLI::IsMember({"auto", "bar", "lines", "alf", "none"}));

    CLI::App* check = app.add_subcommand("check", "validate a scene and print what it resolves to; writes nothing");
    addCommon(check, checkOpts);

    int benchSteps = 200, benchWarmup = 20;
    bool benchJson = false, benchPasses = false;
    CLI::App* bench = app.add_subcommand("bench", "time solver steps of a scene (no output files)");
    addCommon(bench, benchOpts);
    bench->add_option("--steps", benchSteps, "timed steps")->check(CLI::PositiveNumber);
    bench->add_option("--warmup", benchWarmup, "untimed steps first")->check(CLI::NonNegativeNumber);
    bench->add_flag("--json", benchJson, "one JSON line on stdout");
    bench->add_flag("--passes", benchPasses, "then as many steps again with each pass timed (synchronised)");

    std::string keysUpdate;
    CLI::App* keys = app.add_subcommand("keys", "print the scene keys each module declares (configs/README.md's tables)");
    keys->add_option("--update", keysUpdate, "rewrite the generated tables in this file (configs/README.md)");

    std::string infoPath;
    bool infoJson = false;
    CLI::App* info = app.add_subcommand("info", "describe a cache: a .h5 or .vdb frame, or a folder of them");
    info->add_option("path", infoPath, "frame file or cache folder")->required();
    info->add_flag("--json", infoJson, "JSON on stdout");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : exitCodeOf(ErrorKind::Usage);
    }
    if (!logFile.empty()) {
        try {
            logger->sinks().push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(logFile));
        } catch (const spdlog::spdlog_ex& e) {
            spdlog::error("--log-file {}: {}", logFile, e.what());
            return exitCodeOf(ErrorKind::CannotCreateOutput);
        }
    }
    spdlog::set_level(spdlog::level::from_str(logLevel));

    try {
        if (*run) {
            setCpuThreads(runOpts.threads);
            return cmdRun(runOpts, runFlags);
        }
        if (*check) return cmdCheck(checkOpts);
        if (*info) return cmdInfo(infoPath, infoJson);
        if (*keys) return cmdKeys(keysUpdate);
        if (*bench) {
            setCpuThreads(benchOpts.threads);
            return cmdBench(benchOpts, benchSteps, benchWarmup, benchJson, benchPasses);
        }
    } catch (const Error& e) {
        // Scene errors found after parsing (sampling) name the file too, as parse errors do.
        const std::string& scene = *run ? runOpts.scenePath : *check ? checkOpts.scenePath : benchOpts.scenePath;
        const std::string what = e.what();
        const bool sceneInput = e.kind() == ErrorKind::InvalidScene || e.kind() == ErrorKind::MissingInput;
        if (sceneInput && !scene.empty() && what.rfind(scene, 0) != 0)
            spdlog::error("{}: {}", scene, what);
        else
            spdlog::error("{}", what);
        return exitCodeOf(e.kind());
    } catch (const std::exception& e) {
        spdlog::error("internal error: {}", e.what());
        return exitCodeOf(ErrorKind::SolverFailure);
    }
    return 0;
}
