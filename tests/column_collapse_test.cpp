// Axisymmetric granular column collapse (configs/sand_column_a0.9.json, the paper's figure 7)
// against the laboratory scaling law of Lube, Huppert, Sparks & Hallworth (2004, J. Fluid Mech.
// 508): (R_inf - R_0) / R_0 = 1.24 a for aspect ratio a = H_0 / R_0 < 1.7.
//
// CI-sized: particle spacing 6 mm (17 particles across the radius, 13k particles) and E = 0.5
// MPa instead of 5 MPa, which cuts the steps threefold; the deposit does not depend on E while
// the elastic strain under the column's weight (0.4 %) stays small. The run-out converges from
// below with resolution (README): the 15 % tolerance holds the 11 % deficit at this size and the
// scatter of Lube's data about the fit; a granular model without friction or return mapping
// spreads far beyond it.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "tests/study_support.h"

using namespace mmsim;

namespace {

struct CollapseResult {
    double runOut = 0.0;  // (R_inf - R_0) / R_0, the front at the 99.5th percentile of radius
    double lowest = 0.0;  // m, the lowest particle centre
    test::StudyRun run;
};

// Runs a column collapse to `until` s.
CollapseResult runCollapse(const Scene& scene, double R0, double until) {
    const auto start = std::chrono::steady_clock::now();
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
    sim.advanceTo(until);
    // The front: the 99.5th percentile of the distance from the axis, so that a few grains
    // thrown ahead do not set it.
    const std::vector<Vec3> x = test::positionsOf(sim);
    std::vector<double> r;
    CollapseResult c;
    c.lowest = 1e30;
    for (const Vec3& p : x) {
        r.push_back(std::hypot(p.x, p.z));
        c.lowest = std::min(c.lowest, double(p.y));
    }
    std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(0.995 * r.size()), r.end());
    c.runOut = (r[std::size_t(0.995 * r.size())] - R0) / R0;
    c.run = {long(x.size()), long(sim.stats().steps), test::secondsSince(start), 0.0};
    return c;
}

}  // namespace

TEST_CASE("granular column a = 0.9 runs out as Lube et al. 2004 within 15 %", "[validation][solid]") {
    const Scene scene = test::loadConfig("sand_column_a0.9.json", {"simulation.particle_spacing=0.006",
                                                                    "materials.dry_sand.youngs_modulus=5e5"});
    const double R0 = 0.1, H0 = 0.09, a = H0 / R0;
    // The front nearly stops by 0.3 s (run-out 1.0015 there, 1.0037 at 0.8 s): CI-sized there;
    // the full run goes on to rest at 0.8 s.
    const CollapseResult c = runCollapse(scene, R0, test::ciOrFull(0.3, 0.8));
    const double law = 1.24 * a;
    MMSIM_MEASURED("run-out " << c.runOut << ", Lube et al. 1.24 a = " << law << ", lowest particle " << c.lowest << " m");
    CHECK(std::fabs(c.runOut - law) / law < 0.15);
    CHECK(c.lowest > 0.0);  // no grain through the floor
}

TEST_CASE("study: granular column collapses against Lube et al. 2004", "[.study]") {
    // Both paper columns at their own E, to 0.8 s (a = 0.9) and 1.2 s (a = 2.0), 16 mm to 2 mm
    // (the scenes' 4 mm is the third rung); Lube's run-out 1.24 a below a = 1.7, 1.6 a^(1/2) above.
    struct Column { const char* name; const char* config; double a, until; };
    for (const Column& col : {Column{"column_a0.9", "sand_column_a0.9.json", 0.9, 0.8},
                              Column{"column_a2.0", "sand_column_a2.0.json", 2.0, 1.2}})
        for (const double dx : test::studyLadder(0.016))
            for (const double cfl : test::studyCfls()) {
                const Scene scene = test::loadConfig(col.config, {"simulation.particle_spacing=" + std::to_string(dx),
                                                                  "simulation.cfl=" + std::to_string(cfl)});
                const double law = col.a < 1.7 ? 1.24 * col.a : 1.6 * std::sqrt(col.a);
                CollapseResult c = runCollapse(scene, 0.1, col.until);
                c.run.error = std::fabs(c.runOut - law) / law;
                test::reportStudy(col.name, "|run-out / Lube et al.'s - 1|", "1", dx, cfl, c.run);
            }
}
