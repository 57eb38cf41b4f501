// Strict scene parsing: every error names the key's JSON path, the value and what is allowed.
#include <catch2/catch.hpp>

#include "io/scene.h"
#include "io/scene_setup.h"
#include "solver/errors.h"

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
    // The speed of sound resolves to 10 x the free-fall speed over the scene's height.
    CHECK(setup.materials[0].soundSpeed > 10.0f * std::sqrt(2.0f * 9.81f * 0.1f));
    CHECK(setup.mass[0] == Approx(1000.0 * 1e-6).epsilon(1e-6));  // rho0 dx^3
    CHECK(setup.density[0] == Approx(1000.0));
}

TEST_CASE("a container boundary must be a box", "[unit][scene]") {
    json j = minimalScene();
    j["boundaries"][0] = json::parse(R"({"shape": "sphere", "center": [0, 0, 0], "radius": 0.1})");
    CHECK(errorOf(j).find("boundaries[0].mode: = \"container\" needs shape \"box\"") != std::string::npos);
    j["boundaries"][0]["mode"] = "solid";
    CHECK(parseScene(j).boundaries.at(0).mode == "solid");
}
