#pragma once
// Runs the kernels/ pair loop over a grid on either backend and reports, per particle, how many
// neighbours it found and a checksum of their ids, for comparison against brute force.
#include <cstdint>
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

}  // namespace mmsim::test
