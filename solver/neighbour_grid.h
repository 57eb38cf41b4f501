#pragma once
// Host side of the neighbour grid (kernels/neighbour_grid.h): cell keys, a stable radix sort
// of (key, index), the store reordered along the Morton curve, and per-cell [start, end)
// ranges. One instance per particle set (simulated particles, boundary particles); all share
// the cell layout of the domain so a pair loop can walk both.
#include "kernels/neighbour_grid.h"
#include "solver/particle_store.h"

namespace mmsim {

class NeighbourGrid {
public:
    /// Cells of edge `cellSize` covering [lower, upper].
    NeighbourGrid(Backend backend, Vec3 lower, Vec3 upper, float cellSize);

    /// Reorders `store` by cell (every field follows) and rebuilds the cell ranges.
    void sortAndBuild(ParticleStore& store);
    /// Moves the particles outside [lower, upper] to the end of `store`, every field following
    /// and the others keeping their order; returns how many moved. The cell ranges are stale
    /// until the next sortAndBuild.
    int moveOutsideToEnd(ParticleStore& store, Vec3 lower, Vec3 upper);

    /// touched[c] = 1 where the cube of half side `half` around some particle of `store` (the
    /// one sorted last) overlaps cell c, else 0. A border cell reaches out to infinity, as cellOf
    /// clamps the points outside the grid into it. Needs half < the cell edge.
    void markCellsTouchedByCubes(const ParticleStore& store, float half, DeviceArray<uint8_t>& touched) const;

    GridView view() const;
    long long cellCount() const { return (long long)dims_.x * dims_.y * dims_.z; }

private:
    void reserveScratch(const ParticleStore& store);

    Backend backend_;
    Vec3 origin_;
    float cellSize_;
    Int3 dims_;
    DeviceArray<uint32_t> cellStart_, cellEnd_;
    DeviceArray<uint32_t> keys_, order_;
};

}  // namespace mmsim
