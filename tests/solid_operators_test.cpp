// The solids' velocity gradient (kernels/solid_operators.h) on a particle lattice: exact for a
// quadratic velocity field at every particle of a block (corners within the gain cap's blend),
// exact for rigid spin with the gain capped everywhere; bounded weights for a particle torn off
// a body and for a sheet one particle thick; and the walls' unilateral contact.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "kernels/solid_operators.h"
#include "tests/neighbour_probe.h"

using namespace mmsim;

namespace {

constexpr float kSpacing = 0.01f;
constexpr float kSmoothingLength = 1.3f * kSpacing;  // h; the kernel's reach is 2h

/// n x n x n particles at kSpacing from the origin.
std::vector<Vec3> latticeBlock(int n) {
    std::vector<Vec3> block;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) block.push_back(kSpacing * Vec3{float(i), float(j), float(k)});
    return block;
}

/// A velocity field with linear and quadratic parts, and its exact gradient (du_a / dx_b).
Vec3 fieldAt(Vec3 x) {
    return Vec3{0.3f * x.y + 20.0f * x.y * x.y, -0.2f * x.x + 15.0f * x.x * x.z, 0.1f * x.z + 10.0f * x.x * x.y};
}
Mat3 gradientAt(Vec3 x) {
    Mat3 g = zeroMat3();
    g.m[0][1] = 0.3f + 40.0f * x.y;
    g.m[1][0] = -0.2f + 15.0f * x.z;
    g.m[1][2] = 15.0f * x.x;
    g.m[2][2] = 0.1f;
    g.m[2][0] = 10.0f * x.y;
    g.m[2][1] = 10.0f * x.x;
    return g;
}

struct Operators {
    std::vector<Vec3> position;
    std::vector<Mat3> gradient;
    std::vector<SolidOperatorRows> rows;
    std::vector<float> waveRate;  // sum_j |w_ij| with a wave speed of 1
};

/// computeSolidOperator at every particle of `points` (one elastic material, no walls, rest
/// density, velocityAt(x) as velocity; by default the field above), on the CPU.
template <typename Field>
Operators operatorsOf(const std::vector<Vec3>& points, Field velocityAt) {
    const int n = int(points.size());
    ParticleStore store = test::storeOfPoints(Backend::Cpu, points);
    const float H = 2.0f * kSmoothingLength;
    NeighbourGrid grid(Backend::Cpu, Vec3{-0.1f, -0.1f, -0.1f}, Vec3{0.3f, 0.1f, 0.1f}, H);
    grid.sortAndBuild(store);

    Operators out;
    out.position = std::vector<Vec3>(std::size_t(n));
    Vec3* x = store.get<Vec3>(field::position);
    Vec3* v = store.get<Vec3>(field::velocity);
    float* mass = store.get<float>(field::mass);
    float* density = store.get<float>(field::density);
    uint32_t* material = store.get<uint32_t>(field::material);
    for (int i = 0; i < n; ++i) {
        v[i] = velocityAt(x[i]);
        density[i] = 1000.0f;
        mass[i] = 1000.0f * kSpacing * kSpacing * kSpacing;
        material[i] = 0;
        out.position[std::size_t(i)] = x[i];
    }
    SolidMaterial solid{};
    solid.model = SolidModel::Elastic;
    solid.quadraticFit = 1;
    solid.waveSpeed = 1.0f;
    std::vector<SymTensor> stress(std::size_t(n), SymTensor{});
    std::vector<float> pressure(std::size_t(n), 0.0f);
    out.gradient.resize(std::size_t(n));
    out.rows.resize(std::size_t(n));
    out.waveRate.resize(std::size_t(n));
    BoundaryView walls{};
    SolidOperatorArgs a{x, v, mass, density, material, &solid, stress.data(), pressure.data(), nullptr, grid.view(), walls,
                        kSpacing, makeKernelParams(H), out.rows.data(), out.gradient.data(), out.waveRate.data()};
    for (int i = 0; i < n; ++i) computeSolidOperator(i, a);
    return out;
}

Operators operatorsOf(const std::vector<Vec3>& points) { return operatorsOf(points, fieldAt); }

/// 7 x 7 x 7 particles centred on the origin: a full neighbourhood at its centre, for reference.
std::vector<Vec3> referenceBlock() {
    std::vector<Vec3> points;
    for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j)
            for (int k = 0; k < 7; ++k) points.push_back(kSpacing * Vec3{float(i - 3), float(j - 3), float(k - 3)});
    return points;
}

/// The index of the particle nearest to x (the grid sorts the store, so indices move).
std::size_t nearest(const Operators& ops, Vec3 x) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < ops.position.size(); ++i)
        if (dot(ops.position[i] - x, ops.position[i] - x) < dot(ops.position[best] - x, ops.position[best] - x))
            best = i;
    return best;
}

float largestDifference(const Mat3& a, const Mat3& b) {
    float d = 0.0f;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) d = std::fmax(d, std::fabs(a.m[r][c] - b.m[r][c]));
    return d;
}

}  // namespace

TEST_CASE("the quadratic fit differentiates a quadratic field exactly, its capped corners within 5 %", "[unit][solid]") {
    const std::vector<Vec3> block = latticeBlock(8);
    const Operators ops = operatorsOf(block);
    float worstCorner = 0.0f, worstElsewhere = 0.0f, largest = 0.0f;
    for (std::size_t i = 0; i < block.size(); ++i) {
        const Vec3 x = ops.position[i];
        const float err = largestDifference(ops.gradient[i], gradientAt(x));
        largest = std::fmax(largest, largestDifference(gradientAt(x), zeroMat3()));
        const bool corner = (x.x < 0.5f * kSpacing || x.x > 6.5f * kSpacing) &&
                            (x.y < 0.5f * kSpacing || x.y > 6.5f * kSpacing) &&
                            (x.z < 0.5f * kSpacing || x.z > 6.5f * kSpacing);
        if (corner) worstCorner = std::fmax(worstCorner, err);
        else worstElsewhere = std::fmax(worstElsewhere, err);
    }
    // Exact but for the ridge on the quadratic terms (1e-3 of their moments), which biases a fit
    // by a few tenths of a per cent of the gradient; a linear fit misses it at the faces by up to
    // h |d2u / dx2|, a sixth of the largest component here. The corners' gain (9.1) is capped
    // at 7.5 by blending in about a third of the linear fit: their error is that share of it.
    INFO("largest error of a gradient component " << worstElsewhere << " 1/s, at corners " << worstCorner
                                                  << ", largest component " << largest << " 1/s");
    CHECK(worstElsewhere < 0.01f * largest);
    CHECK(worstCorner < 0.05f * largest);
}

TEST_CASE("the quadratic fit's gain is capped, and a rigid spin stays exact where it is", "[unit][solid]") {
    const std::vector<Vec3> block = latticeBlock(8);
    // Rigid spin about (1, 2, 3) / sqrt 14 at 10 rad/s: u = omega x x, grad u = [omega]_x.
    const Vec3 w = (10.0f / std::sqrt(14.0f)) * Vec3{1.0f, 2.0f, 3.0f};
    const Operators ops = operatorsOf(
        block, [&](Vec3 x) { return Vec3{w.y * x.z - w.z * x.y, w.z * x.x - w.x * x.z, w.x * x.y - w.y * x.x}; });
    Mat3 spin = zeroMat3();
    spin.m[0][1] = -w.z, spin.m[0][2] = w.y, spin.m[1][0] = w.z, spin.m[1][2] = -w.x, spin.m[2][0] = -w.y,
    spin.m[2][1] = w.x;
    float worst = 0.0f, largestGain = 0.0f;
    for (std::size_t i = 0; i < block.size(); ++i) {
        worst = std::fmax(worst, largestDifference(ops.gradient[i], spin));
        largestGain = std::fmax(largestGain, kSmoothingLength * ops.waveRate[i]);
    }
    INFO("largest gain h sum |w| " << largestGain << ", largest spin error " << worst << " 1/s");
    CHECK(largestGain < kQuadraticFitGainCap * 1.001f);
    CHECK(largestGain > 0.95f * kQuadraticFitGainCap);  // the corners reach it
    CHECK(worst < 1e-3f * length(w));
}

TEST_CASE("a particle torn off a body gets weights no larger than a full neighbourhood's", "[unit][solid]") {
    // A lattice block for the reference, and far from it a particle with four neighbours, nearly
    // in one plane: too few for nine terms, and too flat for a well-conditioned linear fit. The
    // nine-term fit with its ridge took them, with weights nine times a full neighbourhood's
    // (sum 2011 / m against 220 / m); spray particles torn from the elastic jelly at its impact
    // (configs/jelly.json at 4 mm) went into a step-to-step oscillation with such weights.
    std::vector<Vec3> points = referenceBlock();
    const Vec3 torn{0.2f, 0.0f, 0.0f};
    const Vec3 offsets[] = {{1, 0, 0}, {0, 1, 0}, {1, 1, 0.15f}, {-1, 0.2f, -0.1f}};  // in spacings
    points.push_back(torn);
    for (Vec3 d : offsets) points.push_back(torn + kSpacing * d);
    const Operators ops = operatorsOf(points);
    const float full = ops.waveRate[nearest(ops, Vec3{0.0f, 0.0f, 0.0f})];
    const float sparse = ops.waveRate[nearest(ops, torn)];
    const Mat3 sparseGradient = ops.gradient[nearest(ops, torn)];
    INFO("sum_j |w_ij|: full neighbourhood " << full << " 1/m, torn-off particle " << sparse << " 1/m");
    REQUIRE(full > 0.0f);
    CHECK(sparse > 0.0f);
    CHECK(sparse < full);
    // Its gradient is bounded by the field's (under-read, as where neighbours are missing).
    CHECK(largestDifference(sparseGradient, zeroMat3()) < 2.0f * largestDifference(gradientAt(torn), zeroMat3()));
}

TEST_CASE("a sheet too flat for the linear fit gets weights no larger than a full neighbourhood's", "[unit][solid]") {
    // A splash's rim: a single layer of particles, 7 x 7, off its plane by +-0.05 spacings in a
    // checkerboard. Each has 12 or more neighbours, enough for nine terms, and the ridge keeps
    // the quadratic pivots up, but the normal's linear moment is (0.05 / 1.3)^2 of a full one's:
    // the fit took it with weights 6.5 times a full neighbourhood's (sum 1430 / m against 220 / m).
    std::vector<Vec3> points = referenceBlock();
    const Vec3 sheet{0.2f, 0.0f, 0.0f};
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            points.push_back(sheet + kSpacing * Vec3{float(i), float(j), ((i + j) % 2 ? 0.05f : -0.05f)});
    const Operators ops = operatorsOf(points);
    const float full = ops.waveRate[nearest(ops, Vec3{0.0f, 0.0f, 0.0f})];
    const float centre = ops.waveRate[nearest(ops, sheet)];
    INFO("sum_j |w_ij|: full neighbourhood " << full << " 1/m, sheet's centre " << centre << " 1/m");
    REQUIRE(full > 0.0f);
    CHECK(centre > 0.0f);
    CHECK(centre < full);
}

TEST_CASE("walls are in a solid particle's fit while it approaches them or presses on them", "[unit][solid]") {
    const Vec3 up{0.0f, 3.0f, 0.0f};  // the wall normal, from the floor towards the particle
    const SymTensor none{};
    CHECK(wallsInFit(Vec3{0.0f, -0.1f, 0.0f}, up, none, 0.0f));       // approaching
    CHECK(wallsInFit(Vec3{0.0f, 0.1f, 0.0f}, up, none, 100.0f));      // leaving, still compressed
    CHECK_FALSE(wallsInFit(Vec3{0.0f, 0.1f, 0.0f}, up, none, -100.0f));  // leaving in tension
    SymTensor pull{};
    pull.yy = 300.0f;  // deviatoric tension along the normal beats a pressure of 100 Pa
    CHECK_FALSE(wallsInFit(Vec3{1.0f, 0.0f, 0.0f}, up, pull, 100.0f));
    SymTensor shear{};
    shear.xz = 1e4f;  // a shear stress on other planes does not press on the wall
    CHECK(wallsInFit(Vec3{1.0f, 0.0f, 0.0f}, up, shear, 100.0f));
    CHECK_FALSE(wallsInFit(Vec3{0.0f, -1.0f, 0.0f}, Vec3{0.0f, 0.0f, 0.0f}, none, 100.0f));  // no wall
}
