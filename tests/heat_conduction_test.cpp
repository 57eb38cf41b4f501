// Heat conduction (modules/heat_module.cpp, kernels/heat.h) on a bar of two materials at rest,
// with no gravity, so that only temperature evolves. Against the analytic solution of two
// semi-infinite media in contact (Carslaw & Jaeger 1959, section 2.15): the contact temperature
// is the effusivity-weighted mean T_c = (e1 T1 + e2 T2) / (e1 + e2), e = sqrt(k rho c), and on
// each side T = T_c + (T_side - T_c) erf(|x| / (2 sqrt(a t))), a = k / (rho c).
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <nlohmann/json.hpp>

#include "modules/heat_module.h"
#include "tests/study_support.h"

using namespace mmsim;

namespace {

struct Side {
    double density, heatCapacity, conductivity, temperature;
    double effusivity() const { return std::sqrt(conductivity * density * heatCapacity); }
    double diffusivity() const { return conductivity / (density * heatCapacity); }
};

// A bar 0.6 m long and `across` x `across` particles across at rest, `cold` on x < 0, `hot` on
// x > 0 (60 x 14 x 14 particles at the default 1 cm). The diffusivities (near 0.017 m^2/s) are
// chosen so that the fronts spread several spacings in about a hundred steps of the diffusion
// limit.
nlohmann::json barScene(const Side& cold, const Side& hot, double dx = 0.01, int across = 14,
                        const std::string& kernel = "cubic_spline") {
    auto material = [](const Side& s) {
        return nlohmann::json{{"kind", "fluid"}, {"density", s.density}, {"speed_of_sound", 1},
                              {"conductivity", s.conductivity}, {"heat_capacity", s.heatCapacity}};
    };
    nlohmann::json scene = nlohmann::json::parse(R"({
      "name": "heat_bar",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "sources": [
        {"shape": "box", "min": [-0.3, 0, 0], "max": [0, 0.14, 0.14], "material": "cold"},
        {"shape": "box", "min": [0, 0, 0], "max": [0.3, 0.14, 0.14], "material": "hot"}
      ]
    })");
    scene["materials"] = {{"cold", material(cold)}, {"hot", material(hot)}};
    scene["simulation"]["particle_spacing"] = dx;
    scene["simulation"]["kernel"] = kernel;
    for (nlohmann::json& s : scene["sources"]) s["max"][1] = s["max"][2] = across * dx;
    scene["sources"][0]["temperature"] = cold.temperature;
    scene["sources"][1]["temperature"] = hot.temperature;
    return scene;
}

struct BarResult {
    double contactExact = 0.0;  // K
    double worstError = 0.0;    // K, over the bar's core
    double worstAnywhere = 0.0; // K, over the whole bar, its surface layers included
    double rmsError = 0.0;      // K, over the bar's core
    double layerCold = 0.0, layerHot = 0.0;  // K, mean of the particle layers at x = -/+ dx / 2
    double energyChange = 0.0;  // relative change of sum m c T
    double seconds = 0.0;       // wall time of the run
    long particles = 0, steps = 0;
};

BarResult runBar(const Side& cold, const Side& hot, double t, double dx = 0.01, int across = 14,
                 const std::string& kernel = "cubic_spline") {
    const auto start = std::chrono::steady_clock::now();
    const Scene scene = parseScene(barScene(cold, hot, dx, across, kernel));
    Simulation sim(buildSetup(scene, test::backend()));
    sim.initialize();
    auto energy = [&] {
        const std::vector<float> T = sim.particles().downloadFloats(field::temperature);
        const std::vector<float> m = sim.particles().downloadFloats(field::mass);
        const std::vector<uint32_t> mat = sim.particles().downloadWords(field::material);
        double e = 0.0;
        for (std::size_t i = 0; i < T.size(); ++i) e += double(m[i]) * (mat[i] == 0 ? cold : hot).heatCapacity * T[i];
        return e;
    };
    const double e0 = energy();
    sim.advanceTo(t);
    BarResult r;
    r.energyChange = (energy() - e0) / e0;
    const double Tc = (cold.effusivity() * cold.temperature + hot.effusivity() * hot.temperature) /
                      (cold.effusivity() + hot.effusivity());
    r.contactExact = Tc;
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> T = sim.particles().downloadFloats(field::temperature);
    double nearCold = 0.0, nearHot = 0.0;
    int nCold = 0, nHot = 0, cores = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        // The core: within 3 cm of the bar's axis (at 1 cm and 14 across, more than 4 spacings,
        // 1.5 H, from its sides, where every particle has its full neighbourhood).
        const double axis = 0.5 * across * dx;
        const double xi = x[i].x;
        const Side& side = xi < 0 ? cold : hot;
        const double front = 2.0 * std::sqrt(side.diffusivity() * t);
        const double exact = Tc + (side.temperature - Tc) * std::erf(std::fabs(xi) / front);
        r.worstAnywhere = std::max(r.worstAnywhere, std::fabs(T[i] - exact));
        if (std::fabs(x[i].y - axis) > 0.0301 || std::fabs(x[i].z - axis) > 0.0301) continue;
        r.worstError = std::max(r.worstError, std::fabs(T[i] - exact));
        r.rmsError += (T[i] - exact) * (T[i] - exact);
        ++cores;
        if (std::fabs(xi + 0.5 * dx) < 0.01 * dx) nearCold += T[i], ++nCold;
        if (std::fabs(xi - 0.5 * dx) < 0.01 * dx) nearHot += T[i], ++nHot;
    }
    r.layerCold = nearCold / nCold;
    r.layerHot = nearHot / nHot;
    r.rmsError = std::sqrt(r.rmsError / cores);
    r.seconds = test::secondsSince(start);
    r.particles = long(x.size());
    r.steps = long(sim.stats().steps);
    return r;
}

}  // namespace

TEST_CASE("conduction across a jump in conductivity follows the erf solution and the effusivity contact temperature",
          "[validation][heat]") {
    // One diffusivity, 0.0169 m^2/s, on both sides, conductivities 16.9 and 4.225 W/(m K):
    // effusivities 130 and 32.5, contact temperature 320 K. The arithmetic mean of the
    // conductivities would pass 1.6 times the harmonic mean's flux across the interface.
    const Side cold{1000.0, 1.0, 16.9, 300.0}, hot{250.0, 1.0, 4.225, 400.0};
    const std::string kernel = GENERATE(as<std::string>(), "cubic_spline", "wendland_c2");
    INFO("kernel " << kernel);
    const BarResult r = runBar(cold, hot, 0.1, 0.01, 14, kernel);
    // With one diffusivity, the layers at -/+ d read T_c + (T_side - T_c) E with one factor E:
    // two equations that give T_c from the simulation alone.
    const double T1 = cold.temperature, T2 = hot.temperature;
    const double contact = (r.layerHot * T1 - r.layerCold * T2) / (r.layerHot - r.layerCold + T1 - T2);
    WARN("worst error " << r.worstError << " K of a 100 K jump (" << r.worstAnywhere << " K anywhere); contact "
                        << contact << " K against " << r.contactExact << " K; energy change " << r.energyChange);
    // 1 % of the jump in the core (measured 0.59 K): the SPH Laplacian on a lattice of H = 2.6
    // spacings, fronts several kernels wide (README, Heat: measured error, and what an
    // arithmetic mean gives); 1.5 % anywhere (1.18 K, at the bar's edges). Without the
    // Laplacian's scale at the surface (brookshawScale) the outer layer conducted along it at
    // 77 % of the bulk: 2.9 K off (3.1 K on Wendland C2), the core 1.3 K.
    CHECK(r.worstError < 1.0);
    CHECK(r.worstAnywhere < 1.5);
    CHECK(std::fabs(contact - r.contactExact) < 2.0);
    // Heat is exchanged pairwise and antisymmetrically: conserved to float rounding.
    CHECK(std::fabs(r.energyChange) < 1e-6);
    // Error against run time (--full): the same bar, 0.14 m across, and time at 2 cm, 1 cm and
    // 5 mm (7, 14 and 28 particles across). The error converges.
    if (test::fullValidation() && kernel == "cubic_spline") {
        double coarser = 1e30;
        for (const double dx : {0.02, 0.01, 0.005}) {
            const BarResult s = runBar(cold, hot, 0.1, dx, int(std::lround(0.14 / dx)));
            MMSIM_MEASURED("conduction jump at dx = " << dx << " m: worst " << s.worstError << " K, RMS "
                                                      << s.rmsError << " K of 100 K in " << s.seconds
                                                      << " s wall (CPU)");
            CHECK(s.worstError < coarser);
            coarser = s.worstError;
        }
        CHECK(coarser < 1.6);  // the finest rung holds the CI case's bound (measured 0.77 K)
    }
}

TEST_CASE("study: conduction across a jump in conductivity", "[.study]") {
    // The first test's bar, 0.14 m across at every spacing, 4 cm to 5 mm (2.5 mm on a GPU).
    // One CFL factor: the step is dt_max or the diffusion limit, never the CFL's (c0 = 1 m/s).
    const Side cold{1000.0, 1.0, 16.9, 300.0}, hot{250.0, 1.0, 4.225, 400.0};
    for (const double dx : test::studyLadder(0.04)) {
        const BarResult b = runBar(cold, hot, 0.1, dx, int(std::lround(0.14 / dx)));
        test::reportStudy("conduction", "worst |T - erf solution| of a 100 K jump", "K", dx, 0.4,
                          {b.particles, b.steps, b.seconds, b.worstError});
    }
}

TEST_CASE("conduction between materials of different heat capacity follows the erf solution", "[validation][heat]") {
    // One conductivity, heat capacities per volume 1000 and 4000 J/(m^3 K): the hot side
    // diffuses 4 times slower, contact temperature 366.7 K.
    const Side cold{1000.0, 1.0, 16.9, 300.0}, hot{2000.0, 2.0, 16.9, 400.0};
    const BarResult r = runBar(cold, hot, 0.1);
    WARN("worst error " << r.worstError << " K of a 100 K jump; energy change " << r.energyChange);
    CHECK(r.worstError < 1.0);  // as above (measured 0.32 K; 1.30 K before the surface's scale)
    CHECK(std::fabs(r.energyChange) < 1e-6);
}

TEST_CASE("a restored heat state continues bit for bit", "[unit][heat]") {
    // The temperatures of particles and walls are state: saved, restored, and stepped on exactly.
    nlohmann::json d = barScene({1000.0, 1.0, 16.9, 300.0}, {250.0, 1.0, 4.225, 400.0});
    d["boundaries"] = nlohmann::json::parse(
        R"([{"shape": "box", "min": [-0.3, -0.01, 0], "max": [0.3, 0, 0.14], "mode": "solid",
             "temperature": 500, "conductivity": 10}])");
    const Scene scene = parseScene(d);
    Simulation straight(buildSetup(scene, Backend::Cpu)), first(buildSetup(scene, Backend::Cpu)),
        resumed(buildSetup(scene, Backend::Cpu));
    straight.initialize();
    first.initialize();
    resumed.initialize();
    for (int k = 0; k < 20; ++k) straight.step(1e-3f);
    for (int k = 0; k < 10; ++k) first.step(1e-3f);
    resumed.restoreState(first.saveState());
    for (int k = 0; k < 10; ++k) resumed.step(1e-3f);
    CHECK(straight.particles().downloadWords("temperature") == resumed.particles().downloadWords("temperature"));
    CHECK(straight.boundaryParticles().downloadWords("temperature") ==
          resumed.boundaryParticles().downloadWords("temperature"));
    // The wall warmed the bar: heat came in through it.
    const std::vector<float> T = straight.particles().downloadFloats("temperature");
    CHECK(*std::max_element(T.begin(), T.end()) > 400.0f);
}

TEST_CASE("a wall held at a temperature heats a bar as the erf solution says", "[validation][heat]") {
    // The bar's cold half alone, on a wall of three lattice layers held at 400 K with the bar's
    // own conductivity: to the bar the wall is a medium of infinite heat capacity. The held
    // value is each wall particle's own, so the plane held at 400 K is that of the first wall
    // layer's centres, half a spacing behind the wall's face (x = 0.025 m), and from there
    // T = 400 - 100 erf(x / (2 sqrt(a t))). (Measured from the face instead, the bar is 8 K
    // colder at its first layer: the offset is the spacing's, and shrinks with it.)
    nlohmann::json d = barScene({1000.0, 1.0, 16.9, 300.0}, {1000.0, 1.0, 16.9, 300.0});
    d["sources"].erase(1);
    d["materials"].erase("hot");
    d["boundaries"] = nlohmann::json::parse(
        R"([{"shape": "box", "min": [0, 0, 0], "max": [0.03, 0.14, 0.14], "mode": "solid",
             "temperature": 400, "conductivity": 16.9}])");
    d["sources"][0]["min"] = {0.03, 0.0, 0.0};
    d["sources"][0]["max"] = {0.6, 0.14, 0.14};
    const Scene scene = parseScene(d);
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    const double t = 0.1, a = 16.9 / 1000.0;
    sim.advanceTo(t);
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> T = sim.particles().downloadFloats(field::temperature);
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        if (std::fabs(x[i].y - 0.07) > 0.03 || std::fabs(x[i].z - 0.07) > 0.03) continue;
        const double exact = 400.0 - 100.0 * std::erf((x[i].x - 0.025) / (2.0 * std::sqrt(a * t)));
        worst = std::max(worst, std::fabs(T[i] - exact));
    }
    WARN("held wall: worst error " << worst << " K of a 100 K jump");
    // 1 % of the jump: the held plane sits half a spacing behind the face to first order only
    // (measured 0.55 K, 1.9 K before the Laplacian's scale at the surface; an insulated wall,
    // or one at the bar's temperature, is off by tens of K).
    CHECK(worst < 1.0);
}
