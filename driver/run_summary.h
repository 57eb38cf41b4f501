#pragma once
// The run summary, OUT/run.json (and --summary FILE): what ran, on what, how it went and what it
// wrote, for farm scripts and for the next run into the same folder (which reads its scene hash).
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>

#include "driver/run_scene.h"

namespace mmsim {

nlohmann::json runSummary(const Scene& scene, const RunOptions& options, const RunResult& result, int exitCode,
                          const std::string& message, std::chrono::system_clock::time_point started);

/// Atomic; a failure is logged, not thrown: the run's own exit code stands.
void writeRunSummary(const std::string& path, const nlohmann::json& summary);

}  // namespace mmsim
