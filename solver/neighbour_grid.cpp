#include "solver/neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "solver/errors.h"
#include "solver/launch.h"

namespace mmsim {

NeighbourGrid::NeighbourGrid(Backend backend, Vec3 lower, Vec3 upper, float cellSize)
    : backend_(backend), origin_(lower), cellSize_(cellSize), cellStart_(backend, 0), cellEnd_(backend, 0),
      keys_(backend, 0), order_(backend, 0) {
    auto cells = [&](float lo, float hi) { return std::max(1, int(std::ceil((hi - lo) / cellSize))); };
    dims_ = Int3{cells(lower.x, upper.x), cells(lower.y, upper.y), cells(lower.z, upper.z)};
    const long long n = cellCount();
    if (n > (1ll << 31))
        throw Error(ErrorKind::InvalidScene, "the domain holds " + std::to_string(n) +
                                                " neighbour cells; at most 2^31 are allowed (shrink the domain "
                                                "or increase simulation.particle_spacing)");
    cellStart_.resize(std::size_t(n));
    cellEnd_.resize(std::size_t(n));
}

GridView NeighbourGrid::view() const {
    return GridView{origin_, 1.0f / cellSize_, dims_, cellStart_.data(), cellEnd_.data()};
}

void NeighbourGrid::reserveScratch(const ParticleStore& store) {
    if (keys_.size() < std::size_t(store.size())) {
        keys_.resize(std::size_t(store.capacity()));
        order_.resize(std::size_t(store.capacity()));
    }
}

int NeighbourGrid::moveOutsideToEnd(ParticleStore& store, Vec3 lower, Vec3 upper) {
    const int n = store.size();
    reserveScratch(store);
    const Vec3* x = store.get<Vec3>(field::position);
    uint32_t* keys = keys_.data();
    uint32_t* order = order_.data();
    parallelFor(backend_, "outside_keys", n, MM_DEVICE_LAMBDA(int i) {
        const Vec3 p = x[i];
        const bool outside = p.x < lower.x || p.y < lower.y || p.z < lower.z || p.x > upper.x || p.y > upper.y ||
                             p.z > upper.z;
        keys[i] = outside ? 1u : 0u;
        order[i] = uint32_t(i);
    });
    const std::vector<uint32_t> flags = keys_.download();
    const int out = int(std::count(flags.begin(), flags.begin() + n, 1u));
    if (out == 0) return 0;
    sortPairs(backend_, keys, order, n);  // stable: the particles inside keep their order
    store.permute(order);
    return out;
}

void NeighbourGrid::markCellsTouchedByCubes(const ParticleStore& store, float half,
                                            DeviceArray<uint8_t>& touched) const {
    touched.resize(std::size_t(cellCount()));
    const GridView g = view();
    const float cell = cellSize_;
    uint8_t* out = touched.data();
    const Vec3* positions = store.get<Vec3>(field::position);
    // A margin, so that a cube that meets the cell only in rounding counts: 1e-3 of its half
    // side, and a few float steps of the grid's largest coordinate (cellOf's floor may put a
    // point that far outside the box into the cell).
    const Vec3 far = origin_ + cellSize_ * Vec3{float(dims_.x), float(dims_.y), float(dims_.z)};
    const float extent = std::max({std::fabs(origin_.x), std::fabs(origin_.y), std::fabs(origin_.z), std::fabs(far.x),
                                   std::fabs(far.y), std::fabs(far.z)});
    const float reach = half * 1.001f + 1e-6f * extent;
    parallelFor(backend_, "cells_touched", int(cellCount()), MM_DEVICE_LAMBDA(int c) {
        const Int3 k{c % g.dims.x, (c / g.dims.x) % g.dims.y, c / (g.dims.x * g.dims.y)};
        const float inf = INFINITY;
        const Vec3 lo{k.x > 0 ? g.origin.x + k.x * cell : -inf, k.y > 0 ? g.origin.y + k.y * cell : -inf,
                      k.z > 0 ? g.origin.z + k.z * cell : -inf};
        const Vec3 hi{k.x + 1 < g.dims.x ? g.origin.x + (k.x + 1) * cell : inf,
                      k.y + 1 < g.dims.y ? g.origin.y + (k.y + 1) * cell : inf,
                      k.z + 1 < g.dims.z ? g.origin.z + (k.z + 1) * cell : inf};
        bool any = false;
        forEachCellAround(g, k, [&](uint32_t n) {
            for (uint32_t b = g.cellStart[n]; b < g.cellEnd[n]; ++b) {
                const Vec3 p = positions[b];
                any |= p.x - reach < hi.x && p.x + reach > lo.x && p.y - reach < hi.y && p.y + reach > lo.y &&
                       p.z - reach < hi.z && p.z + reach > lo.z;
            }
        });
        out[c] = any ? 1 : 0;
    });
}

void NeighbourGrid::sortAndBuild(ParticleStore& store) {
    const int n = store.size();
    reserveScratch(store);
    const GridView g = view();
    const Vec3* x = store.get<Vec3>(field::position);
    uint32_t* keys = keys_.data();
    uint32_t* order = order_.data();
    parallelFor(backend_, "grid_keys", n, MM_DEVICE_LAMBDA(int i) {
        keys[i] = cellSortKey(g, cellOf(g, x[i]));
        order[i] = uint32_t(i);
    });
    sortPairs(backend_, keys, order, n);
    store.permute(order);

    // Cell ranges: a particle that starts (ends) a run of equal cells marks its cell's start
    // (end). Empty cells keep start == end == 0.
    cellStart_.zero();
    cellEnd_.zero();
    const Vec3* xs = store.get<Vec3>(field::position);
    uint32_t* start = cellStart_.data();
    uint32_t* end = cellEnd_.data();
    parallelFor(backend_, "grid_ranges", n, MM_DEVICE_LAMBDA(int i) {
        const uint32_t c = linearCell(g, cellOf(g, xs[i]));
        if (i == 0 || linearCell(g, cellOf(g, xs[i - 1])) != c) start[c] = uint32_t(i);
        if (i == n - 1 || linearCell(g, cellOf(g, xs[i + 1])) != c) end[c] = uint32_t(i + 1);
    });
}

}  // namespace mmsim
