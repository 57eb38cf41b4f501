// The quadratic fit's hourglass control (addHourglassControl, kernels/solid_operators.h).
//  - On a lattice block with its faces, edges and corners: it leaves every linear velocity
//    field (rigid spin and a stretch) alone, and a quadratic one (bending) inside the block;
//    on random velocities it conserves momentum and only ever takes energy out, its pair term
//    and its stress through the fit's adjoint together.
//  - Its stiffness leaves a block alone that a rigid rotation with a stretch, or a bending,
//    has carried from its rest state; it pulls back a zigzag from it, with momentum and angular
//    momentum exact.
//  - An elastic cube of 5 cm at 4 mm landing flat at 1.63 m/s (the jelly's impact speed):
//    without the damping its particles pair up until its density explodes, 23 ms after the
//    impact; with it none comes within 0.75 spacings of another, and it keeps its bounce.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "kernels/solid_operators.h"
#include "tests/neighbour_probe.h"
#include "tests/validation_support.h"

using namespace mmsim;

namespace {

constexpr float kSpacing = 0.01f;
constexpr float kH = 2.6f * kSpacing;  // the kernel's reach
constexpr float kMass = 1000.0f * kSpacing * kSpacing * kSpacing;

struct Damped {
    std::vector<Vec3> position, velocity, pairTerm, total;  // the damping's accelerations
    std::vector<Mat3> gradient;                              // the fit's
};

constexpr float kXi = 0.3f, kWaveSpeed = 1.0f;

/// The points of an n^3 lattice at kSpacing from the origin.
std::vector<Vec3> latticePoints(int n) {
    std::vector<Vec3> points;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) points.push_back(kSpacing * Vec3{float(i), float(j), float(k)});
    return points;
}

/// Every particle of the store at rest density and mass, of material 0: an elastic body on the
/// fit, wave speed 1 m/s, no stress, its hourglass control off until a test sets it.
SolidMaterial fillElasticBlock(ParticleStore& store) {
    float* mass = store.get<float>(field::mass);
    float* density = store.get<float>(field::density);
    uint32_t* material = store.get<uint32_t>(field::material);
    for (int i = 0; i < store.size(); ++i) {
        mass[i] = kMass;
        density[i] = 1000.0f;
        material[i] = 0;
    }
    SolidMaterial solid{};
    solid.model = SolidModel::Elastic;
    solid.quadraticFit = 1;
    solid.waveSpeed = kWaveSpeed;
    return solid;
}

/// The damping of an elastic block of n^3 particles (xi = 0.3, wave speed 1 m/s, no stress) for
/// the velocities velocityAt(x): its pair term alone, and with its stress through the adjoint.
template <typename Field>
Damped dampingOf(int n, Field velocityAt) {
    const std::vector<Vec3> points = latticePoints(n);
    const int count = int(points.size());
    ParticleStore store = test::storeOfPoints(Backend::Cpu, points);
    NeighbourGrid grid(Backend::Cpu, Vec3{-0.1f, -0.1f, -0.1f}, Vec3{0.2f, 0.2f, 0.2f}, kH);
    grid.sortAndBuild(store);
    Damped out;
    Vec3* x = store.get<Vec3>(field::position);
    Vec3* v = store.get<Vec3>(field::velocity);
    const float* mass = store.get<float>(field::mass);
    const float* density = store.get<float>(field::density);
    const uint32_t* material = store.get<uint32_t>(field::material);
    for (int i = 0; i < count; ++i) v[i] = velocityAt(x[i]);
    SolidMaterial solid = fillElasticBlock(store);
    solid.hourglassControl = kXi;
    const std::size_t size = std::size_t(count);
    std::vector<SymTensor> stress(size, SymTensor{}), artificial(size, SymTensor{});
    std::vector<float> pressure(size, 0.0f), waveRate(size);
    std::vector<Mat3> gradient(size), hourglassStress(size);
    std::vector<SolidOperatorRows> rows(size);
    std::vector<Vec3> acceleration(size, Vec3{0.0f, 0.0f, 0.0f});
    const KernelParams kernel = makeKernelParams(kH);
    SolidOperatorArgs g{x, v, mass, density, material, &solid, stress.data(), pressure.data(), nullptr, grid.view(),
                        BoundaryView{}, kSpacing, kernel, rows.data(), gradient.data(), waveRate.data()};
    for (int i = 0; i < count; ++i) computeSolidOperator(i, g);
    HourglassArgs h{x, v, mass, density, material, &solid, rows.data(), gradient.data(), nullptr, nullptr, grid.view(),
                    kernel, acceleration.data(), hourglassStress.data(), waveRate.data()};
    for (int i = 0; i < count; ++i) addHourglassControl(i, h);
    out.pairTerm = acceleration;
    for (int i = 0; i < count; ++i)
        multiplyStressIntoRows(i, rows.data(), stress.data(), pressure.data(), hourglassStress.data(), material, &solid);
    SolidForceArgs f{x, mass, density, material, &solid, rows.data(), stress.data(), artificial.data(), nullptr,
                     grid.view(), BoundaryView{}, kernel, 1.0f / kernelW(kernel, kSpacing), v, 0.0f,
                     acceleration.data(), nullptr};
    for (int i = 0; i < count; ++i) addSolidStressForce(i, f);
    out.total = acceleration;
    out.position.assign(x, x + count);
    out.velocity.assign(v, v + count);
    out.gradient = gradient;
    return out;
}

double largest(const std::vector<Vec3>& a) {
    double m = 0.0;
    for (const Vec3& q : a) m = std::max(m, double(length(q)));
    return m;
}

/// sum_i m_i u_i . a_i: the rate at which accelerations a do work on the particles.
double power(const Damped& d, const std::vector<Vec3>& a) {
    double p = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) p += double(kMass) * double(dot(d.velocity[i], a[i]));
    return p;
}

/// The damping's dissipation function D = 1/2 sum_pairs m_i c_ij s_ij^2, summed here pair by
/// pair from its definition (kernels/solid_operators.h), at rest density; each pair is met twice.
double dissipation(const Damped& d) {
    const KernelParams kernel = makeKernelParams(kH);
    const double nu = kXi * kWaveSpeed * 0.5 * kH;
    double sum = 0.0;
    for (std::size_t i = 0; i < d.position.size(); ++i)
        for (std::size_t j = 0; j < d.position.size(); ++j) {
            const Vec3 xji = d.position[j] - d.position[i];
            const float r2 = dot(xji, xji);
            if (j == i || !(r2 < kH * kH)) continue;
            const Vec3 e = d.velocity[j] - d.velocity[i] - 0.5f * (mul(d.gradient[i], xji) + mul(d.gradient[j], xji));
            const double s = dot(e, xji) / std::sqrt(double(r2));
            sum += double(kMass) * nu * (double(kMass) / 1000.0) * brookshawWeight(kernel, -1.0f * xji, r2) * s * s;
        }
    return 0.25 * sum;
}

}  // namespace

TEST_CASE("the hourglass damping leaves linear and quadratic velocity fields alone", "[unit][solid]") {
    // The scale: the same damping on a zigzag of the same speed, u = +-1 cm/s by parity.
    const Damped zigzag = dampingOf(6, [](Vec3 x) {
        const int parity = int(std::lround(x.x / kSpacing + x.y / kSpacing + x.z / kSpacing)) % 2;
        return Vec3{0.0f, parity ? 0.01f : -0.01f, 0.0f};
    });
    const double scale = largest(zigzag.total);
    REQUIRE(scale > 0.0);
    // Rigid spin about an axis through the block, with a uniform stretch: every fit is exact
    // for it, the capped corners' too, so no pair has anything to damp.
    const Damped linear = dampingOf(6, [](Vec3 x) {
        const Vec3 r = x - Vec3{0.025f, 0.025f, 0.025f};
        return Vec3{-0.4f * r.y + 0.1f * r.x, 0.4f * r.x, 0.2f * r.z};
    });
    MMSIM_MEASURED("largest damping: zigzag " << scale << " m/s^2, linear field " << largest(linear.total));
    CHECK(largest(linear.total) < 1e-4 * scale);
    // Bending: u_y = k x^2. The mean of two exact gradients reproduces a quadratic field, so
    // the particles whose fits and whose neighbours' fits are all full (two spacings in from
    // every face) are left alone; nearer the faces the fits blend in their linear rows.
    const Damped bent = dampingOf(8, [](Vec3 x) { return Vec3{0.0f, 4.0f * x.x * x.x, 0.0f}; });
    double inner = 0.0;
    for (std::size_t i = 0; i < bent.position.size(); ++i) {
        const Vec3 p = (1.0f / kSpacing) * bent.position[i];
        if (std::min({p.x, p.y, p.z}) > 2.5f && std::max({p.x, p.y, p.z}) < 4.5f)
            inner = std::max(inner, double(length(bent.total[i])));
    }
    CHECK(inner < 1e-3 * scale);
}

TEST_CASE("the hourglass damping conserves momentum and only takes energy out", "[unit][solid]") {
    // Its force is -dD/du: the work it does is -2 D, the dissipation summed pair by pair. The
    // pair term alone, with the fit's gradients held, does not do that work; its stress through
    // the fit's adjoint makes up the difference.
    std::mt19937 random(7);
    std::uniform_real_distribution<float> speed(-0.01f, 0.01f);
    for (int trial = 0; trial < 5; ++trial) {
        std::vector<Vec3> field(216);
        for (Vec3& u : field) u = Vec3{speed(random), speed(random), speed(random)};
        int next = 0;
        const Damped d = dampingOf(6, [&](Vec3) { return field[std::size_t(next++)]; });
        Vec3 momentum{0.0f, 0.0f, 0.0f};
        for (const Vec3& a : d.total) momentum += kMass * a;
        const double total = power(d, d.total), pairOnly = power(d, d.pairTerm), expected = -2.0 * dissipation(d);
        INFO("trial " << trial << ": power " << total << " W (pair term alone " << pairOnly << "), -2 D " << expected);
        CHECK(expected < 0.0);
        CHECK(std::fabs(total / expected - 1.0) < 1e-3);
        CHECK(std::fabs(pairOnly / expected - 1.0) > 1e-2);
        CHECK(length(momentum) < 1e-4 * kMass * largest(d.total));
    }
}

namespace {
constexpr float kShearModulus = 1000.0f, kStiffness = 1.0f;

struct Stiffened {
    std::vector<Vec3> position, reference, acceleration;
    std::vector<Mat3> deformation;  // computeRestGradient's
    std::vector<float> waveRate;
};

/// The stiffness alone (no damping, no velocity) on an n^3 block whose rest state is a lattice X,
/// carried to x = place(X) + offset(X).
template <typename Place, typename Offset>
Stiffened stiffnessOf(int n, Place place, Offset offset) {
    const std::vector<Vec3> rest = latticePoints(n);
    std::vector<Vec3> points;
    for (const Vec3& X : rest) points.push_back(place(X) + offset(X));
    const int count = int(points.size());
    const std::size_t size = std::size_t(count);
    ParticleStore store = test::storeOfPoints(Backend::Cpu, points);
    NeighbourGrid grid(Backend::Cpu, Vec3{-0.2f, -0.2f, -0.2f}, Vec3{0.3f, 0.3f, 0.3f}, kH);
    grid.sortAndBuild(store);
    Vec3* x = store.get<Vec3>(field::position);
    Vec3* v = store.get<Vec3>(field::velocity);
    const uint32_t* id = store.get<uint32_t>(field::id);
    const float* mass = store.get<float>(field::mass);
    const float* density = store.get<float>(field::density);
    const uint32_t* material = store.get<uint32_t>(field::material);
    Stiffened out;
    out.reference.resize(size);
    for (int i = 0; i < count; ++i) {
        v[i] = Vec3{0.0f, 0.0f, 0.0f};
        out.reference[std::size_t(i)] = rest[id[i]];
    }
    SolidMaterial solid = fillElasticBlock(store);
    solid.shearModulus = kShearModulus;
    solid.hourglassStiffness = kStiffness;
    std::vector<SymTensor> stress(size, SymTensor{});
    std::vector<float> pressure(size, 0.0f);
    std::vector<Mat3> gradient(size), hourglassStress(size);
    std::vector<SolidOperatorRows> rows(size);
    std::vector<Vec3> acceleration(size, Vec3{0.0f, 0.0f, 0.0f});
    out.waveRate.assign(size, 0.0f);
    out.deformation.resize(size);
    const KernelParams kernel = makeKernelParams(kH);
    SolidOperatorArgs g{x, v, mass, density, material, &solid, stress.data(), pressure.data(), nullptr, grid.view(),
                        BoundaryView{}, kSpacing, kernel, rows.data(), gradient.data(), out.waveRate.data()};
    for (int i = 0; i < count; ++i) computeSolidOperator(i, g);
    for (float& r : out.waveRate) r = 0.0f;  // the springs' share alone
    RestGradientArgs r{x, out.reference.data(), mass, density, material, &solid, grid.view(), kernel,
                       out.deformation.data()};
    for (int i = 0; i < count; ++i) computeRestGradient(i, r);
    HourglassArgs h{x, v, mass, density, material, &solid, rows.data(), gradient.data(), out.reference.data(),
                    out.deformation.data(), grid.view(), kernel, acceleration.data(), hourglassStress.data(),
                    out.waveRate.data()};
    for (int i = 0; i < count; ++i) addHourglassControl(i, h);
    out.position.assign(x, x + count);
    out.acceleration = acceleration;
    return out;
}

/// Rotation by 0.7 rad about z, with a stretch of 10 % along x before it.
Mat3 rotatedStretch() {
    const float c = std::cos(0.7f), s = std::sin(0.7f);
    Mat3 R = identityMat3(), S = identityMat3();
    R.m[0][0] = c, R.m[0][1] = -s, R.m[1][0] = s, R.m[1][1] = c;
    S.m[0][0] = 1.1f;
    return mul(R, S);
}

/// The parity zigzag of a lattice point, +-1 mm along y: what no gradient sees.
Vec3 zigzagAt(Vec3 X) {
    const int parity = int(std::lround(X.x / kSpacing + X.y / kSpacing + X.z / kSpacing)) % 2;
    return Vec3{0.0f, parity ? 1e-3f : -1e-3f, 0.0f};
}
}  // namespace

TEST_CASE("the hourglass stiffness leaves deformations from the rest state alone and pulls a zigzag back",
          "[unit][solid]") {
    const Mat3 F = rotatedStretch();
    auto affine = [&](Vec3 X) { return mul(F, X); };
    auto none = [](Vec3) { return Vec3{0.0f, 0.0f, 0.0f}; };
    const Stiffened zigzag = stiffnessOf(6, affine, [&](Vec3 X) { return mul(F, zigzagAt(X)); });
    const double scale = largest(zigzag.acceleration);
    REQUIRE(scale > 0.0);
    // Rotated and stretched: the fit reads F at every particle, corners too, and every pair's
    // offset is F X_ji.
    const Stiffened carried = stiffnessOf(6, affine, none);
    double error = 0.0;
    for (const Mat3& Fi : carried.deformation)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) error = std::max(error, double(std::fabs(Fi.m[r][c] - F.m[r][c])));
    // Bent, x = X + (0, 4 X_x^2, 0): inside the block, where every neighbourhood is symmetric,
    // the fit reads a quadratic map exactly, and the mean of two exact gradients is exact
    // along every pair.
    const Stiffened bent = stiffnessOf(8, [](Vec3 X) { return X + Vec3{0.0f, 4.0f * X.x * X.x, 0.0f}; }, none);
    double inner = 0.0;
    for (std::size_t i = 0; i < bent.position.size(); ++i) {
        const Vec3 p = (1.0f / kSpacing) * bent.reference[i];
        if (std::min({p.x, p.y, p.z}) > 2.5f && std::max({p.x, p.y, p.z}) < 4.5f)
            inner = std::max(inner, double(length(bent.acceleration[i])));
    }
    MMSIM_MEASURED("largest stiffness: zigzag of 1 mm " << scale << " m/s^2, rotated and stretched "
                                                        << largest(carried.acceleration) << " (F within " << error
                                                        << "), bent " << inner);
    CHECK(error < 1e-4);
    CHECK(largest(carried.acceleration) < 1e-4 * scale);
    CHECK(inner < 1e-3 * scale);
    // The zigzag is pulled back: its springs do negative work on it, sum m a . d < 0, and as a
    // central pair force they leave momentum and angular momentum alone.
    double work = 0.0;
    Vec3 momentum{0.0f, 0.0f, 0.0f}, angular{0.0f, 0.0f, 0.0f};
    for (std::size_t i = 0; i < zigzag.position.size(); ++i) {
        const Vec3 a = zigzag.acceleration[i], x = zigzag.position[i];
        work += double(dot(a, mul(F, zigzagAt(zigzag.reference[i]))));
        momentum += kMass * a;
        angular += kMass * Vec3{x.y * a.z - x.z * a.y, x.z * a.x - x.x * a.z, x.x * a.y - x.y * a.x};
    }
    CHECK(work < 0.0);
    CHECK(length(momentum) < 1e-5 * kMass * scale * 216);
    CHECK(length(angular) < 1e-6 * kMass * scale * 216);
    // Its springs are in the time step's rate: a few times c_S / dp (c_S = 1 m/s here).
    const double rate = *std::max_element(zigzag.waveRate.begin(), zigzag.waveRate.end());
    MMSIM_MEASURED("the springs' rate " << rate * kSpacing << " c_S / dp");
    CHECK(rate > 1.0 * std::sqrt(kShearModulus / 1000.0) / kSpacing);
    CHECK(rate < 20.0 * std::sqrt(kShearModulus / 1000.0) / kSpacing);
}

namespace {
struct Landing {
    std::string stopped;  // why the run stopped before its end; empty if it did not
    double paired;   // share of particles with a neighbour closer than 0.75 spacings
    double closest;  // the closest pair, in spacings
    double energy;   // J, kinetic + gravitational + elastic at the end
    double initialEnergy;  // J, the same at the start
    long steps;
};

/// configs/jelly.json's elastic jelly from `source` at spacing dp, run to `end`; the share of its
/// particles paired up, its energy and its steps there.
Landing landing(const std::string& source, double dp, double end, const std::vector<std::string>& settings) {
    std::vector<std::string> overrides = {"sources=[" + source + "]",
                                          "simulation.particle_spacing=" + std::to_string(dp),
                                          "materials.elastic_jelly.stress_operators=quadratic_fit"};
    overrides.insert(overrides.end(), settings.begin(), settings.end());
    Simulation sim(buildSetup(test::loadConfig("jelly.json", overrides), test::backend()));
    sim.initialize();
    Landing r{"", 0.0, 1e30, 0.0, sim.energy().total(), 0};
    try {
        sim.advanceTo(end);
    } catch (const std::exception& e) {
        r.stopped = e.what();
        return r;
    }
    r.energy = sim.energy().total();
    r.steps = sim.stats().steps;
    const std::vector<Vec3> x = test::positionsOf(sim);
    for (std::size_t i = 0; i < x.size(); ++i) {
        double nearest = 1e30;
        for (std::size_t j = 0; j < x.size(); ++j)
            if (j != i) nearest = std::min(nearest, double(length(x[i] - x[j])));
        r.closest = std::min(r.closest, nearest / dp);
        if (nearest < 0.75 * dp) r.paired += 1.0 / double(x.size());
    }
    return r;
}

/// A 5 cm cube of it at 4 mm (2,028 particles), its face 15 mm above the floor at 1.63 m/s, the
/// speed of its 0.15 m drop; 50 ms, the impact at 9 ms.
Landing flatLanding(const std::vector<std::string>& settings) {
    return landing(R"({"shape": "box", "min": [0.05, 0.015, 0.05], "max": [0.1, 0.065, 0.1], "material": "elastic_jelly",
                       "velocity": [0, -1.63, 0]})",
                   0.004, 0.05, settings);
}
}  // namespace

TEST_CASE("an elastic cube landing flat on the fit keeps its particles apart with the hourglass damping",
          "[validation][solid]") {
    // 2026-12-21, CPU: without the damping (and the stiffness) the particles pair up after the
    // impact (18.8 % within 0.75 spacings, 4.7 % within 0.5, over a floor of 0.1 m) until, over
    // the scene's floor, the density explodes at the cube's centre at 32 ms; on `sph` 4.4 % (the
    // closest 0.56 spacings); with the damping none, the closest 0.89 (0.93 with the stiffness
    // too, the default). About 40 s on 2 threads.
    const Landing damped = flatLanding({}), undamped = flatLanding({"materials.elastic_jelly.hourglass_control=0",
                                                                   "materials.elastic_jelly.hourglass_stiffness=0"}),
                  sph = flatLanding({"materials.elastic_jelly.stress_operators=sph"});
    MMSIM_MEASURED("at 50 ms: damped " << 100.0 * damped.paired << " % within 0.75 spacings (closest " << damped.closest
                                      << "), " << damped.energy << " J, " << damped.steps << " steps; sph "
                                      << 100.0 * sph.paired << " % (" << sph.closest << "), " << sph.energy << " J, "
                                      << sph.steps << " steps; undamped "
                                      << (undamped.stopped.empty() ? std::to_string(100.0 * undamped.paired) + " %"
                                                                   : "stopped: " + undamped.stopped));
    REQUIRE(damped.stopped.empty());
    REQUIRE(sph.stopped.empty());
    CHECK((!undamped.stopped.empty() || undamped.paired > 0.05));
    CHECK(damped.paired == 0.0);
    CHECK(damped.closest > 0.75);
    // It keeps the bounce: it gains no energy and loses no more than 5 % beyond `sph`'s loss
    // (it keeps 6 % more than `sph` with the stiffness, which takes less out than the
    // damping alone, 2 % less), at no more than 1.5 times its steps.
    CHECK(damped.energy < damped.initialEnergy);
    CHECK(damped.energy > 0.95 * sph.energy);
    CHECK(damped.steps <= 1.5 * sph.steps);
}

TEST_CASE("an elastic jelly landing on its edge on the fit keeps its particles apart with the hourglass stiffness",
          "[validation][solid]") {
    // jelly.json's 10 cm elastic jelly at 8 mm (2,197 particles), turned by its 20 degrees, its
    // lowest edge 14 mm above the floor at 1.63 m/s; 0.15 s, bounced clear of the floor. The
    // damping alone leaves its particles to pair up after the impact, slowly, where the
    // velocities are small; the stiffness holds them. 2026-12-21, CPU: without the stiffness
    // 3.96 % within 0.75 spacings, with it 0.55 % (the lowest edge, pressed in at the impact),
    // none within 0.5, in 1,107 steps against 1,098. About 50 s on 2 threads.
    const std::string edge = R"({"shape": "box", "min": [0.05, 0.035, 0.05], "max": [0.15, 0.135, 0.15],
                                 "material": "elastic_jelly", "rotation": [0, 0, 20], "velocity": [0, -1.63, 0]})";
    const Landing stiff = landing(edge, 0.008, 0.15, {}),
                  damped = landing(edge, 0.008, 0.15, {"materials.elastic_jelly.hourglass_stiffness=0"});
    MMSIM_MEASURED("at 0.15 s: with the stiffness " << 100.0 * stiff.paired << " % within 0.75 spacings (closest "
                                                    << stiff.closest << "), " << stiff.energy << " J, " << stiff.steps
                                                    << " steps; damping alone " << 100.0 * damped.paired << " % ("
                                                    << damped.closest << "), " << damped.energy << " J, "
                                                    << damped.steps << " steps");
    REQUIRE(stiff.stopped.empty());
    REQUIRE(damped.stopped.empty());
    CHECK(damped.paired > 0.02);
    CHECK(stiff.paired < 0.01);
    CHECK(stiff.closest > 0.5);
    // The springs hold shape, not motion: the bounce keeps its energy (within 15 % of the
    // damping alone's, which loses more to the pairs it damps), and the step is the same.
    CHECK(std::fabs(stiff.energy / damped.energy - 1.0) < 0.15);
    CHECK(stiff.steps <= 1.05 * damped.steps);
}
