#include "driver/run_summary.h"

#include <spdlog/spdlog.h>

#include <ctime>
#include <filesystem>

#include "io/atomic_file.h"
#include "solver/errors.h"

namespace mmsim {

namespace {
std::string isoTime(std::chrono::system_clock::time_point t) {
    const std::time_t s = std::chrono::system_clock::to_time_t(t);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&s));
    return text;
}
}  // namespace

nlohmann::json runSummary(const Scene& scene, const RunOptions& options, const RunResult& r, int exitCode,
                          const std::string& message, std::chrono::system_clock::time_point started) {
    namespace fs = std::filesystem;
    nlohmann::json files = nlohmann::json::array();
    for (const std::string& f : r.files) {
        std::error_code ec;
        const auto bytes = fs::file_size(f, ec);
        files.push_back({{"path", f}, {"bytes", ec ? -1 : (long long)bytes}});
    }
    const StepStats& s = r.stats;
    // Per frame written: kinetic, gravitational and elastic energy (J). Static walls, viscosity,
    // friction and plasticity only take energy away: a positive change is the method's own.
    nlohmann::json energy = nlohmann::json::array();
    for (const RunResult::FrameEnergy& f : r.energies)
        energy.push_back({{"frame", f.frame}, {"time", f.time}, {"kinetic", f.energy.kinetic},
                          {"gravitational", f.energy.gravitational}, {"elastic", f.energy.elastic},
                          {"total", f.energy.total()}});
    const double energyChange = r.energies.size() > 1 ? r.energies.back().energy.total() - r.energies.front().energy.total() : 0.0;
    return {
        {"mmsim_version", MMSIM_VERSION},
        {"scene", scene.name},
        {"scene_hash", r.sceneHash},
        {"backend", backendName(options.backend)},
        {"device", deviceName(options.backend)},
        {"started", isoTime(started)},
        {"output", options.outputDir},
        {"resumed_from_frame", r.resumedFrom},
        {"frames", {{"first", options.firstFrame}, {"last_written", r.lastFrame}, {"written", r.framesWritten},
                    {"scene_frames", scene.simulation.frames}}},
        {"steps", {{"this_run", r.steps}, {"total", s.steps}}},
        {"dt_s", {{"min", s.dtMin}, {"mean", s.steps > 0 ? s.dtSum / double(s.steps) : 0.0}, {"max", s.dtMax}}},
        {"steps_set_by", r.stepBounds},
        {"particles", r.particles},
        {"boundary_particles", r.boundaryParticles},
        {"wall_s", r.wallSeconds},
        {"ms_per_step", r.steps > 0 ? 1e3 * r.stepSeconds / double(r.steps) : 0.0},
        {"output_s", {{"copy_and_grids", r.captureSeconds}, {"writer", r.writeSeconds}, {"step_loop_waited", r.waitSeconds}}},
        {"conservation", {{"mass_relative_change", r.massRelativeChange}, {"max_compression", s.maxCompression},
                          {"energy_change_J", energyChange}}},
        {"left_the_domain", {{"particles", s.removed}, {"mass_kg", s.removedMass}}},
        {"energy_J", energy},
        {"files", files},
        {"exit_code", exitCode},
        {"message", message},
    };
}

void writeRunSummary(const std::string& path, const nlohmann::json& summary) {
    try {
        writeFileAtomically(path, "the run summary", [&](std::ostream& os) { os << summary.dump(2) << "\n"; });
    } catch (const Error& e) {
        spdlog::warn("{}", e.what());
    }
}

}  // namespace mmsim
