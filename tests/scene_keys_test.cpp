// The modules' scene keys: configs/README.md holds the tables printed from their declarations,
// and a module's keys exist exactly where the module is on.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/scene_keys.h"
#include "io/scene_setup.h"
#include "modules/registry.h"
#include "solver/errors.h"
#include "solver/simulation.h"
#include "tests/validation_support.h"

using namespace mmsim;

namespace {
nlohmann::json waterScene() {
    return nlohmann::json::parse(R"({
      "name": "keys",
      "simulation": {"particle_spacing": 0.02, "fps": 30, "frames": 1},
      "materials": {"water": {"kind": "fluid", "density": 1000}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "water"}],
      "boundaries": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.2, 0.1]}]
    })");
}

std::string errorOf(const nlohmann::json& scene) {
    try {
        parseScene(scene);
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::InvalidScene);
        return e.what();
    }
    return "";
}

std::vector<std::string> moduleNames(const Scene& scene) {
    std::vector<std::string> names;
    for (const auto& m : Simulation::makeModules(buildSetup(scene, Backend::Cpu))) names.push_back(m.spec->name);
    return names;
}
}  // namespace

TEST_CASE("configs/README.md holds the scene-key tables of the registered modules", "[unit][scene]") {
    std::ifstream in(test::configPath("README.md"));
    REQUIRE(in);
    std::stringstream text;
    text << in.rdbuf();
    // Out of date: run `mmsim keys --update configs/README.md`.
    CHECK(updateSceneKeyTables(text.str()) == text.str());
    for (const ModuleSpec& m : registeredModules())
        for (const ParameterSpec& p : m.materialKeys)
            CHECK(text.str().find("| `" + p.key + "` | " + m.name) != std::string::npos);
}

TEST_CASE("a module's keys exist only where it is on, and turn on the modules that need them", "[unit][scene]") {
    // Liquids only: no stress, no heat, no held particles.
    CHECK(moduleNames(parseScene(waterScene())) == std::vector<std::string>{"wcsph"});
    // A solid's key on a liquid is unknown.
    nlohmann::json d = waterScene();
    d["materials"]["water"]["youngs_modulus"] = 1e6;
    CHECK(errorOf(d).find("materials.water.youngs_modulus") != std::string::npos);
    // A boundary temperature turns heat on; then every material must say how it conducts.
    d = waterScene();
    d["boundaries"][0]["temperature"] = 350.0;
    CHECK(errorOf(d).find("materials.water.conductivity: is required") != std::string::npos);
    d["materials"]["water"]["conductivity"] = 0.6;
    d["materials"]["water"]["heat_capacity"] = 4186.0;
    const Scene heated = parseScene(d);
    CHECK(moduleNames(heated) == std::vector<std::string>{"wcsph", "heat"});
    CHECK(heated.resolved["sources"][0]["temperature"] == 293.15);
    CHECK(heated.resolved["boundaries"][0]["conductivity"] == 0.0);
    // ... and a temperature below absolute zero is refused, naming the key.
    d["sources"][0]["temperature"] = -5.0;
    CHECK(errorOf(d).find("sources[0].temperature: = -5 is out of range: must be > 0") != std::string::npos);
}

TEST_CASE("a heat scene carries temperature in its particles, boundaries, frames and grids", "[unit][scene]") {
    nlohmann::json d = waterScene();
    d["materials"]["water"]["conductivity"] = 0.6;
    d["materials"]["water"]["heat_capacity"] = 4186.0;
    d["sources"][0]["temperature"] = 280.0;
    d["boundaries"][0]["temperature"] = 350.0;
    d["boundaries"][0]["conductivity"] = 50.0;
    const Scene scene = parseScene(d);
    const std::vector<std::string> cached = cachedFieldNames(scene);
    CHECK(std::count(cached.begin(), cached.end(), "temperature") == 1);
    CHECK(std::count(scene.output.grids.begin(), scene.output.grids.end(), "temperature") == 1);
    Simulation sim(buildSetup(scene, Backend::Cpu));
    for (float T : sim.particles().downloadFloats("temperature")) CHECK(T == 280.0f);
    for (float T : sim.boundaryParticles().downloadFloats("temperature")) CHECK(T == 350.0f);
    for (float k : sim.boundaryParticles().downloadFloats("conductivity")) CHECK(k == 50.0f);
    // A liquid-only scene has none of it.
    const Scene plain = parseScene(waterScene());
    const std::vector<std::string> plainCached = cachedFieldNames(plain);
    CHECK(std::count(plainCached.begin(), plainCached.end(), "temperature") == 0);
    CHECK_FALSE(Simulation(buildSetup(plain, Backend::Cpu)).particles().has("temperature"));
}

TEST_CASE("every field a module reads is another registered module's", "[unit][scene]") {
    for (const ModuleSpec& reader : registeredModules())
        for (const std::string& name : reader.reads) {
            int writers = 0;
            for (const ModuleSpec& m : registeredModules())
                for (const FieldSpec& f : m.particleFields) writers += f.name == name && &m != &reader;
            INFO(reader.name << " reads " << name);
            CHECK(writers == 1);
        }
}
