#pragma once
// Runs the kernels/ pair loop over a grid on either backend and reports, per particle, how many
// neighbours it found and a checksum of their ids, for comparison against brute force.
#include <cstdint>
#include <cstring>
#include <vector>

#include "solver/neighbour_grid.h"

namespace mmsim::test {

struct NeighbourSummary {
    std::vector<uint32_t> id;        // particle id, in the grid's sorted order
    std::vector<uint32_t> count;     // neighbours within the radius, the particle itself included
    std::vector<uint32_t> idSum;     // sum of neighbour ids (mod 2^32)
    std::vector<uint32_t> idSquares; // sum of squared neighbour ids (mod 2^32)
};

NeighbourSummary probeNeighbours(ParticleStore& store, NeighbourGrid& grid, float radius);

/// A particle store with the core fields holding `points` as positions and ids 0, 1, ...
inline ParticleStore storeOfPoints(Backend b, const std::vector<Vec3>& points) {
    ParticleStore store(b);
    for (const FieldSpec& f : coreFieldSpecs()) store.addField(f);
    const int n = int(points.size());
    store.resize(n);
    std::vector<uint32_t> words(static_cast<std::size_t>(n) * 3), ids(static_cast<std::size_t>(n));
    std::memcpy(words.data(), points.data(), words.size() * 4);
    for (int i = 0; i < n; ++i) ids[std::size_t(i)] = uint32_t(i);
    store.uploadWords(field::position, words);
    store.uploadWords(field::id, ids);
    return store;
}

}  // namespace mmsim::test
