// Solids against walls with the quadratic fit (kernels/solid_operators.h), where the walls are
// members of each particle's fit as a free-slip mirror of the body.
//  - At rest on a frictionless floor, an elastic block under gravity is in uniaxial stress
//    sigma_yy = -rho g (H - y): it shortens and its centre of mass sinks by rho g H^2 / (3 E),
//    with E of the moduli the solver uses (the bulk modulus of its sound speed, which is set by
//    the drop height, and G). Released at its unloaded shape it oscillates about that, so the
//    sag is averaged over some ten periods of its first vertical mode (4 H / c, 28 ms). Before
//    the walls took part in the fit, the walls' SPH push did not balance the fit's traction at
//    the body's lower face, and the block settled 1.2 mm deep, seven times the elastic sag.
//  - Dropped on a corner from 0.15 m, a block must stay out of the floor: every particle's
//    centre above it. It sank through the floor before (a corner 0.03 m deep in a 0.04 m floor).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

namespace {

nlohmann::json blockScene(double bottom, double rotationDegrees, double friction) {
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "block_on_floor",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1},
      "materials": {"block": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3,
                             "stress_operators": "quadratic_fit"}},
      "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.1, -0.04, -0.1], "max": [0.2, 0.0, 0.2]}]
    })");
    j["sources"] = {{{"shape", "box"},
                     {"min", {0.0, bottom, 0.0}},
                     {"max", {0.1, bottom + 0.1, 0.1}},
                     {"material", "block"},
                     {"rotation", {0.0, 0.0, rotationDegrees}}}};
    j["boundaries"][0]["friction"] = friction;
    return j;
}

double meanHeight(const Simulation& sim) {
    double sum = 0.0;
    const std::vector<Vec3> x = test::positionsOf(sim);
    for (const Vec3& p : x) sum += p.y;
    return sum / double(x.size());
}

double lowestHeight(const Simulation& sim) {
    double lowest = 1e30;
    for (const Vec3& p : test::positionsOf(sim)) lowest = std::min(lowest, double(p.y));
    return lowest;
}

}  // namespace

TEST_CASE("an elastic block at rest on the floor sags by its elastic shortening", "[validation][solid][wall]") {
    const double H = 0.1, rho = 1000.0, g = 9.81, dx = 0.01;
    const SimulationSetup setup = buildSetup(parseScene(blockScene(0.0, 0.0, 0.0)), Backend::Cpu);
    // The moduli the solver uses: K = rho0 c0^2 of the equation of state, G of the material.
    const double K = rho * setup.materials[0].soundSpeed * setup.materials[0].soundSpeed;
    const double G = setup.solids[0].shearModulus;
    const double E = 9.0 * K * G / (3.0 * K + G);
    const double expectedSag = rho * g * H * H / (3.0 * E);

    Simulation sim(setup);
    sim.initialize();
    const double start = meanHeight(sim);
    sim.advanceTo(0.05);
    double sagSum = 0.0, lowest = 1e30;
    int samples = 0;
    for (int k = 1; k <= 500; ++k) {  // every 0.5 ms to t = 0.3 s
        sim.advanceTo(0.05 + 0.0005 * k);
        sagSum += start - meanHeight(sim);
        lowest = std::min(lowest, lowestHeight(sim));
        ++samples;
    }
    const double sag = sagSum / samples;
    INFO("mean sag " << sag * 1e3 << " mm against rho g H^2 / (3 E) = " << expectedSag * 1e3 << " mm (E = " << E
                     << " Pa); lowest particle centre " << lowest / dx << " spacings above the floor");
    // Within 10 % (measured 0.8 % low): the lowest layer's stress is read through the fit's
    // mirror, which is first order across the contact; ten periods average the oscillation to
    // a few per cent.
    CHECK(sag == Approx(expectedSag).epsilon(0.10));
    // The lowest layer starts half a spacing above the floor and stays within a tenth of a
    // spacing of that (its own share of the sag is a hundredth).
    CHECK(lowest > 0.4 * dx);
}

TEST_CASE("an elastic block dropped on its edge stays out of the floor and bounces", "[validation][solid][wall]") {
    const double dx = 0.01;
    Simulation sim(buildSetup(parseScene(blockScene(0.15, 20.0, 0.5)), Backend::Cpu));
    sim.initialize();
    double lowest = 1e30, deepestCentre = 1e30, rebound = 0.0;
    for (int k = 1; k <= 60; ++k) {  // every 5 ms to t = 0.3 s: impact at about 0.17 s
        sim.advanceTo(0.005 * k);
        lowest = std::min(lowest, lowestHeight(sim));
        const double centre = meanHeight(sim);
        deepestCentre = std::min(deepestCentre, centre);
        rebound = std::max(rebound, centre - deepestCentre);
    }
    INFO("lowest particle centre " << lowest / dx << " spacings above the floor; the centre of mass rose "
                                   << rebound / dx << " spacings after the impact");
    // Its corner particle's centre stays above the floor's surface (measured 0.75 spacings):
    // a particle's centre in the wall is contact lost.
    CHECK(lowest > 0.25 * dx);
    // Elastic: it bounces (measured: the centre of mass rises 2.2 spacings after the impact).
    CHECK(rebound > dx);
}
