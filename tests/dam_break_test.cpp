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
#include <algorithm>
#include <chrono>
#include <cmath>

#include "tests/study_support.h"

using namespace mmsim;

namespace {

// (T, Z) from the experiment, up to Z = 5, inside the 6a long tank.
const double kMartinMoyce[][2] = {{0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292}, {2.547, 2.995},
                                  {3.345, 4.134}, {4.034, 4.944}};
constexpr int kPoints = sizeof kMartinMoyce / sizeof kMartinMoyce[0];

struct FrontResult {
    double relative[kPoints];  // (Z - Z_experiment) / Z_experiment at each point
    double rms = 0.0;
    bool inTank = true;        // every particle in the tank and on its floor at the end
    test::StudyRun run;
};

FrontResult runDamBreak(const Scene& scene) {
    const auto start = std::chrono::steady_clock::now();
    const double a = scene.sources.at(0).shape.max[0] - scene.sources.at(0).shape.min[0];
    const double g = 9.81, dx = scene.simulation.particleSpacing;
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
    FrontResult r;
    double sumSq = 0.0;
    for (int k = 0; k < kPoints; ++k) {
        sim.advanceTo(kMartinMoyce[k][0] / std::sqrt(2.0 * g / a));
        double front = 0.0;
        for (const Vec3& p : test::positionsOf(sim)) front = std::max(front, double(p.x));
        // A particle's centre sits half a spacing behind the water's edge.
        const double Z = (front + 0.5 * dx) / a;
        r.relative[k] = (Z - kMartinMoyce[k][1]) / kMartinMoyce[k][1];
        sumSq += r.relative[k] * r.relative[k];
    }
    r.rms = std::sqrt(sumSq / kPoints);
    const std::vector<Vec3> x = test::positionsOf(sim);
    for (const Vec3& p : x) r.inTank = r.inTank && p.x > -0.5 * dx && p.x < 0.6 + 0.5 * dx && p.y > -0.5 * dx;
    r.run = {long(x.size()), long(sim.stats().steps), test::secondsSince(start), r.rms};
    return r;
}

}  // namespace

TEST_CASE("dam break front follows Martin & Moyce 1952 within 10 % RMS", "[validation][dam_break]") {
    // CI-sized at a / 16: the front then runs within 2.5 % of the a / 20 one at every point,
    // well inside the tolerance (README).
    const Scene scene = test::fullValidation() ? test::loadConfig("dam_break.json")
                                               : test::loadConfig("dam_break.json", {"simulation.particle_spacing=0.00625"});
    const FrontResult r = runDamBreak(scene);
    for (int k = 0; k < kPoints; ++k) {
        MMSIM_MEASURED("T = " << kMartinMoyce[k][0] << ": Z = " << kMartinMoyce[k][1] * (1.0 + r.relative[k])
                              << " (experiment " << kMartinMoyce[k][1] << ")");
        // No single point may be far off either: the front neither stalls nor runs away.
        CHECK(std::fabs(r.relative[k]) < 0.2);
    }
    MMSIM_MEASURED("RMS relative error of the front position: " << r.rms << " at spacing "
                                                                 << scene.simulation.particleSpacing << " m");
    CHECK(r.rms < 0.10);
    // The water stays in the tank, and on the floor.
    CHECK(r.inTank);
}

TEST_CASE("study: dam break front against Martin & Moyce", "[.study]") {
    // a / 10 to a / 80 (a = 0.1 m) in the scene's 5 cm deep slab, on a floor 3 spacings thick.
    for (const double dx : test::studyLadder(0.01))
        for (const double cfl : test::studyCfls()) {
            const std::string w = std::to_string(3.0 * dx), far = std::to_string(0.6 + 3.0 * dx),
                              deep = std::to_string(0.05 + 3.0 * dx);
            const Scene scene = test::loadConfig(
                "dam_break.json", {"simulation.particle_spacing=" + std::to_string(dx), "simulation.cfl=" + std::to_string(cfl),
                                   "boundaries.1.min=[-" + w + ",-" + w + ",-" + w + "]",
                                   "boundaries.1.max=[" + far + ",0," + deep + "]"});
            test::reportStudy("dam_break", "RMS of (Z - Z_experiment) / Z_experiment over 6 points", "1", dx, cfl,
                              runDamBreak(scene).run);
        }
}
