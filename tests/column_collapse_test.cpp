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
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("granular column a = 0.9 runs out as Lube et al. 2004 within 15 %", "[validation][solid]") {
    const Scene scene = test::loadConfig("sand_column_a0.9.json", {"simulation.particle_spacing=0.006",
                                                                    "materials.dry_sand.youngs_modulus=5e5"});
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    const double R0 = 0.1, H0 = 0.09, a = H0 / R0;
    auto radius = [&]() {
        // The front: the 99.5th percentile of the distance from the axis, so that a few
        // grains thrown ahead do not set it.
        std::vector<double> r;
        for (const Vec3& p : test::positionsOf(sim)) r.push_back(std::hypot(p.x, p.z));
        std::nth_element(r.begin(), r.begin() + std::ptrdiff_t(0.995 * r.size()), r.end());
        return r[std::size_t(0.995 * r.size())];
    };
    // The front stops by 0.3 s (run-out 0.997 at 0.3, 0.4 and 0.5 s): CI-sized there; the full
    // run goes on to rest at 0.8 s.
    sim.advanceTo(test::ciOrFull(0.3, 0.8));
    const double runOut = (radius() - R0) / R0, law = 1.24 * a;
    double lowest = 1e30;
    for (const Vec3& p : test::positionsOf(sim)) lowest = std::min(lowest, double(p.y));
    MMSIM_MEASURED("run-out " << runOut << ", Lube et al. 1.24 a = " << law << ", lowest particle " << lowest << " m");
    CHECK(std::fabs(runOut - law) / law < 0.15);
    CHECK(lowest > 0.0);  // no grain through the floor
}
