// Hydrostatic tank: water 0.4 m deep at rest in a box, walls of extrapolated pressure. After
// 0.3 s of settling (CI-sized: 0.2 s), each interior particle's pressure averaged over the next
// 0.2 s (CI-sized: 0.11 s), 3.5 (2) periods 4 H / c0 = 56 ms of the column's slowly damped
// acoustic mode, whose amplitude is about 2 % of rho g H, must match rho0 g (H - y) within 2 %
// of rho0 g H; the water must be still, and the free surface must stay where the fill put it.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "tests/study_support.h"

using namespace mmsim;

namespace {

struct TankResult {
    double worst = 0.0;    // largest |p - rho0 g (H - y)| / (rho0 g H) over the interior
    double fastest = 0.0;  // m/s
    double top = 0.0;      // m, the highest particle centre
    int interior = 0;
    test::StudyRun run;
};

// Settles the tank for `settle` s, then averages each particle's position and pressure over the
// next `window` s, and compares the pressures of the particles at least `margin` from every wall
// and from the surface with rho0 g (H - y).
TankResult runTank(const Scene& scene, double settle, double window, double margin) {
    const auto start = std::chrono::steady_clock::now();
    const ShapeConfig& water = scene.sources.at(0).shape;
    const double H = water.max[1] - water.min[1];
    const double rho0 = scene.materials.at(0).values.number("density"), g = 9.81;
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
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
    TankResult r;
    for (std::size_t i = 0; i < x.size(); ++i) {
        r.top = std::max(r.top, double(x[i].y));
        r.fastest = std::max(r.fastest, std::sqrt(double(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                                         v[3 * i + 2] * v[3 * i + 2])));
        const double m = margin;
        if (x[i].x < water.min[0] + m || x[i].x > water.max[0] - m || x[i].z < water.min[2] + m ||
            x[i].z > water.max[2] - m || x[i].y < water.min[1] + m || x[i].y > water.max[1] - m)
            continue;
        ++r.interior;
        const double expected = rho0 * g * (H - (x[i].y - water.min[1]));
        r.worst = std::max(r.worst, std::fabs(p[i] - expected) / (rho0 * g * H));
    }
    r.run = {long(n), long(sim.stats().steps), test::secondsSince(start), r.worst};
    return r;
}

}  // namespace

TEST_CASE("hydrostatic tank: pressure is rho g (H - y) within 2 % of rho g H", "[validation][hydrostatic]") {
    // Both smoothing kernels: Wendland C2's lattice gradient is 2.1 % low at H = 2.6 spacings
    // (tests/sph_kernel_test.cpp), which the settled density takes up.
    const std::string kernel = GENERATE(as<std::string>(), "cubic_spline", "wendland_c2");
    INFO("kernel " << kernel);
    const Scene scene = test::loadConfig("hydrostatic_tank.json", {"simulation.kernel=" + kernel});
    const ShapeConfig& water = scene.sources.at(0).shape;
    const double dx = scene.simulation.particleSpacing;
    // Interior: at least three spacings from every wall and from the surface.
    const TankResult r = runTank(scene, test::ciOrFull(0.2, 0.3), test::ciOrFull(0.11, 0.2), 3.0 * dx);
    MMSIM_MEASURED("interior particles " << r.interior << ", worst pressure error " << r.worst << " of rho g H, fastest "
                                         << r.fastest << " m/s, top particle at " << r.top << " m");
    REQUIRE(r.interior > 1000);
    CHECK(r.worst < 0.02);
    CHECK(r.fastest < 0.02);  // m/s; free fall over one spacing would be 0.44 m/s
    // The surface stays within a fifth of a spacing of the fill height (its centre half a
    // spacing below): the water is compressed by rho g H / (7 B) ~ 0.3 % at the bottom, not more.
    CHECK(std::fabs(r.top + 0.5 * dx - water.max[1]) < 0.2 * dx);
}

TEST_CASE("study: hydrostatic tank pressure", "[.study]") {
    // 2 cm to 2.5 mm; the interior is the CI case's at every spacing, 3 cm from the walls.
    for (const double dx : test::studyLadder(0.02))
        for (const double cfl : test::studyCfls()) {
            const Scene scene = test::loadConfig("hydrostatic_tank.json",
                                                 {"simulation.particle_spacing=" + std::to_string(dx),
                                                  "simulation.cfl=" + std::to_string(cfl)});
            const TankResult r = runTank(scene, 0.3, 0.2, 0.03);
            test::reportStudy("hydrostatic", "worst |p - rho g (H - y)| / (rho g H) in the interior", "1", dx, cfl,
                              r.run);
        }
}

namespace {

/// Two liquids of 100 and 1000 kg/m^3 in layers 5 cm deep in a closed tank (the stability
/// sweep's liquids case), `heavyOnTop` or not.
Scene layeredLiquids(bool heavyOnTop) {
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "layers",
      "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 10},
      "materials": {"light": {"kind": "fluid", "density": 100, "artificial_viscosity": 0.1},
                    "heavy": {"kind": "fluid", "density": 1000, "artificial_viscosity": 0.1}},
      "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.1, 0.15, 0.05]}]
    })");
    const char* lower = heavyOnTop ? "light" : "heavy";
    const char* upper = heavyOnTop ? "heavy" : "light";
    j["sources"] = {{{"shape", "box"}, {"min", {0, 0, 0}}, {"max", {0.1, 0.05, 0.05}}, {"material", lower}},
                    {{"shape", "box"}, {"min", {0, 0.05, 0}}, {"max", {0.1, 0.1, 0.05}}, {"material", upper}}};
    return parseScene(j);
}

/// The largest |rho / rho0 - 1| of any particle, each against its own material's rest density.
double largestCompression(const Simulation& sim, const SimulationSetup& setup) {
    const std::vector<float> rho = sim.particles().downloadFloats(field::density);
    const std::vector<uint32_t> material = sim.particles().downloadWords(field::material);
    double worst = 0.0;
    for (std::size_t i = 0; i < rho.size(); ++i)
        worst = std::max(worst, std::fabs(rho[i] / setup.materials[material[i]].restDensity - 1.0));
    return worst;
}

}  // namespace

TEST_CASE("liquids of density ratio 10 share one stiffness: layered either way, each is compressed as little",
          "[validation][hydrostatic]") {
    for (const bool heavyOnTop : {false, true}) {
        const SimulationSetup setup = buildSetup(layeredLiquids(heavyOnTop), Backend::Cpu);
        Simulation sim(setup);
        sim.initialize();
        const double start = sim.energy().total();
        double most = start, compression = 0.0;
        for (int k = 1; k <= 20; ++k) {  // every 10 ms to 0.2 s
            REQUIRE_NOTHROW(sim.advanceTo(0.01 * k));
            most = std::max(most, sim.energy().total());
            compression = std::max(compression, largestCompression(sim, setup));
        }
        MMSIM_MEASURED((heavyOnTop ? "heavy on top" : "light on top") << ": largest compression " << compression
                                                                   << ", largest energy " << most << " J of " << start);
        // The heavy layer loads the light one with rho g h = 490 Pa. With its own c0 = 10 u_max
        // the light liquid takes that at 2 % compression (and the pressure force in m_j p / rho^2
        // made the heavy-on-top case explode at t = 0.044 s); with the heavy one's B, 0.2 %
        // (measured 0.37 and 0.35 %, with the ringing of the release).
        CHECK(compression < 0.01);
        // The walls do no work: the energy never rises above the start (1e-3: float sums).
        CHECK(most <= start + 1e-3 * std::fabs(start));
    }
}
