// Strict scene parsing: every error names the key's JSON path, the value and what is allowed.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "io/scene.h"
#include "io/scene_setup.h"
#include "solver/errors.h"
#include "tests/validation_support.h"

using namespace mmsim;
using json = nlohmann::json;

namespace {
json minimalScene() {
    return json::parse(R"({
      "name": "t",
      "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 2},
      "materials": {"water": {"kind": "fluid", "density": 1000}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "water"}],
      "boundaries": [{"shape": "box", "min": [0, 0, 0], "max": [0.2, 0.2, 0.1], "open": ["+y"]}]
    })");
}

/// c0 from its definition (model.md section 1), for a scene with gravity -9.81 y: 10 x the
/// largest expected speed, which is the free fall from the highest particle to the lowest
/// particle or wall particle, the fastest initial velocity, or 0.1 m/s; a solid's c0 is at
/// least its bulk wave speed sqrt(K / rho0), K = E / (3 (1 - 2 nu)).
double expectedSoundSpeed(const SimulationSetup& setup, const std::string& kind, double E = 0.0, double nu = 0.0) {
    double top = -1e30, bottom = 1e30, fastest = 0.0;
    for (const Vec3& p : setup.position) top = std::max(top, double(p.y)), bottom = std::min(bottom, double(p.y));
    for (const Vec3& p : setup.boundaryPosition) bottom = std::min(bottom, double(p.y));
    for (const Vec3& v : setup.velocity) fastest = std::max(fastest, double(length(v)));
    const double expected = std::max({std::sqrt(2.0 * 9.81 * (top - bottom)), fastest, 0.1});
    if (kind == "fluid") return 10.0 * expected;
    const double K = E / (3.0 * (1.0 - 2.0 * nu));
    return std::max(10.0 * expected, std::sqrt(K / setup.materials[0].restDensity));
}

std::string errorOf(const json& j) {
    try {
        parseScene(j);
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::InvalidScene);
        return e.what();
    }
    FAIL("scene was accepted");
    return "";
}
}  // namespace

TEST_CASE("a minimal scene resolves its defaults", "[unit][scene]") {
    const Scene s = parseScene(minimalScene());
    CHECK(s.name == "t");
    CHECK(s.simulation.supportRatio == Approx(2.6));
    CHECK(s.resolved["simulation"]["dt_max"].get<double>() == Approx(1e-3));
    CHECK(s.resolved["materials"]["water"]["artificial_viscosity"].get<double>() == Approx(0.05));
    CHECK(s.boundaries.at(0).layers == 3);
    CHECK(s.boundaries.at(0).openSides == std::vector<std::string>{"+y"});
}

TEST_CASE("unknown keys name their path and the nearest valid key", "[unit][scene]") {
    json j = minimalScene();
    j["simulation"]["particle_spaceing"] = 0.02;
    const std::string e = errorOf(j);
    CHECK(e.find("simulation.particle_spaceing") != std::string::npos);
    CHECK(e.find("did you mean \"particle_spacing\"") != std::string::npos);

    json k = minimalScene();
    k["sources"][0]["velocty"] = json::array({1, 0, 0});
    CHECK(errorOf(k).find("sources[0].velocty: unknown key; did you mean \"velocity\"") != std::string::npos);

    json t = minimalScene();
    t["nmae"] = "x";
    CHECK(errorOf(t).find("did you mean \"name\"") != std::string::npos);
}

TEST_CASE("out-of-range and mistyped values name the range", "[unit][scene]") {
    json j = minimalScene();
    j["simulation"]["fps"] = -1;
    CHECK(errorOf(j).find("simulation.fps: = -1 is out of range: must be > 0") != std::string::npos);

    json d = minimalScene();
    d["materials"]["water"]["density"] = -5;
    CHECK(errorOf(d).find("materials.water.density: = -5 is out of range: must be > 0") != std::string::npos);

    json s = minimalScene();
    s["simulation"]["particle_spacing"] = 0;
    CHECK(errorOf(s).find("simulation.particle_spacing") != std::string::npos);

    json f = minimalScene();
    f["simulation"]["frames"] = 2.5;
    CHECK(errorOf(f).find("simulation.frames: must be an integer") != std::string::npos);

    json w = minimalScene();
    w["simulation"]["fps"] = "fast";
    CHECK(errorOf(w).find("simulation.fps: must be a number, not a string") != std::string::npos);

    json m = minimalScene();
    m["sources"][0]["material"] = "milk";
    CHECK(errorOf(m).find("sources[0].material: = \"milk\" is not a material of this scene") != std::string::npos);

    json k = minimalScene();
    k["materials"]["water"]["kind"] = "lava";
    CHECK(errorOf(k).find("must be one of \"fluid\"") != std::string::npos);

    json b = minimalScene();
    b["sources"][0]["max"] = json::array({-1, 0.1, 0.1});
    CHECK(errorOf(b).find("sources[0].max: must exceed min") != std::string::npos);

    json r = minimalScene();
    r.erase("simulation");
    CHECK(errorOf(r).find("simulation: is required") != std::string::npos);
}

TEST_CASE("command-line overrides set dotted paths", "[unit][scene]") {
    json j = minimalScene();
    applyOverride(j, "simulation.particle_spacing=0.02");
    applyOverride(j, "sources.0.velocity=[1,2,3]");
    applyOverride(j, "name=renamed");
    const Scene s = parseScene(j);
    CHECK(s.simulation.particleSpacing == Approx(0.02));
    CHECK(s.sources[0].velocity[1] == Approx(2.0));
    CHECK(s.name == "renamed");
    CHECK_THROWS_AS(applyOverride(j, "sources.7.velocity=[1,2,3]"), Error);
    CHECK_THROWS_AS(applyOverride(j, "novalue"), Error);
}

TEST_CASE("sampling: sources fill boxes on the lattice; containers wrap them", "[unit][scene]") {
    const Scene s = parseScene(minimalScene());
    const SimulationSetup setup = buildSetup(s, Backend::Cpu);
    CHECK(setup.position.size() == 1000u);  // 10^3 lattice points in a 0.1 m box at 0.01 m
    // Container 20 x 20 x 10 cells, open at +y, 3 layers: (26 x 23 x 16) minus the inside 20 x 20 x 10.
    CHECK(setup.boundaryPosition.size() == std::size_t(26 * 23 * 16 - 20 * 20 * 10));
    CHECK(setup.materials[0].soundSpeed == Approx(expectedSoundSpeed(setup, "fluid")).epsilon(1e-5));
    CHECK(setup.mass[0] == Approx(1000.0 * 1e-6).epsilon(1e-6));  // rho0 dx^3
    CHECK(setup.density[0] == Approx(1000.0));
}

TEST_CASE("the speed of sound of a solid is its bulk wave speed, or 10 x the expected speed", "[unit][scene]") {
    // A stiff block: sqrt(K / rho0) = 29 m/s beats 10 x its free fall (15 m/s); a soft jelly's
    // 2.9 m/s does not.
    for (double E : {1e6, 1e4}) {
        json j = minimalScene();
        j["materials"]["water"] = {{"kind", "elastic"}, {"density", 1000}, {"youngs_modulus", E}, {"poisson_ratio", 0.3}};
        const SimulationSetup setup = buildSetup(parseScene(j), Backend::Cpu);
        INFO("E = " << E << " Pa: c0 = " << setup.materials[0].soundSpeed << " m/s");
        CHECK(setup.materials[0].soundSpeed == Approx(expectedSoundSpeed(setup, "elastic", E, 0.3)).epsilon(1e-5));
    }
    // The fastest initial velocity counts when it beats the free fall.
    json j = minimalScene();
    j["sources"][0]["velocity"] = {0.0, -3.0, 4.0};
    const SimulationSetup setup = buildSetup(parseScene(j), Backend::Cpu);
    CHECK(setup.materials[0].soundSpeed == Approx(50.0).epsilon(1e-5));
}

TEST_CASE("elastic and plastic bodies default to the quadratic fit, and to sph where they change phase", "[unit][scene]") {
    json j = json::parse(R"({
      "name": "operators",
      "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 1},
      "materials": {
        "jelly": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3},
        "clay": {"kind": "plastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3, "cohesion": 600},
        "sand": {"kind": "granular", "density": 1600, "youngs_modulus": 5e5, "poisson_ratio": 0.3, "friction_angle": 30}
      },
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.02, 0.02, 0.02], "material": "jelly"}]
    })");
    auto operatorsOf = [](const json& scene) {
        std::map<std::string, std::string> operators;
        for (const MaterialConfig& m : parseScene(scene).materials) operators[m.name] = m.values.choice("stress_operators");
        return operators;
    };
    auto operators = operatorsOf(j);
    CHECK(operators["jelly"] == "quadratic_fit");
    CHECK(operators["clay"] == "quadratic_fit");
    CHECK(operators["sand"] == "sph");
    // A body that melts takes `sph`; set by hand, the fit on it is refused, naming the key.
    j["materials"] = json::parse(R"({"butter": {"kind": "plastic", "density": 911, "youngs_modulus": 2e5,
        "poisson_ratio": 0.3, "cohesion": 600, "heat_capacity": 2500, "conductivity": 0.2, "phase_mobility": 1e-4,
        "transition_temperature": 305, "latent_heat": 66000}})");
    j["sources"][0]["material"] = "butter";
    CHECK(operatorsOf(j)["butter"] == "sph");
    j["materials"]["butter"]["stress_operators"] = "quadratic_fit";
    CHECK(errorOf(j).find("materials.butter.stress_operators") != std::string::npos);
}

TEST_CASE("a container boundary must be a box", "[unit][scene]") {
    json j = minimalScene();
    j["boundaries"][0] = json::parse(R"({"shape": "sphere", "center": [0, 0, 0], "radius": 0.1})");
    CHECK(errorOf(j).find("boundaries[0].mode: = \"container\" needs shape \"box\"") != std::string::npos);
    j["boundaries"][0]["mode"] = "solid";
    CHECK(parseScene(j).boundaries.at(0).mode == "solid");
}

TEST_CASE("numbers that cannot be meant are scene errors naming the key", "[unit][scene]") {
    // A JSON number beyond any double is invalid JSON (exit 65), not an internal error.
    const std::string path = "/tmp/mmsim_scene_test_overflow.json";
    {
        std::ofstream out(path);
        out << R"({"name": "t", "simulation": {"particle_spacing": 1e400, "fps": 50, "frames": 2}})";
    }
    try {
        loadScene(path, {});
        FAIL("1e400 was read");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::InvalidScene);
        CHECK(std::string(e.what()).find("not valid JSON") != std::string::npos);
    }
    std::remove(path.c_str());
    // Gravity of 1e30 m/s^2 is refused where it is read, not found as a non-finite acceleration.
    json g = minimalScene();
    g["simulation"]["gravity"] = {0.0, -1e30, 0.0};
    CHECK(errorOf(g).find("simulation.gravity[1]: = -1e+30 is out of range: must be in [-10000, 10000]") !=
          std::string::npos);
}

TEST_CASE("each shipped scene runs only the modules it uses", "[unit][scene]") {
    // No phase, temperature or concentration arrays, nor their kernels, in a scene without
    // them: the modules and their bytes per particle are what `mmsim check` prints.
    const std::map<std::string, std::vector<std::string>> expected = {
        {"dam_break.json", {"wcsph"}},
        {"hydrostatic_tank.json", {"wcsph"}},
        {"jelly.json", {"wcsph", "solid_stress"}},
        {"sand_column_a0.9.json", {"wcsph", "solid_stress"}},
        {"sand_column_a2.0.json", {"wcsph", "solid_stress"}},
        {"wet_sand.json", {"wcsph", "solid_stress"}},
        {"butter_bunny.json", {"wcsph", "solid_stress", "heat", "phase_change"}},
        {"egg.json", {"wcsph", "solid_stress", "heat", "phase_change"}},
    };
    for (const auto& [config, modules] : expected) {
        const SimulationSetup setup = buildSetup(test::loadConfig(config), Backend::Cpu);
        std::vector<std::string> names;
        std::size_t bytes = 0;
        for (const Simulation::ActiveModule& m : Simulation::makeModules(setup)) {
            names.push_back(m.spec->name);
            bytes += Simulation::bytesPerParticle(m);
        }
        INFO(config);
        CHECK(names == modules);
        // wcsph 4 B, solid_stress 84 B, 4 B more where a solid has artificial stress (its time
        // step's rate) and 116 B where one is on the quadratic fit (its rows and wave rate), 36 B
        // where a fit has hourglass control (its stress) and 48 B more with the stiffness (the
        // rest position and F), heat and phase_change 12 B each (state, rate or Laplacian, and
        // the Laplacian's scale).
        auto any = [&](auto rule) {
            return std::any_of(setup.solids.begin(), setup.solids.end(),
                               [&](const SolidMaterial& m) { return m.model != SolidModel::None && rule(m); });
        };
        const bool artificial = any([](const SolidMaterial& m) { return m.artificialStress > 0.0f; });
        const bool fit = any([](const SolidMaterial& m) { return m.quadraticFit != 0; });
        const bool hourglass = any([](const SolidMaterial& m) {
            return m.quadraticFit && (m.hourglassControl > 0.0f || m.hourglassStiffness > 0.0f);
        });
        const bool stiffness = any([](const SolidMaterial& m) { return m.quadraticFit && m.hourglassStiffness > 0.0f; });
        CHECK(bytes == (modules.size() == 1 ? 4u : modules.size() == 2 ? 88u : 112u) + (artificial ? 4u : 0u) +
                           (fit ? 116u : 0u) + (hourglass ? 36u : 0u) + (stiffness ? 48u : 0u));
    }
}
