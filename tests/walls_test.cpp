// keepOutOfWalls (kernels/walls.h) on a wall block of 5 x 3 x 5 lattice cells of spacing 1,
// x and z in [0, 5], y in [-3, 0]: a centre inside a cell leaves through the nearest face that
// no other cell covers and loses its velocity into the wall; others are left as they are.
// And a solid's Coulomb friction against walls (wallFriction) on given pushes.
#include <algorithm>
#include <random>

#include <catch2/catch.hpp>

#include "kernels/walls.h"
#include "tests/neighbour_probe.h"

using namespace mmsim;

namespace {

struct Moved {
    Vec3 x, v;
};

// The wall block on its grid, moved by `offset`, with the cells its lattice cells touch marked
// as the solver does.
struct WallBlock {
    Vec3 offset;
    ParticleStore store;
    NeighbourGrid grid;
    DeviceArray<uint8_t> touched{Backend::Cpu, 0};

    static std::vector<Vec3> latticeCentres(Vec3 offset) {
        std::vector<Vec3> cells;
        for (int i = 0; i < 5; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 5; ++k) cells.push_back(Vec3{i + 0.5f, j - 2.5f, k + 0.5f} + offset);
        return cells;
    }
    explicit WallBlock(Vec3 offset = Vec3{0.0f, 0.0f, 0.0f})
        : offset(offset), store(test::storeOfPoints(Backend::Cpu, latticeCentres(offset))),
          grid(Backend::Cpu, Vec3{-2.0f, -5.0f, -2.0f} + offset, Vec3{7.0f, 3.0f, 7.0f} + offset, 1.5f) {
        grid.sortAndBuild(store);
        grid.markCellsTouchedByCubes(store, 0.5f, touched);
    }
    BoundaryView view(bool withFlags) const {
        BoundaryView walls{};
        walls.position = store.get<Vec3>(field::position);
        walls.grid = grid.view();
        walls.nearWall = withFlags ? touched.data() : nullptr;
        walls.count = store.size();
        return walls;
    }
};

Moved afterGuard(Vec3 x, Vec3 v) {
    static const WallBlock block;
    keepOutOfWalls(0, &x, &v, block.view(false), 1.0f);
    return Moved{x, v};
}

bool same(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

void checkClose(Vec3 got, Vec3 want) {
    CHECK(got.x == Approx(want.x).margin(1e-6));
    CHECK(got.y == Approx(want.y).margin(1e-6));
    CHECK(got.z == Approx(want.z).margin(1e-6));
}

}  // namespace

TEST_CASE("a centre inside a wall leaves through its cell's nearest open face", "[unit][wall]") {
    // Under the top face: up onto it, the downward velocity gone, the tangential kept.
    Moved m = afterGuard(Vec3{1.3f, -0.1f, 2.6f}, Vec3{0.5f, -2.0f, 0.3f});
    checkClose(m.x, Vec3{1.3f, 1e-4f, 2.6f});
    checkClose(m.v, Vec3{0.5f, 0.0f, 0.3f});
    // Moving out already: the velocity is kept.
    m = afterGuard(Vec3{1.3f, -0.1f, 2.6f}, Vec3{0.0f, 1.0f, 0.0f});
    checkClose(m.v, Vec3{0.0f, 1.0f, 0.0f});
    // Just inside the side face, deep under the top: out through the side.
    m = afterGuard(Vec3{0.05f, -0.7f, 1.5f}, Vec3{2.0f, -1.0f, 0.0f});
    checkClose(m.x, Vec3{-1e-4f, -0.7f, 1.5f});
    checkClose(m.v, Vec3{0.0f, -1.0f, 0.0f});
    // In an edge cell nearer the top than the side: up.
    m = afterGuard(Vec3{0.05f, -0.03f, 0.5f}, Vec3{0.0f, 0.0f, 0.0f});
    checkClose(m.x, Vec3{0.05f, 1e-4f, 0.5f});
    // Under a face covered by the next cell (y = -1 between layers): not out that way.
    m = afterGuard(Vec3{2.5f, -1.02f, 4.9f}, Vec3{0.0f, 0.0f, 0.0f});
    checkClose(m.x, Vec3{2.5f, -1.02f, 5.0f + 1e-4f});
}

TEST_CASE("a centre outside the walls, or deep inside them, is left alone", "[unit][wall]") {
    Moved m = afterGuard(Vec3{1.0f, 0.2f, 1.0f}, Vec3{0.0f, -3.0f, 0.0f});
    checkClose(m.x, Vec3{1.0f, 0.2f, 1.0f});
    checkClose(m.v, Vec3{0.0f, -3.0f, 0.0f});
    // The cell at (2.5, -1.5, 2.5) has all six faces covered.
    m = afterGuard(Vec3{2.4f, -1.5f, 2.6f}, Vec3{0.0f, -3.0f, 0.0f});
    checkClose(m.x, Vec3{2.4f, -1.5f, 2.6f});
    checkClose(m.v, Vec3{0.0f, -3.0f, 0.0f});
}

TEST_CASE("the cells the walls touch hold every centre that the walls move", "[unit][wall]") {
    // With the flags, centres in unmarked cells skip the search: the same result for points
    // inside, near and outside the block, and beyond the grid (clamped into its border cells);
    // also far from the origin, where cellOf's rounding is coarse (1e3 m: float steps of 6e-5).
    for (const Vec3 offset : {Vec3{0.0f, 0.0f, 0.0f}, Vec3{1000.0f, -700.0f, 1300.0f}}) {
        const WallBlock block(offset);
        std::mt19937 random(7);
        std::uniform_real_distribution<float> ux(-3.0f, 8.0f), uy(-6.0f, 4.0f);
        int moved = 0;
        for (int n = 0; n < 20000; ++n) {
            const Vec3 x0 = Vec3{ux(random), uy(random), ux(random)} + offset, v0{1.0f, -1.0f, 0.5f};
            Vec3 x = x0, v = v0, xf = x0, vf = v0;
            keepOutOfWalls(0, &x, &v, block.view(false), 1.0f);
            keepOutOfWalls(0, &xf, &vf, block.view(true), 1.0f);
            moved += !same(x, x0);
            REQUIRE(same(xf, x));
            REQUIRE(same(vf, v));
        }
        CHECK(moved > 800);  // the block is 75 of the 1,210 cubic units sampled, 66 of them movable: ~1,090
        // Cells far from the block are not marked: the flags skip work.
        const std::vector<uint8_t> flags = block.touched.download();
        const long long marked = std::count(flags.begin(), flags.end(), uint8_t(1));
        CHECK(marked > 0);
        CHECK(marked < block.grid.cellCount() / 2);
    }
}

TEST_CASE("a solid's Coulomb limit counts the walls' push that already resists the sliding", "[unit][wall]") {
    // Sliding along +x at 1 m/s on a floor pressing up with 10 m/s^2, mu = 0.3: a limit of 3.
    const Vec3 normal{0.0f, 10.0f, 0.0f}, v{1.0f, 0.0f, 0.0f};
    const float mu = 0.3f, dt = 1e-4f;
    // The push straight up: the whole limit, against the motion.
    CHECK(wallFriction(normal, v, mu, dt, normal).x == Approx(-3.0f));
    // A push that already resists by 1 leaves 2 to add; one that drives leaves the limit whole.
    CHECK(wallFriction(normal, v, mu, dt, normal + Vec3{-1.0f, 0.0f, 0.0f}).x == Approx(-2.0f));
    CHECK(wallFriction(normal, v, mu, dt, normal + Vec3{1.0f, 0.0f, 0.0f}).x == Approx(-3.0f));
    // A push that resists by more than the limit adds nothing; across the motion it does not count.
    CHECK(wallFriction(normal, v, mu, dt, normal + Vec3{-4.0f, 0.0f, 0.0f}).x == 0.0f);
    CHECK(wallFriction(normal, v, mu, dt, normal + Vec3{0.0f, 0.0f, 5.0f}).x == Approx(-3.0f));
    // Never more than stops the particle in one step.
    CHECK(wallFriction(normal, Vec3{1e-4f, 0.0f, 0.0f}, mu, dt, normal).x == Approx(-1.0f));
}
