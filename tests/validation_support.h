#pragma once
// Helpers shared by the validation tests: load a scene from configs/, build it on a backend,
// choose the CI-sized or the full-length case, log what was measured.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "io/scene.h"
#include "io/scene_setup.h"
#include "solver/simulation.h"

/// Logs a measured value both where Catch reports a failure (INFO) and on stdout, which ctest
/// keeps for passing tests too (build/Testing/Temporary/LastTest.log).
#define MMSIM_MEASURED(message) \
    INFO(message);              \
    std::cout << "measured: " << message << std::endl

namespace mmsim::test {

/// The validation cases run CI-sized unless MMSIM_FULL_VALIDATION=1 (scripts/test.sh --full):
/// then at the full length that the README's validation table reports.
inline bool fullValidation() {
    const char* v = std::getenv("MMSIM_FULL_VALIDATION");
    return v != nullptr && std::string(v) == "1";
}

/// `ci` in the default suite, `full` with MMSIM_FULL_VALIDATION=1.
template <class T>
T ciOrFull(T ci, T full) {
    return fullValidation() ? full : ci;
}

/// configs/<name> of the source tree: $MMSIM_SOURCE_DIR when set (a test binary moved to another
/// machine), else the tree it was built from.
inline std::string configPath(const std::string& name) {
    const char* root = std::getenv("MMSIM_SOURCE_DIR");
    return std::string(root ? root : MMSIM_SOURCE_DIR) + "/configs/" + name;
}

/// The backend the validation cases run on: MMSIM_TEST_BACKEND=cuda on a machine with a GPU
/// (the study's GPU series), the CPU otherwise.
inline Backend backend() {
    const char* v = std::getenv("MMSIM_TEST_BACKEND");
    return v != nullptr && std::string(v) == "cuda" ? Backend::Cuda : Backend::Cpu;
}

inline Scene loadConfig(const std::string& name, const std::vector<std::string>& overrides = {}) {
    return loadScene(configPath(name), overrides);
}

/// Positions of the simulated particles as host vectors.
inline std::vector<Vec3> positionsOf(const Simulation& sim) {
    const std::vector<float> f = sim.particles().downloadFloats(field::position);
    std::vector<Vec3> p(f.size() / 3);
    for (std::size_t i = 0; i < p.size(); ++i) p[i] = Vec3{f[3 * i], f[3 * i + 1], f[3 * i + 2]};
    return p;
}

}  // namespace mmsim::test
