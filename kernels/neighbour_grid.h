#pragma once
// The uniform neighbour grid, device side: cells of edge H (the kernel support), particles
// sorted by cell along a Morton (Z-order) curve so neighbours sit close in memory, and a
// dense table of [start, end) ranges per cell. Built by solver/neighbour_grid.cpp on either
// backend; read here by every pair loop.
#include <cstdint>

#include "kernels/vec3.h"

namespace mmsim {

struct GridView {
    Vec3 origin;      // lower corner of cell (0, 0, 0)
    float invCell;    // 1 / cell edge
    Int3 dims;        // cells per axis
    const uint32_t* cellStart;  // first sorted index of each cell (linear index)
    const uint32_t* cellEnd;    // one past the last; start == end for an empty cell
};

MM_INLINE int clampInt(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// Cell of a point. Points outside the domain are clamped into the border cells: clamping is
/// monotone and contracts distances, so two points closer than one cell still land in the
/// same or adjacent cells and the search stays exact (only slower out there).
MM_INLINE Int3 cellOf(const GridView& g, Vec3 x) {
    // floorf, not a cast: a cast truncates toward zero and would merge cells -1 and 0.
    return Int3{clampInt(int(floorf((x.x - g.origin.x) * g.invCell)), 0, g.dims.x - 1),
                clampInt(int(floorf((x.y - g.origin.y) * g.invCell)), 0, g.dims.y - 1),
                clampInt(int(floorf((x.z - g.origin.z) * g.invCell)), 0, g.dims.z - 1)};
}

MM_INLINE uint32_t linearCell(const GridView& g, Int3 c) {
    return uint32_t(c.x) + uint32_t(g.dims.x) * (uint32_t(c.y) + uint32_t(g.dims.y) * uint32_t(c.z));
}

/// Spreads the low 10 bits of v so that two zero bits separate each (Morton encoding).
MM_INLINE uint32_t spreadBits3(uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

/// Sort key of a cell: its Morton code while every axis fits in 10 bits, else its linear
/// index (still one key per cell, only without the curve's locality).
MM_INLINE uint32_t cellSortKey(const GridView& g, Int3 c) {
    if (g.dims.x <= 1024 && g.dims.y <= 1024 && g.dims.z <= 1024)
        return spreadBits3(uint32_t(c.x)) | (spreadBits3(uint32_t(c.y)) << 1) |
               (spreadBits3(uint32_t(c.z)) << 2);
    return linearCell(g, c);
}

/// Calls f(cell) with the linear index of every cell from lo to hi (inclusive, each axis),
/// z outermost, x innermost.
template <class F>
MM_INLINE void forEachCellIn(const GridView& g, Int3 lo, Int3 hi, F&& f) {
    for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x) f(linearCell(g, Int3{x, y, z}));
}

/// Calls f(cell) with the linear index of every cell of the 3 x 3 x 3 block around c, clamped
/// at the grid's faces, always in the same order.
template <class F>
MM_INLINE void forEachCellAround(const GridView& g, Int3 c, F&& f) {
    forEachCellIn(g, Int3{c.x > 0 ? c.x - 1 : 0, c.y > 0 ? c.y - 1 : 0, c.z > 0 ? c.z - 1 : 0},
                  Int3{c.x + 1 < g.dims.x ? c.x + 1 : c.x, c.y + 1 < g.dims.y ? c.y + 1 : c.y,
                       c.z + 1 < g.dims.z ? c.z + 1 : c.z},
                  f);
}

/// Calls f(j, xij, r2) for every particle j of one cell with |x_i - x_j|^2 < radius2.
template <class F>
MM_INLINE void forEachParticleInCell(const GridView& g, const Vec3* positions, uint32_t cell, Vec3 xi,
                                     float radius2, F& f) {
    const uint32_t end = g.cellEnd[cell];
    for (uint32_t j = g.cellStart[cell]; j < end; ++j) {
        const Vec3 xij = xi - positions[j];
        const float r2 = dot(xij, xij);
        if (r2 < radius2) f(j, xij, r2);
    }
}

/// Calls f(j, xij, r2) for every particle j of the grid with |x_i - x_j|^2 < radius2, the
/// particle itself included (r2 = 0). Cells are visited in a fixed order, so every backend sums
/// the same pairs in the same order.
template <class F>
MM_INLINE void forEachNeighbour(const GridView& g, const Vec3* positions, Vec3 xi, float radius2,
                                F&& f) {
    forEachCellAround(g, cellOf(g, xi),
                      [&](uint32_t cell) { forEachParticleInCell(g, positions, cell, xi, radius2, f); });
}

/// forEachNeighbour that visits only the cells the cube of side 2 sqrt(radius2) around xi
/// overlaps. For a radius below the cell edge that is one or two cells per axis, not three, a
/// subset of forEachNeighbour's block in its order: the same pairs come in the same order.
template <class F>
MM_INLINE void forEachNeighbourWithin(const GridView& g, const Vec3* positions, Vec3 xi, float radius2, F&& f) {
    const float radius = sqrtf(radius2);
    const Vec3 reach{radius, radius, radius};
    forEachCellIn(g, cellOf(g, xi - reach), cellOf(g, xi + reach),
                  [&](uint32_t cell) { forEachParticleInCell(g, positions, cell, xi, radius2, f); });
}

}  // namespace mmsim
