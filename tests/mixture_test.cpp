// Mixture properties (paper eq. 23; kernels/mixture.h): particles that start as mixtures
// (a source's `concentration`) take the concentration-weighted density, viscosity, heat
// capacity, conductivity, latent heat and transition temperature of their materials.
#include <catch2/catch.hpp>
#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "io/json_reader.h"
#include "modules/concentration_module.h"
#include "modules/heat_module.h"
#include "modules/phase_change_module.h"
#include "solver/errors.h"
#include "tests/validation_support.h"

using namespace mmsim;
using nlohmann::json;

namespace {

const json kHalfAndHalf = {{"a", 0.5}, {"b", 0.5}};

double meanOf(const std::vector<float>& v) {
    double s = 0.0;
    for (float x : v) s += x;
    return s / double(v.size());
}

}  // namespace

TEST_CASE("a bar of one mixture conducts with the mixture's conductivity and heat capacity", "[validation][mixture]") {
    // Materials a (k 8.45 W/(m K), c 0.5 J/(kg K)) and b (25.35, 1.5), both 1000 kg/m^3. Every
    // particle is half of each, the cold half sampled as a and the hot half as b: one mixture
    // (k 16.9, c 1, diffusivity 0.0169 m^2/s) on both sides, so the contact temperature is the
    // mean, 350 K, and T follows one erf. Had each particle kept its own material's k and c,
    // the effusivities 65 and 195 would put the contact at 375 K.
    json d = json::parse(R"({
      "name": "mixed_bar",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {
        "a": {"kind": "fluid", "density": 1000, "speed_of_sound": 1, "conductivity": 8.45, "heat_capacity": 0.5},
        "b": {"kind": "fluid", "density": 1000, "speed_of_sound": 1, "conductivity": 25.35, "heat_capacity": 1.5}
      },
      "sources": [
        {"shape": "box", "min": [-0.3, 0, 0], "max": [0, 0.14, 0.14], "material": "a", "temperature": 300},
        {"shape": "box", "min": [0, 0, 0], "max": [0.3, 0.14, 0.14], "material": "b", "temperature": 400}
      ]
    })");
    for (json& s : d["sources"]) s["concentration"] = kHalfAndHalf;
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    sim.initialize();
    const double t = 0.1, a = 16.9 / (1000.0 * 1.0), contact = 350.0;
    sim.advanceTo(t);
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> T = sim.particles().downloadFloats(field::temperature);
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        // The core, four spacings from the bar's sides (tests/heat_conduction_test.cpp).
        if (std::fabs(x[i].y - 0.07) > 0.03 || std::fabs(x[i].z - 0.07) > 0.03) continue;
        const double side = x[i].x < 0 ? 300.0 : 400.0;
        const double exact = contact + (side - contact) * std::erf(std::fabs(x[i].x) / (2.0 * std::sqrt(a * t)));
        worst = std::max(worst, std::fabs(T[i] - exact));
    }
    MMSIM_MEASURED("mixed bar: worst error " << worst << " K of a 100 K jump against the mixture's erf");
    // The pure-material bar of heat_conduction_test.cpp keeps within 1 K (measured 0.30 K);
    // own-material constants miss by 25 K at the contact.
    CHECK(worst < 1.0);
}

TEST_CASE("a column of one mixture weighs and rests at the mixture's density", "[validation][mixture]") {
    // Liquids of 1000 and 3000 kg/m^3, half and half: 2000 kg/m^3. The sampled particles are
    // of the light one; their mass must become the mixture's and their rest density too, or the
    // column weighs half as much (the wall pressure says so) or, heavy but at rest density
    // 1000, is compressed twofold and bursts.
    json d = json::parse(R"({
      "name": "mixed_column",
      "simulation": {"particle_spacing": 0.01, "fps": 20, "frames": 1, "dt_max": 5e-4},
      "materials": {
        "a": {"kind": "fluid", "density": 1000, "artificial_viscosity": 0.1},
        "b": {"kind": "fluid", "density": 3000, "artificial_viscosity": 0.1}
      },
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.2, 0.1], "material": "a",
                   "initial_pressure": "hydrostatic"}],
      "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.1, 0.3, 0.1], "open": ["+y"]}]
    })");
    d["sources"][0]["concentration"] = kHalfAndHalf;
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    sim.initialize();
    const std::vector<float> m = sim.particles().downloadFloats(field::mass);
    CHECK(meanOf(m) == Approx(2000.0 * 1e-6).epsilon(1e-5));
    sim.advanceTo(0.2);
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> p = sim.particles().downloadFloats(field::pressure);
    const std::vector<float> rho = sim.particles().downloadFloats(field::density);
    const std::vector<float> v = sim.particles().downloadFloats(field::velocity);
    double fastest = 0.0, deep = 0.0, densest = 0.0;
    int nDeep = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        fastest = std::max(fastest, std::sqrt(double(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                                     v[3 * i + 2] * v[3 * i + 2])));
        densest = std::max(densest, double(rho[i]));
        // Interior particles between 3 and 5 spacings above the floor: rho g (H - y).
        if (x[i].x < 0.03 || x[i].x > 0.07 || x[i].z < 0.03 || x[i].z > 0.07 || x[i].y < 0.03 || x[i].y > 0.05)
            continue;
        deep += p[i] / (2000.0 * 9.81 * (0.2 - x[i].y));
        ++nDeep;
    }
    deep /= nDeep;
    MMSIM_MEASURED("mixed column: pressure at depth " << deep << " of rho_mix g (H - y), densest " << densest
                                                      << " kg/m^3, fastest " << fastest << " m/s");
    // Within 5 %: the hydrostatic tank's acoustic mode is about 2 % of rho g H, and this column
    // is averaged over 20 particles at one instant; the light density would read 0.5.
    CHECK(deep == Approx(1.0).epsilon(0.05));
    CHECK(densest < 2000.0 * 1.01);
    CHECK(fastest < 0.05);
}

TEST_CASE("pure materials move bit for bit as the same materials given one-hot concentrations", "[unit][mixture]") {
    // The fluid loops are compiled twice, for mixtures and for pure materials (mixtureOf,
    // kernels/mixture.h). With every concentration 0 or 1 (and no mobility, so they stay so)
    // the mixtures' blends are exact and both builds must take the same steps: a term the pure
    // build dropped or reads differently shows here. Two liquids of density ratio 3, layered,
    // slosh against the walls and each other.
    json d = json::parse(R"({
      "name": "layers",
      "simulation": {"particle_spacing": 0.01, "fps": 20, "frames": 1},
      "materials": {"light": {"kind": "fluid", "density": 1000, "viscosity": 1e-3},
                    "heavy": {"kind": "fluid", "density": 3000}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.08, 0.04, 0.06], "material": "light"},
                  {"shape": "box", "min": [0, 0.04, 0], "max": [0.05, 0.08, 0.06], "material": "heavy"}],
      "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.1, 0.12, 0.06], "open": ["+y"]}]
    })");
    auto positionsById = [](const Simulation& sim) {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> id = sim.particles().downloadWords(field::id);
        std::vector<Vec3> byId(x.size());
        for (std::size_t k = 0; k < x.size(); ++k) byId[id[k]] = x[k];
        return byId;
    };
    auto run = [&](const json& scene) {
        Simulation sim(buildSetup(parseScene(scene), Backend::Cpu));
        sim.initialize();
        sim.advanceTo(0.05);
        return std::make_pair(positionsById(sim), sim.stats().steps);
    };
    const auto [pure, pureSteps] = run(d);
    d["sources"][0]["concentration"] = {{"light", 1.0}};
    d["sources"][1]["concentration"] = {{"heavy", 1.0}};
    Simulation probe(buildSetup(parseScene(d), Backend::Cpu));
    REQUIRE(probe.particles().has(field::concentration));
    const auto [mixed, mixedSteps] = run(d);
    double farthest = 0.0, moved = 0.0;
    for (std::size_t i = 0; i < pure.size(); ++i) farthest = std::max(farthest, double(length(pure[i] - mixed[i])));
    const std::vector<Vec3> start = positionsById(probe);
    for (std::size_t i = 0; i < start.size(); ++i) moved = std::max(moved, double(length(start[i] - pure[i])));
    MMSIM_MEASURED(pure.size() << " particles, " << pureSteps << " and " << mixedSteps << " steps; moved up to "
                               << moved << " m; the builds apart by " << farthest << " m");
    CHECK(moved > 0.005);  // it sloshes: the comparison is of motion, not of rest
    CHECK(pureSteps == mixedSteps);
    CHECK(farthest == 0.0);
}

TEST_CASE("liquids that mix on a floor stay on it, and each keeps its mass", "[validation][mixture]") {
    // A layer of the light liquid (1000 kg/m^3) on one of the heavy (3000 kg/m^3), mixing
    // across their interface (D = L R T / V_M = 1.4e-3 m^2/s: a few spacings in 0.1 s). Each
    // particle keeps its rest volume while its mass and density follow its mixture's
    // (kernels/cahn_hilliard.h). With masses held, the upper layer's particles that take in
    // the heavy liquid read as dilated, hold no pressure, and sink towards the floor; with
    // masses held and densities rescaled, the volumes m / rho no longer tile the space, and
    // the pressure gradient is misread.
    json d = json::parse(R"({
      "name": "mixing_layers",
      "simulation": {"particle_spacing": 0.01, "fps": 20, "frames": 1, "dt_max": 5e-4},
      "materials": {
        "a": {"kind": "fluid", "density": 1000, "artificial_viscosity": 0.1, "concentration_mobility": 1e-8},
        "b": {"kind": "fluid", "density": 3000, "artificial_viscosity": 0.1, "concentration_mobility": 1e-8}
      },
      "sources": [
        {"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.05, 0.1], "material": "b", "initial_pressure": "hydrostatic"},
        {"shape": "box", "min": [0, 0.05, 0], "max": [0.1, 0.1, 0.1], "material": "a", "initial_pressure": "hydrostatic"}
      ],
      "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.1, 0.2, 0.1], "open": ["+y"]}]
    })");
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    sim.initialize();
    auto masses = [&] {
        const std::vector<float> c = sim.particles().downloadFloats(field::concentration);
        const std::vector<float> m = sim.particles().downloadFloats(field::mass);
        // Volume fractions: material k's mass in particle i is V0_i c_k rho0_k, V0 = m / rho0_mix.
        const double rho0[2] = {1000.0, 3000.0};
        std::array<double, 2> total{0.0, 0.0};
        for (std::size_t i = 0; i < m.size(); ++i) {
            const double V0 = m[i] / (c[2 * i] * rho0[0] + c[2 * i + 1] * rho0[1]);
            for (int k = 0; k < 2; ++k) total[k] += V0 * c[2 * i + k] * rho0[k];
        }
        return total;
    };
    const std::array<double, 2> before = masses();
    sim.advanceTo(0.2);
    const std::array<double, 2> after = masses();
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> c = sim.particles().downloadFloats(field::concentration);
    double lowest = 1.0, fastest = 0.0, mixed = 0.0;
    const std::vector<float> v = sim.particles().downloadFloats(field::velocity);
    for (std::size_t i = 0; i < x.size(); ++i) {
        lowest = std::min(lowest, double(x[i].y));
        fastest = std::max(fastest, std::sqrt(double(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                                     v[3 * i + 2] * v[3 * i + 2])));
        mixed = std::max(mixed, double(std::min(c[2 * i], c[2 * i + 1])));
    }
    const double drift = std::max(std::fabs(after[0] / before[0] - 1.0), std::fabs(after[1] / before[1] - 1.0));
    MMSIM_MEASURED("mixing layers: lowest centre " << lowest << " m, fastest " << fastest << " m/s, most mixed "
                                                   << mixed << ", mass drift " << drift);
    CHECK(mixed > 0.2);              // they did mix
    CHECK(lowest > 0.0025);          // no centre nearer the floor than a quarter spacing
    CHECK(fastest < 0.1);            // m/s; the layers stay at rest
    CHECK(drift < 1e-6);
}

TEST_CASE("a mixture melts at the concentration-weighted transition of its materials", "[validation][mixture]") {
    // Two butters melting at 300 and 320 K with one latent heat: half and half, (25) puts the
    // transition at 1 / (0.5 / 300 + 0.5 / 320) = 309.7 K. Held at 305 K (hot walls, high
    // conductivity) a block of the mixture stays solid, and at 315 K it melts; own-material
    // transitions would melt the 300 K half at 305 K.
    auto block = [](double held) {
        json butter = {{"kind", "plastic"},      {"density", 900},           {"youngs_modulus", 1e5}, {"poisson_ratio", 0.3},
                       {"cohesion", 1e4},        {"conductivity", 100},      {"heat_capacity", 2000},
                       {"phase_mobility", 1e-3}, {"latent_heat", 1000},      {"transition_temperature", 300}};
        json d = json::parse(R"({
          "name": "mixed_melt",
          "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1, "gravity": [0, 0, 0]},
          "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.06, 0.06, 0.06], "material": "a"}]
        })");
        d["materials"]["a"] = butter;
        butter["transition_temperature"] = 320;
        d["materials"]["b"] = butter;
        d["sources"][0]["concentration"] = kHalfAndHalf;
        d["sources"][0]["temperature"] = held;
        Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
        sim.initialize();
        sim.advanceTo(0.05);
        return meanOf(sim.particles().downloadFloats(field::phase));
    };
    const double below = block(305.0), above = block(315.0);
    MMSIM_MEASURED("mixed melt: mean solid fraction " << below << " at 305 K, " << above << " at 315 K");
    CHECK(below > 0.99);
    CHECK(above < 0.5);
}

TEST_CASE("above its transition a solid gives its material to the liquid beside it (the phase part of (25))",
          "[validation][mixture]") {
    // Two blocks of one half-and-half mixture at rest, side by side, held at `held`: the left
    // one sampled as a, a solid (eta = 1) whose material melts at 300 K, the right one as b, a
    // liquid (eta = 0). The phase part of (25), Z_a (T - T_a) / T_a (q(eta) - q(1 - eta)),
    // raises a's potential in the solid above 300 K: a leaves the solid for the liquid; below
    // 300 K it gathers in the solid; without the term nothing moves, the mixture being uniform.
    auto solidShare = [](double held) {
        json d = json::parse(R"({
          "name": "dissolving",
          "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1, "gravity": [0, 0, 0]},
          "materials": {
            "a": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e4, "poisson_ratio": 0.3,
                  "conductivity": 1, "heat_capacity": 1000, "phase_mobility": 0,
                  "transition_temperature": 300, "latent_heat": 0.1, "concentration_mobility": 1e-3,
                  "molar_volume": 2437.4},
            "b": {"kind": "fluid", "density": 1000, "speed_of_sound": 1, "conductivity": 1, "heat_capacity": 1000,
                  "concentration_mobility": 1e-3, "molar_volume": 2437.4}
          },
          "sources": [
            {"shape": "box", "min": [0, 0, 0], "max": [0.06, 0.06, 0.06], "material": "a"},
            {"shape": "box", "min": [0.06, 0, 0], "max": [0.12, 0.06, 0.06], "material": "b"}
          ]
        })");
        for (json& src : d["sources"]) {
            src["concentration"] = kHalfAndHalf;
            src["temperature"] = held;
        }
        Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
        sim.initialize();
        sim.advanceTo(0.1);
        const std::vector<float> c = sim.particles().downloadFloats(field::concentration);
        const std::vector<uint32_t> material = sim.particles().downloadWords(field::material);
        double sum = 0.0;
        int n = 0;
        for (std::size_t i = 0; i < material.size(); ++i)
            if (material[i] == 0) sum += c[2 * i], ++n;
        return sum / n;  // mean c_a in the solid block
    };
    const double hot = solidShare(330.0), cold = solidShare(270.0), at = solidShare(300.0);
    MMSIM_MEASURED("phase part of (25): c_a in the solid block " << hot << " at 330 K, " << at << " at 300 K, "
                                                                 << cold << " at 270 K");
    // Z (T - T_m) / T_m = +-10 J/m^3 (Z = 100 J/m^3) against R T / V_M = 1 J/m^3: a strong pull either way.
    CHECK(hot < 0.45);
    CHECK(cold > 0.55);
    CHECK(at == Approx(0.5).margin(1e-4));
}

TEST_CASE("a source's concentrations are strict", "[unit][mixture]") {
    json d = json::parse(R"({
      "name": "bad_mixture",
      "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1},
      "materials": {"a": {"kind": "fluid", "density": 1000}, "b": {"kind": "fluid", "density": 3000}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.05, 0.05, 0.05], "material": "a"}]
    })");
    auto errorOf = [&](const json& c) {
        json bad = d;
        bad["sources"][0]["concentration"] = c;
        try {
            parseScene(bad);
        } catch (const Error& e) {
            CHECK(e.kind() == ErrorKind::InvalidScene);
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    CHECK_THAT(errorOf({{"a", 0.5}, {"b", 0.4}}), Catch::Contains("sources[0].concentration: sums to 0.9"));
    CHECK_THAT(errorOf({{"a", 0.5}, {"c", 0.5}}), Catch::Contains("sources[0].concentration.c: is not allowed"));
    CHECK_THAT(errorOf({{"a", 1.5}, {"b", -0.5}}), Catch::Contains("sources[0].concentration.a"));
    CHECK_THAT(errorOf(0.5), Catch::Contains("must be an object"));
    CHECK(errorOf({{"a", 0.25}, {"b", 0.75}}) == "accepted");
}
