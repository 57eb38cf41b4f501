// Dam break against Martin & Moyce (1952), n^2 = 2 (column height 2a, width a): surge-front
// position Z = x / a against T = t sqrt(2 g / a). Data: their figure 3, a = 2.25 in, as
// tabulated in the PySPH examples (db_exp_data.py). The scene is configs/dam_break.json
// (a = 0.1 m, free-slip walls, a thin slab 10 particles deep) at its own spacing a / 20.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("dam break front follows Martin & Moyce 1952 within 10 % RMS", "[validation][dam_break]") {
    // (T, Z) from the experiment, up to Z = 5, inside the 6a long tank.
    const double data[][2] = {{0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292}, {2.547, 2.995},
                              {3.345, 4.134}, {4.034, 4.944}};
    const Scene scene = test::loadConfig("dam_break.json");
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
        WARN("T = " << point[0] << "  Z sim = " << Z << "  Z exp = " << point[1] << "  rel err = " << rel);
    }
    const double rms = std::sqrt(sumSq / (sizeof data / sizeof data[0]));
    WARN("RMS relative error " << rms);
    CHECK(rms < 0.10);
}
