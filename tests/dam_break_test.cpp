// Dam break against Martin & Moyce (1952), n^2 = 2 (column height 2a, width a): surge-front
// position Z = x / a against T = t sqrt(2 g / a). Data: their figure 3, a = 2.25 in, as
// tabulated in the PySPH examples (db_exp_data.py). The scene is configs/dam_break.json: a =
// 0.1 m at a / 20 (CI-sized: a / 16), a slab 10 (8) particles deep between free-slip side
// walls, released from its hydrostatic state, on a floor with wall friction (artificial
// viscosity 1 against the floor), as the experiment's floor was a real no-slip surface. With a
// free-slip floor the front runs 15 % RMS ahead of the data; part of the remaining lead at early
// times is the experiment's own release (the column was freed by lifting a gate), which no
// simulation reproduces.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("dam break front follows Martin & Moyce 1952 within 10 % RMS", "[validation][dam_break]") {
    // (T, Z) from the experiment, up to Z = 5, inside the 6a long tank.
    const double data[][2] = {{0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292}, {2.547, 2.995},
                              {3.345, 4.134}, {4.034, 4.944}};
    // CI-sized at a / 16: the front then runs within 2.5 % of the a / 20 one at every point,
    // well inside the tolerance (README).
    const Scene scene = test::fullValidation() ? test::loadConfig("dam_break.json")
                                               : test::loadConfig("dam_break.json", {"simulation.particle_spacing=0.00625"});
    const double a = scene.sources.at(0).shape.max[0] - scene.sources.at(0).shape.min[0];
    const double g = 9.81, dx = scene.simulation.particleSpacing;
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();

    double sumSq = 0.0;
    for (const auto& point : data) {
        sim.advanceTo(point[0] / std::sqrt(2.0 * g / a));
        double front = 0.0;
        for (const Vec3& p : test::positionsOf(sim)) front = std::max(front, double(p.x));
        // A particle's centre sits half a spacing behind the water's edge.
        const double Z = (front + 0.5 * dx) / a;
        const double rel = (Z - point[1]) / point[1];
        sumSq += rel * rel;
        MMSIM_MEASURED("T = " << point[0] << ": Z = " << Z << " (experiment " << point[1] << ")");
        // No single point may be far off either: the front neither stalls nor runs away.
        CHECK(std::fabs(rel) < 0.2);
    }
    const double rms = std::sqrt(sumSq / (sizeof data / sizeof data[0]));
    MMSIM_MEASURED("RMS relative error of the front position: " << rms << " at spacing " << dx << " m");
    CHECK(rms < 0.10);
    // The water stays in the tank, and on the floor.
    for (const Vec3& p : test::positionsOf(sim)) {
        REQUIRE(p.x > -0.5 * dx);
        REQUIRE(p.x < 0.6 + 0.5 * dx);
        REQUIRE(p.y > -0.5 * dx);
    }
}
