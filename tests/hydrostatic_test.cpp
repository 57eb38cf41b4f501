// Hydrostatic tank: water 0.4 m deep at rest in a box, walls of extrapolated pressure. After
// 0.3 s of settling (CI-sized: 0.2 s), each interior particle's pressure averaged over the next
// 0.2 s (CI-sized: 0.11 s), 3.5 (2) periods 4 H / c0 = 56 ms of the column's slowly damped
// acoustic mode, whose amplitude is about 2 % of rho g H, must match rho0 g (H - y) within 2 %
// of rho0 g H; the water must be still, and the free surface must stay where the fill put it.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("hydrostatic tank: pressure is rho g (H - y) within 2 % of rho g H", "[validation][hydrostatic]") {
    const Scene scene = test::loadConfig("hydrostatic_tank.json");
    const ShapeConfig& water = scene.sources.at(0).shape;
    const double H = water.max[1] - water.min[1];
    const double rho0 = scene.materials.at(0).values.number("density"), g = 9.81, dx = scene.simulation.particleSpacing;
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    const double settle = test::ciOrFull(0.2, 0.3), window = test::ciOrFull(0.11, 0.2);
    sim.advanceTo(settle);

    // Time averages per particle (by id: the neighbour sort reorders particles every step).
    const int n = sim.particles().size();
    std::vector<Vec3> x(std::size_t(n), Vec3{0, 0, 0});
    std::vector<double> p(std::size_t(n), 0.0);
    const int samples = int(std::lround(window / 0.005));
    for (int s = 1; s <= samples; ++s) {
        sim.advanceTo(settle + window * s / samples);
        const std::vector<Vec3> xs = test::positionsOf(sim);
        const std::vector<float> ps = sim.particles().downloadFloats(field::pressure);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        for (int k = 0; k < n; ++k) {
            x[ids[std::size_t(k)]] += (1.0f / samples) * xs[std::size_t(k)];
            p[ids[std::size_t(k)]] += ps[std::size_t(k)] / samples;
        }
    }
    const std::vector<float> v = sim.particles().downloadFloats(field::velocity);
    double worst = 0.0, top = 0.0, fastest = 0.0;
    int interior = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        top = std::max(top, double(x[i].y));
        fastest = std::max(fastest, std::sqrt(double(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                                     v[3 * i + 2] * v[3 * i + 2])));
        // Interior: at least three spacings from every wall and from the surface.
        const double m = 3.0 * dx;
        if (x[i].x < water.min[0] + m || x[i].x > water.max[0] - m || x[i].z < water.min[2] + m ||
            x[i].z > water.max[2] - m || x[i].y < water.min[1] + m || x[i].y > water.max[1] - m)
            continue;
        ++interior;
        const double expected = rho0 * g * (H - (x[i].y - water.min[1]));
        worst = std::max(worst, std::fabs(p[i] - expected) / (rho0 * g * H));
    }
    MMSIM_MEASURED("interior particles " << interior << ", worst pressure error " << worst << " of rho g H, fastest "
                               << fastest << " m/s, top particle at " << top << " m");
    REQUIRE(interior > 1000);
    CHECK(worst < 0.02);
    CHECK(fastest < 0.02);  // m/s; free fall over one spacing would be 0.44 m/s
    // The surface stays within a fifth of a spacing of the fill height (its centre half a
    // spacing below): the water is compressed by rho g H / (7 B) ~ 0.3 % at the bottom, not more.
    CHECK(std::fabs(top + 0.5 * dx - water.max[1]) < 0.2 * dx);
}
