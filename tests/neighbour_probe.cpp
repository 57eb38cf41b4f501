#include "tests/neighbour_probe.h"

#include "solver/launch.h"

namespace mmsim::test {

NeighbourSummary probeNeighbours(ParticleStore& store, NeighbourGrid& grid, float radius) {
    grid.sortAndBuild(store);
    const int n = store.size();
    const Backend b = store.backend();
    DeviceArray<uint32_t> count(b, std::size_t(n)), idSum(b, std::size_t(n)), idSquares(b, std::size_t(n));
    const GridView g = grid.view();
    const Vec3* x = store.get<Vec3>(field::position);
    const uint32_t* id = store.get<uint32_t>(field::id);
    uint32_t* c = count.data();
    uint32_t* s = idSum.data();
    uint32_t* q = idSquares.data();
    const float r2 = radius * radius;
    parallelFor(b, "probe_neighbours", n, MM_DEVICE_LAMBDA(int i) {
        uint32_t nc = 0, ns = 0, nq = 0;
        forEachNeighbour(g, x, x[i], r2, [&](uint32_t j, Vec3, float) {
            ++nc;
            ns += id[j];
            nq += id[j] * id[j];
        });
        c[i] = nc;
        s[i] = ns;
        q[i] = nq;
    });
    NeighbourSummary out;
    out.id = store.downloadWords(field::id);
    out.count = count.download();
    out.idSum = idSum.download();
    out.idSquares = idSquares.download();
    return out;
}

}  // namespace mmsim::test
