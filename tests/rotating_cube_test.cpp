// A rigidly rotating elastic cube (the paper's figure 3). A free cube spun about z at omega
// carries only the centrifugal stress, of order rho omega^2 a^2 (a the half side), steady in the
// frame that turns with it, so its invariants stay put. The Jaumann rate (5) turns each
// particle's stress with the material; without it the stress stays fixed in space while the
// body turns, each quarter turn it pulls along the wrong axis, the error feeds on itself and the
// cube loses its corners faster and its stress grows. Both runs are compared, so the test fails
// if the rotation term is dropped or has the wrong sign.
//
// Hidden ([.]) because the solver does not pass it yet. At edges and corners, where the
// Bonet-Lok correction is refused (kernels/elastoplastic.h), the uncorrected velocity gradient
// reads the rigid spin as a strain rate, and the Jaumann cube ends worse than the one without
// (after one turn: corners 0.89 against 0.95, sqrt J2 up to 2.0 kPa against the centrifugal
// 0.1 kPa). A stiffer cube (E = 40 kPa, 100 kPa at the same spin) explodes at t = 1.05 s and
// 0.53 s. Every operator that turns rigid spin into no strain also makes the cantilever
// (cantilever_test.cpp, 6 particles across, L = 10 h) too slow; its period error, and the
// cube, for each tried variant:
//
//   variant                                           beam period     cube
//   present scheme                                    -4.1 %          fails (above)
//   gradient corrected everywhere, eigenvalues        +30 %           passes; the beam
//     clamped at 0.25                                                 explodes at 8 across
//   rotation removed where refused, D = sym(G - W M)  +34 %           corners 0.89 / 0.87
//   ... scaled by 3 / tr M                            +28 %           passes
//   variational, first order: strain, continuity,     +34, +17, +11 % corners 0.85,
//     and the total stress's force as their adjoint   at 4, 6, 8      sqrt J2 +39 %
//   variational, quadratic moving least squares       +7.6 %          explodes at 1.6 s;
//     (ridge 1e-3 on the quadratic terms)                             passes at CFL 0.15
//   ... ridge 0.1 at edges and corners only           +9.5 %          explodes at 2.3 s
//   ... ridge 0.1 everywhere                          +14 %           only sqrt J2 +41 %
//   ... with the present (non-variational) forces     -               explodes at 0.4 s
//
// The quadratic scheme against the artificial stress epsilon (beam at 8 particles across and
// the default CFL 0.4; cube at CFL 0.15):
//
//   epsilon   beam period   cube
//   0.3       +6.0 %        passes: corners 0.970 against 0.926 without the Jaumann term,
//                           sqrt J2 -3 % over six turns
//   0.2       +5.2 %        holds (corners 0.970, sqrt J2 -18 %); without the Jaumann term its
//                           corners fly out (1.27), which the last check, written for corners
//                           pulled in, misses
//   0.1       +4.6 %        blows up at 1.7 s
//   0         +4.0 %        blows up at 1.4 s
//
// What this shows: the present scheme's 4 % agreement in bending is a cancellation. Its axial
// mode (a clamped bar's quarter wave) runs 14 % slow at 6 across and 11 % at 8: the free
// surfaces under-read the strain. The first-order variational scheme gets the axial mode
// within 3 %, and its bending error does not depend on the slenderness (+22, +17, +16 % at
// L/h = 5, 10, 15), so it is no shear effect. It matches a beam half a spacing thinner than
// its particles, which fits a one-sided neighbourhood differentiating the quadratic bending
// field u_x = -kappa x y as if from inside the surface. The quadratic fit removes most of it.
// Its cube explodes at the default CFL number and passes at 0.15, which points to the
// time step: the one-sided quadratic weights at the surfaces likely stiffen the fastest mode. A
// damping penalty on the part of the velocity that is not linear (hourglass control in rate
// form) does not move the beam's period. The way to pass both tests is therefore the quadratic
// variational operators for solids with a time-step bound that accounts for their weights,
// and an artificial stress that holds the cube under tension without softening the beam past
// the bound.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "solver/stress_module.h"
#include "tests/validation_support.h"

using namespace mmsim;

namespace {

struct CubeState {
    double cornerRatio;  // mean distance of the 8 corner particles from the centre / initial
    double meanJ2;       // mean sqrt(J2) of the deviatoric stress, Pa
    double maxJ2;        // largest sqrt(J2), Pa
};

struct SpinRecord {
    CubeState afterFirstTurn, atEnd;
};

SpinRecord spinCube(bool jaumann, double omega, int turns) {
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "rotating_cube",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"cube": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e4, "poisson_ratio": 0.3}},
      "sources": [{"shape": "box", "min": [-0.05, -0.05, -0.05], "max": [0.05, 0.05, 0.05], "material": "cube"}]
    })");
    j["sources"][0]["angular_velocity"] = {0.0, 0.0, omega};
    SimulationSetup setup = buildSetup(parseScene(j), Backend::Cpu);
    for (SolidMaterial& s : setup.solids) s.jaumann = jaumann ? 1 : 0;
    Simulation sim(setup);
    sim.initialize();

    // The corners: the 8 particles farthest from the centre at the start, followed by id.
    std::vector<uint32_t> corners;
    {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        std::vector<std::size_t> order(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) order[i] = i;
        std::partial_sort(order.begin(), order.begin() + 8, order.end(),
                          [&](std::size_t a, std::size_t b) { return length(x[a]) > length(x[b]); });
        for (int k = 0; k < 8; ++k) corners.push_back(ids[order[k]]);
    }
    auto cornerDistance = [&]() {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        Vec3 centre{};
        for (const Vec3& p : x) centre = centre + p;
        centre = centre * (1.0f / float(x.size()));
        std::vector<double> byId(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) byId[ids[i]] = length(x[i] - centre);
        double sum = 0.0;
        for (uint32_t id : corners) sum += byId[id];
        return sum / double(corners.size());
    };
    const double initialCorner = cornerDistance();
    auto state = [&]() {
        const std::vector<float> s = sim.particles().downloadFloats(field::stress);
        double sum = 0.0, largest = 0.0;
        for (std::size_t i = 0; i + 5 < s.size(); i += 6) {
            const double diag = s[i] * s[i] + s[i + 1] * s[i + 1] + s[i + 2] * s[i + 2];
            const double off = s[i + 3] * s[i + 3] + s[i + 4] * s[i + 4] + s[i + 5] * s[i + 5];
            const double sqrtJ2 = std::sqrt(0.5 * diag + off);
            sum += sqrtJ2;
            largest = std::max(largest, sqrtJ2);
        }
        return CubeState{cornerDistance() / initialCorner, sum / double(s.size() / 6), largest};
    };
    const double period = 2.0 * 3.14159265358979 / omega;
    SpinRecord record{};
    sim.advanceTo(period);
    record.afterFirstTurn = state();
    sim.advanceTo(turns * period);
    record.atEnd = state();
    return record;
}

}  // namespace

TEST_CASE("a rotating elastic cube keeps its corners and stress only with the Jaumann rate", "[.][rotating_cube]") {
    // 10 particles a side, 2 turns a second for 6 turns. Centrifugal stress scale
    // rho omega^2 a^2 = 1000 * (4 pi)^2 * 0.05^2 = 395 Pa, strain about 4 % (E = 10 kPa).
    const double omega = 4.0 * 3.14159265358979;
    const int turns = 6;
    const SpinRecord with = spinCube(true, omega, turns), without = spinCube(false, omega, turns);
    INFO("with Jaumann: corners " << with.atEnd.cornerRatio << ", mean sqrt J2 " << with.afterFirstTurn.meanJ2
                                  << " -> " << with.atEnd.meanJ2 << " Pa, max " << with.atEnd.maxJ2
                                  << " Pa; without: corners " << without.atEnd.cornerRatio << ", mean sqrt J2 "
                                  << without.afterFirstTurn.meanJ2 << " -> " << without.atEnd.meanJ2 << " Pa, max "
                                  << without.atEnd.maxJ2 << " Pa");
    // Invariants kept: the mean sqrt J2 after six turns within 25 % of its value after the
    // first (measured 8 %; it breathes with the cube's radial oscillation), and of the
    // centrifugal scale. Without the rotation term it grows by 75 %.
    CHECK(std::fabs(with.atEnd.meanJ2 / with.afterFirstTurn.meanJ2 - 1.0) < 0.25);
    CHECK(with.atEnd.meanJ2 < 395.0);
    CHECK(without.atEnd.meanJ2 / without.afterFirstTurn.meanJ2 > 1.4);
    CHECK(with.atEnd.maxJ2 < 0.6 * without.atEnd.maxJ2);
    // Corners kept: within 13 % of their distance after six turns at 10 particles a side
    // (measured 10 %: the free-surface error of the stress divergence at a corner, which halves
    // with the spacing: 1.8 % against 4.4 % over three turns at 20 particles a side). Without
    // the rotation term they are lost faster (measured 16.5 %).
    CHECK(with.atEnd.cornerRatio > 0.87);
    CHECK(without.atEnd.cornerRatio < with.atEnd.cornerRatio - 0.03);
}
