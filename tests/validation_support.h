#pragma once
// Helpers shared by the validation tests: load a scene from configs/, build it on a backend.
#include <cstdlib>
#include <string>
#include <vector>

#include "io/scene.h"
#include "io/scene_setup.h"
#include "solver/simulation.h"

namespace mmsim::test {

/// configs/<name> of the source tree: $MMSIM_SOURCE_DIR when set (a test binary moved to another
/// machine), else the tree it was built from.
inline std::string configPath(const std::string& name) {
    const char* root = std::getenv("MMSIM_SOURCE_DIR");
    return std::string(root ? root : MMSIM_SOURCE_DIR) + "/configs/" + name;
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
