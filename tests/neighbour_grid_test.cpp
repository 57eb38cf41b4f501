// The neighbour grid against brute force, on random and clustered point sets, and on points
// outside the domain (clamped cells). Every backend present is checked the same way.
#include <catch2/catch.hpp>
#include <random>

#include "tests/neighbour_probe.h"

using namespace mmsim;

namespace {

void checkAgainstBruteForce(Backend b, const std::vector<Vec3>& points, Vec3 lo, Vec3 hi, float radius) {
    ParticleStore store = test::storeOfPoints(b, points);
    NeighbourGrid grid(b, lo, hi, radius);
    const test::NeighbourSummary got = test::probeNeighbours(store, grid, radius);
    REQUIRE(got.id.size() == points.size());
    const float r2 = radius * radius;
    int mismatches = 0;
    for (std::size_t k = 0; k < got.id.size(); ++k) {
        const uint32_t i = got.id[k];
        uint32_t c = 0, s = 0, q = 0;
        for (uint32_t j = 0; j < points.size(); ++j) {
            const Vec3 d = points[i] - points[j];
            if (dot(d, d) < r2) {
                ++c;
                s += j;
                q += j * j;
            }
        }
        mismatches += (c != got.count[k] || s != got.idSum[k] || q != got.idSquares[k]);
    }
    CHECK(mismatches == 0);
    // The sort is a permutation: every id once.
    std::vector<uint32_t> ids = got.id;
    std::sort(ids.begin(), ids.end());
    for (uint32_t i = 0; i < ids.size(); ++i) REQUIRE(ids[i] == i);
}

std::vector<Vec3> randomPoints(int n, Vec3 lo, Vec3 hi, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Vec3> p;
    for (int i = 0; i < n; ++i)
        p.push_back(Vec3{lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y), lo.z + u(rng) * (hi.z - lo.z)});
    return p;
}

std::vector<Vec3> clusteredPoints(int n, unsigned seed) {
    // Tight Gaussian clumps (many particles per cell) plus a sparse background.
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 0.02f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<Vec3> p;
    const Vec3 centres[] = {{0.2f, 0.2f, 0.2f}, {0.7f, 0.5f, 0.3f}, {0.5f, 0.9f, 0.8f}};
    for (int i = 0; i < n; ++i) {
        if (i % 10 == 0)
            p.push_back(Vec3{u(rng), u(rng), u(rng)});
        else {
            const Vec3 c = centres[i % 3];
            p.push_back(Vec3{c.x + g(rng), c.y + g(rng), c.z + g(rng)});
        }
    }
    return p;
}

std::vector<Backend> backendsHere() {
    std::vector<Backend> b{Backend::Cpu};
    if (cudaAvailable()) b.push_back(Backend::Cuda);
    return b;
}

}  // namespace

TEST_CASE("neighbour grid matches brute force on random points", "[unit][grid]") {
    for (Backend b : backendsHere()) {
        INFO("backend " << backendName(b));
        checkAgainstBruteForce(b, randomPoints(3000, {0, 0, 0}, {1, 1, 1}, 1), {0, 0, 0}, {1, 1, 1}, 0.07f);
    }
}

TEST_CASE("neighbour grid matches brute force on clustered points", "[unit][grid]") {
    for (Backend b : backendsHere()) {
        INFO("backend " << backendName(b));
        checkAgainstBruteForce(b, clusteredPoints(3000, 2), {0, 0, 0}, {1, 1, 1}, 0.03f);
    }
}

TEST_CASE("neighbour grid stays exact for points outside its domain", "[unit][grid]") {
    for (Backend b : backendsHere()) {
        INFO("backend " << backendName(b));
        // Domain [0.25, 0.75]^3, points in [-0.2, 1.2]^3: most land in clamped border cells.
        checkAgainstBruteForce(b, randomPoints(2000, {-0.2f, -0.2f, -0.2f}, {1.2f, 1.2f, 1.2f}, 3),
                               {0.25f, 0.25f, 0.25f}, {0.75f, 0.75f, 0.75f}, 0.09f);
    }
}

TEST_CASE("Morton keys interleave cell coordinates", "[unit][grid]") {
    GridView g{};
    g.dims = Int3{8, 8, 8};
    CHECK(cellSortKey(g, Int3{1, 0, 0}) == 1u);
    CHECK(cellSortKey(g, Int3{0, 1, 0}) == 2u);
    CHECK(cellSortKey(g, Int3{0, 0, 1}) == 4u);
    CHECK(cellSortKey(g, Int3{3, 3, 3}) == 63u);
    CHECK(cellSortKey(g, Int3{7, 0, 0}) == (1u | 8u | 64u));
}
