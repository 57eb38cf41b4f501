// Solids against walls with the quadratic fit (kernels/solid_operators.h), where the walls are
// members of each particle's fit as a free-slip mirror of the body.
//  - At rest on a frictionless floor, an elastic block under gravity is in uniaxial stress
//    sigma_yy = -rho g (H - y): it shortens and its centre of mass sinks by rho g H^2 / (3 E),
//    with E of the moduli the solver uses (the bulk modulus of its sound speed, which is set by
//    the drop height, and G). Released at its unloaded shape it oscillates about that, so the
//    sag is averaged over some ten periods of its first vertical mode (4 H / c, 28 ms; CI-sized:
//    four).
//  - Dropped on an edge from 0.15 m, a block must stay out of the floor: every particle's
//    centre above it.
//  - Sliding along the floor at 1 m/s, a block decelerates at mu g under Coulomb friction and
//    keeps its speed on a frictionless floor: the wall does not shear it. Both sets of
//    operators are held to it.
//  - Thrown onto the floor at 20 m/s, a cube on either set of operators keeps every centre
//    out of it and gains no energy.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

namespace {

nlohmann::json blockScene(double bottom, double rotationDegrees, double friction,
                          const std::string& operators = "quadratic_fit") {
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "block_on_floor",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1},
      "materials": {"block": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3}},
      "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.1, -0.04, -0.1], "max": [0.4, 0.0, 0.2]}]
    })");
    j["materials"]["block"]["stress_operators"] = operators;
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

/// Mean velocity along x of all particles.
double meanSpeedX(const Simulation& sim) {
    const std::vector<float> u = sim.particles().downloadFloats(field::velocity);
    double sum = 0.0;
    for (std::size_t i = 0; i < u.size(); i += 3) sum += u[i];
    return sum / double(u.size() / 3);
}

/// The lowest centre over the floor (|x|, |z| < reach); spray that left over its edge falls.
double lowestHeight(const Simulation& sim, double reach = 1e30) {
    double lowest = 1e30;
    for (const Vec3& p : test::positionsOf(sim))
        if (std::fabs(p.x) < reach && std::fabs(p.z) < reach) lowest = std::min(lowest, double(p.y));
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
    // Every 0.5 ms to t = 0.3 s; CI-sized to 0.162 s, four periods.
    const int sampled = test::ciOrFull(224, 500);
    for (int k = 1; k <= sampled; ++k) {
        sim.advanceTo(0.05 + 0.0005 * k);
        sagSum += start - meanHeight(sim);
        lowest = std::min(lowest, lowestHeight(sim));
        ++samples;
    }
    const double sag = sagSum / samples;
    MMSIM_MEASURED("mean sag " << sag * 1e3 << " mm against rho g H^2 / (3 E) = " << expectedSag * 1e3 << " mm (E = " << E
                     << " Pa); lowest particle centre " << lowest / dx << " spacings above the floor");
    // Within 10 % (measured 1.6 % high; 2.7 % over the CI-sized four periods): the lowest
    // layer's stress is read through the fit's mirror, which is first order across the contact;
    // the periods average the oscillation to a few per cent.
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
    MMSIM_MEASURED("lowest particle centre " << lowest / dx << " spacings above the floor; the centre of mass rose "
                                   << rebound / dx << " spacings after the impact");
    // Its corner particle's centre stays above the floor's surface (measured 0.43 spacings):
    // a particle's centre in the wall is contact lost.
    CHECK(lowest > 0.25 * dx);
    // Elastic: it bounces (measured: the centre of mass rises 2.4 spacings after the impact).
    CHECK(rebound > dx);
}

TEST_CASE("a block sliding on the floor decelerates at mu g, and not at all without friction", "[validation][solid][wall]") {
    // Released at 1 m/s: with mu = 0.3 it slows by mu g t = 0.29 m/s in 0.1 s (it stops at 0.34 s).
    const double g = 9.81, t = 0.1, v0 = 1.0;
    for (const char* operators : {"quadratic_fit", "sph"}) {
        for (double mu : {0.0, 0.3}) {
            nlohmann::json j = blockScene(0.0, 0.0, mu, operators);
            j["sources"][0]["velocity"] = {v0, 0.0, 0.0};
            Simulation sim(buildSetup(parseScene(j), Backend::Cpu));
            sim.initialize();
            sim.advanceTo(t);
            const double slowed = v0 - meanSpeedX(sim), expected = mu * g * t;
            MMSIM_MEASURED(operators << ", mu = " << mu << ": slowed by " << slowed << " m/s in " << t << " s against mu g t = "
                           << expected);
            // Without friction: within 0.01 m/s (measured 3e-4 and 6e-4). With it, within 10 %
            // (the normal force breathes with the block's vertical oscillation from its release):
            // the quadratic fit -0.6 %, the SPH sums +2.2 %. The SPH sums were +18 % while the
            // walls' push that already resisted the sliding came on top of Coulomb's limit
            // (wallFriction), and +29 % while the limit took the walls' whole push.
            CHECK(std::fabs(slowed - expected) < std::max(0.1 * expected, 0.01));
        }
    }
}

TEST_CASE("an elastic cube thrown onto the floor at 20 m/s keeps every centre out of it", "[validation][solid][wall]") {
    // The stability sweep's impact case (scripts/stability_sweep.sh). On `sph` at 20 m/s the
    // walls' pressure alone let centres 0.64 spacings into the floor; the walls' cells now keep
    // them out (keepOutOfWalls, kernels/walls.h). On the fit the splash's rim, a sheet too flat
    // for the linear fit, took the quadratic one's unbounded weights and blew up at t = 0.006 s
    // (10 m/s: 0.016 s); it takes the uncorrected weights now (kernels/solid_operators.h). The
    // fit's cube splashes: some 450 of its 1,000 particles leave over the floor's edge at up
    // to 20 m/s (README, Solids), where `sph` holds it together.
    for (const char* operators : {"sph", "quadratic_fit"}) {
        nlohmann::json j = nlohmann::json::parse(R"({
          "name": "thrown_cube",
          "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 5},
          "materials": {"body": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e5, "poisson_ratio": 0.3}},
          "sources": [{"shape": "box", "min": [-0.05, 0.01, -0.05], "max": [0.05, 0.11, 0.05], "material": "body",
                       "velocity": [0, -20, 0]}],
          "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.15, -0.03, -0.15], "max": [0.15, 0, 0.15],
                          "friction": 0.3}]
        })");
        j["materials"]["body"]["stress_operators"] = operators;
        Simulation sim(buildSetup(parseScene(j), Backend::Cpu));
        sim.initialize();
        const double start = sim.energy().total();
        double lowest = 1e30, most = start;
        int lowestAt = 0, mostAt = 0;
        // Every millisecond to t = 25 ms, through the impact: the failures above came by 16 ms,
        // and by 25 ms the body has given up 80 % (sph) and 92 % (fit) of its energy.
        for (int k = 1; k <= 25; ++k) {
            REQUIRE_NOTHROW(sim.advanceTo(0.001 * k));
            const double y = lowestHeight(sim, 0.15), e = sim.energy().total();
            if (y < lowest) lowest = y, lowestAt = k;
            if (e > most) most = e, mostAt = k;
        }
        MMSIM_MEASURED(operators << ": lowest centre " << lowest << " m at " << lowestAt << " ms; largest energy " << most
                                 << " J at " << mostAt << " ms, of " << start << " J at the start; " << sim.stats().steps << " steps");
        CHECK(lowest >= 0.0);
        // The impact takes energy and the walls do no work: never more than at the start (to
        // 1e-3, the float sums of some 1,000 particles' energies).
        CHECK(most <= start * (1.0 + 1e-3));
    }
}

TEST_CASE("the elastic jelly at 4 mm survives its corner impact with artificial stress", "[.slow][solid][wall]") {
    // configs/jelly.json's elastic jelly alone on the `sph` operators, with the artificial
    // stress its comment leaves off. At the impact, pairs in tension close in and the f^4 weighing stiffens the body by
    // 1 + eps f^4: on the sound speed's step alone it stopped at t = 0.249 s (density
    // exploded); the time step now follows that stiffness (README, Solids). 10 min on 2 threads:
    // hidden from the default suite, run it with `mmsim_tests "[.slow]"`.
    const Scene scene = test::loadConfig(
        "jelly.json", {R"(sources=[{"shape": "box", "min": [0.05, 0.15, 0.05], "max": [0.15, 0.25, 0.15],
                                    "material": "elastic_jelly", "rotation": [0, 0, 20]}])",
                       "materials.elastic_jelly.artificial_stress=0.3", "materials.elastic_jelly.stress_operators=sph"});
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
    REQUIRE_NOTHROW(sim.advanceTo(0.3));
    const double risen = lowestHeight(sim);
    REQUIRE_NOTHROW(sim.advanceTo(0.35));
    MMSIM_MEASURED("lowest centre " << risen * 1e3 << " mm up at t = 0.3 s; " << sim.stats().steps << " steps to 0.35 s");
    // It rebounds whole: at t = 0.3 s every centre is more than 10 spacings up (measured 61 mm,
    // as with half the time step everywhere).
    CHECK(risen > 0.04);
}

namespace {
/// configs/jelly.json's elastic jelly alone at 8 mm, on the operators given, run to time t;
/// returns its largest compression rho / rho0 - 1.
double elasticJellyLandings(const char* operators, double t) {
    const Scene scene = test::loadConfig(
        "jelly.json", {R"(sources=[{"shape": "box", "min": [0.05, 0.15, 0.05], "max": [0.15, 0.25, 0.15],
                                    "material": "elastic_jelly", "rotation": [0, 0, 20]}])",
                       "simulation.particle_spacing=0.008",
                       std::string("materials.elastic_jelly.stress_operators=") + operators});
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
    INFO(operators);
    REQUIRE_NOTHROW(sim.advanceTo(t));
    MMSIM_MEASURED(operators << ": largest compression " << sim.stats().maxCompression << " in " << sim.stats().steps
                             << " steps to t = " << t << " s");
    return sim.stats().maxCompression;
}
}  // namespace

TEST_CASE("the elastic jelly lands on its edge on the fit without its density exploding", "[validation][solid][wall]") {
    // Through the corner impact and the first hops after it. With the walls switched into the
    // fit whole at 1.25 spacings, a particle of the lower edge hovered there, pumped by the push
    // of its stress appearing and vanishing, and the run stopped with exit 70 (density past
    // 1.5 rho0) at t = 0.48 s; with the ramp (kWallContactRamp) it reaches 0.8 s, compressed by
    // 0.25 at its worst (`sph`: 0.30). About 1 min on 2 threads.
    CHECK(elasticJellyLandings("quadratic_fit", 0.55) < 0.35);
}

TEST_CASE("the elastic jelly lands again and again on both operators", "[.slow][solid][wall]") {
    // To t = 0.8 s, the hops after the impact included (2026-12-20: fit 0.25 in 7,251 steps,
    // sph 0.30 in 5,085). The whole scene at its own 4 mm stopped on the fit at 0.325 s on an
    // H200 before the ramp. About 2 min on 2 threads.
    for (const char* operators : {"sph", "quadratic_fit"}) CHECK(elasticJellyLandings(operators, 0.8) < 0.35);
}
