// The step loop: exact frame times, time-step limits, conservation, failure detection.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "io/checkpoint.h"
#include "solver/errors.h"
#include "tests/validation_support.h"

using namespace mmsim;
using json = nlohmann::json;

namespace {
/// Two water blocks flying at each other in empty space (no gravity, no walls).
Scene collidingBlocks() {
    return parseScene(json::parse(R"({
      "name": "collision",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"water": {"kind": "fluid", "density": 1000, "speed_of_sound": 20,
                              "artificial_viscosity": 0.1}},
      "sources": [
        {"shape": "box", "min": [0, 0, 0], "max": [0.08, 0.08, 0.08], "material": "water", "velocity": [1, 0.2, 0]},
        {"shape": "sphere", "center": [0.16, 0.05, 0.04], "radius": 0.04, "material": "water", "velocity": [-1.5, 0, 0]}
      ]
    })"));
}

Vec3 totalMomentum(const Simulation& sim, double* scale) {
    const std::vector<float> v = sim.particles().downloadFloats(field::velocity);
    const std::vector<float> m = sim.particles().downloadFloats(field::mass);
    double p[3] = {0, 0, 0}, s = 0;
    for (std::size_t i = 0; i < m.size(); ++i) {
        for (int k = 0; k < 3; ++k) p[k] += double(m[i]) * v[3 * i + k];
        s += double(m[i]) * std::sqrt(double(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]));
    }
    *scale = s;
    return Vec3{float(p[0]), float(p[1]), float(p[2])};
}
}  // namespace

TEST_CASE("advanceTo lands on frame times exactly, within the step limits", "[unit][solver]") {
    const Scene scene = collidingBlocks();
    SimulationSetup setup = buildSetup(scene, Backend::Cpu);
    setup.timeStep.dtMax = 3e-4f;
    Simulation sim(setup);
    sim.initialize();
    // CFL limit: 0.4 h / (c0 + |u|max) with h = 1.3 cm, c0 = 20 m/s, |u| = 1.5 m/s.
    const double cflLimit = 0.4 * 0.013 / (20.0 + 1.5);
    CHECK(sim.chooseTimeStep() == Approx(std::min(cflLimit, 3e-4)).epsilon(1e-3));
    for (int f = 1; f <= 3; ++f) {
        sim.advanceTo(f / 100.0);
        CHECK(sim.time() == f / 100.0);
    }
    CHECK(sim.stats().dtMax <= cflLimit * 1.0001);
    CHECK(sim.stats().steps >= long(0.03 / cflLimit));
    // Every step is counted under the bound that set it: here the sound speed's, then, once
    // the blocks collide, possibly the acceleration's; never dt_max (3e-4 s against 2.4e-4).
    long long counted = 0;
    for (const auto& [bound, steps] : sim.stepBounds()) {
        INFO(bound);
        CHECK((bound == "cfl" || bound == "force"));
        counted += steps;
    }
    CHECK(counted == sim.stats().steps);
    CHECK(sim.stepBounds().at("cfl") > 0);
}

TEST_CASE("a step bound from a module is counted under its name", "[unit][solver]") {
    // Laminar viscosity 0.05 m^2/s: 0.125 h^2 / nu = 4.2e-4 s at h = 1.3 cm, under the sound
    // speed's 0.4 h / c0 = 5.2e-3 s (c0 = 1 m/s) and dt_max.
    json j = json::parse(R"({
      "name": "viscous",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"honey": {"kind": "fluid", "density": 1000, "speed_of_sound": 1, "viscosity": 0.05}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.05, 0.05, 0.05], "material": "honey"}]
    })");
    Simulation sim(buildSetup(parseScene(j), Backend::Cpu));
    sim.initialize();
    sim.chooseTimeStep();
    CHECK(std::string(sim.lastStepBound()) == "viscosity");
    sim.advanceTo(0.01);
    REQUIRE(sim.stepBounds().size() == 1);
    CHECK(sim.stepBounds().at("viscosity") == sim.stats().steps);
}

TEST_CASE("a body on the quadratic fit takes at most 1.5 times the steps of the sph operators", "[unit][solver][solid]") {
    // The fit's wave bound 5 cfl / (c_P gain / h), its gain capped at 7.5 (a lattice's edges),
    // against the sound speed's cfl h / c_P that sets the step on `sph`; without the hourglass
    // stiffness, which adds its springs' rate.
    auto firstStep = [](const char* operators, double stiffness = 0.0) {
        json j = json::parse(R"({
          "name": "block",
          "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
          "materials": {"jelly": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3,
                                  "artificial_stress": 0}},
          "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "jelly"}]
        })");
        j["materials"]["jelly"]["stress_operators"] = operators;
        j["materials"]["jelly"]["hourglass_stiffness"] = stiffness;
        Simulation sim(buildSetup(parseScene(j), Backend::Cpu));
        sim.initialize();
        const float dt = sim.chooseTimeStep();
        return std::make_pair(dt, std::string(sim.lastStepBound()));
    };
    const auto [fit, fitBound] = firstStep("quadratic_fit");
    const auto [sph, sphBound] = firstStep("sph");
    CHECK(fitBound == "quadratic_fit_waves");
    CHECK(sphBound == "cfl");
    CHECK(sph / fit <= 1.5f * (1.0f + 1e-4f));
    CHECK(sph / fit > 1.4f);  // the edges reach the cap
    // The hourglass stiffness's springs (its default 0.5) add to the fastest rate: 0.7 % at the
    // corners, where the cap binds.
    const float stiff = firstStep("quadratic_fit", 0.5).first;
    CHECK(sph / stiff > sph / fit);
    CHECK(sph / stiff <= 1.5f * 1.02f);
}

TEST_CASE("colliding blocks conserve linear momentum", "[unit][solver]") {
    // The symmetric pressure and viscosity forces are equal and opposite pair by pair, so the
    // total momentum changes only by float32 rounding: below 1e-5 of sum m |u| after 300 steps
    // of a violent collision.
    Simulation sim(buildSetup(collidingBlocks(), Backend::Cpu));
    sim.initialize();
    double scale0 = 0.0;
    const Vec3 p0 = totalMomentum(sim, &scale0);
    for (int s = 0; s < 300; ++s) sim.step(sim.chooseTimeStep());
    double scale = 0.0;
    const Vec3 p1 = totalMomentum(sim, &scale);
    INFO("momentum before " << p0.x << " " << p0.y << " " << p0.z << ", after " << p1.x << " " << p1.y << " " << p1.z
                            << ", scale " << scale0);
    CHECK(length(p1 - p0) < 1e-5 * scale0);
    // The blocks did collide: kinetic energy went into pressure and viscosity.
    CHECK(scale < 0.9 * scale0);
}

TEST_CASE("a non-finite velocity stops the run as a solver failure", "[unit][solver]") {
    Simulation sim(buildSetup(collidingBlocks(), Backend::Cpu));
    sim.initialize();
    std::vector<float> v = sim.particles().downloadFloats(field::velocity);
    v[7] = std::nanf("");
    sim.particles().uploadFloats(field::velocity, v);
    try {
        sim.chooseTimeStep();
        FAIL("no failure reported");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::SolverFailure);
        CHECK(std::string(e.what()).find("non-finite velocity") != std::string::npos);
    }
}

namespace {
/// Sets one value of one field of particle `index` of the colliding blocks and checks that the
/// next time step fails with `message` and names that particle.
void checkExplosion(const char* name, std::size_t index, float value, const std::string& message) {
    Simulation sim(buildSetup(collidingBlocks(), Backend::Cpu));
    sim.initialize();
    CHECK_NOTHROW(sim.chooseTimeStep());  // the scene as built is well inside the bounds
    std::vector<float> values = sim.particles().downloadFloats(name);
    const std::size_t components = values.size() / std::size_t(sim.particles().size());
    const uint32_t id = sim.particles().downloadWords(field::id)[index];
    values[components * index] = value;
    sim.particles().uploadFloats(name, values);
    try {
        sim.chooseTimeStep();
        FAIL("no failure reported");
    } catch (const Error& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK(e.kind() == ErrorKind::SolverFailure);
        CHECK(what.find(message) != std::string::npos);
        CHECK(what.find("particle id " + std::to_string(id) + " ") != std::string::npos);
    }
}
}  // namespace

TEST_CASE("an exploding velocity stops the run and names the particle", "[unit][solver]") {
    checkExplosion(field::velocity, 11, 1e4f, "velocity exploded");  // 500 times the speed of sound (20 m/s)
}

TEST_CASE("an exploding density stops the run and names the particle", "[unit][solver]") {
    // The blocks' water at 1000 kg/m^3, compressed just past the bound.
    checkExplosion(field::density, 7, 1000.0f * (1.0f + 1.01f * Simulation::kMaxCompression), "density exploded");
}

namespace {
/// A water block on a floor, and a small cube beside the floor that falls past it.
Scene blockAndFallingCube() {
    return parseScene(json::parse(R"({
      "name": "falls_off",
      "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1},
      "materials": {"water": {"kind": "fluid", "density": 1000, "speed_of_sound": 20}},
      "sources": [
        {"shape": "box", "min": [0, 0, 0], "max": [0.04, 0.02, 0.04], "material": "water"},
        {"shape": "box", "min": [0.2, 0.0, 0], "max": [0.22, 0.02, 0.02], "material": "water"}
      ],
      "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.01, -0.03, -0.01], "max": [0.05, 0.0, 0.05]}]
    })"));
}

std::vector<uint32_t> idsOf(const Simulation& sim) {
    std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
    std::sort(ids.begin(), ids.end());
    return ids;
}
}  // namespace

TEST_CASE("a particle that falls off the scene is removed at the end of its frame, with its mass", "[unit][solver]") {
    const Scene scene = blockAndFallingCube();
    const SimulationSetup setup = buildSetup(scene, Backend::Cpu);
    // Particle centres span 0.22 m along x and reach 0.025 m below the floor's face: the box
    // ends half the largest extent below that, at y = -0.135 m.
    REQUIRE(setup.hasKeepBox);
    CHECK(setup.keepLower.y == Approx(-0.135).margin(0.003));
    Simulation sim(setup);
    sim.initialize();
    const int n = sim.particles().size();
    std::vector<uint32_t> onFloor, falling;
    {
        const std::vector<float> x = sim.particles().downloadFloats(field::position);
        const std::vector<uint32_t> id = sim.particles().downloadWords(field::id);
        for (int i = 0; i < n; ++i) (x[3 * std::size_t(i)] > 0.1f ? falling : onFloor).push_back(id[std::size_t(i)]);
    }
    REQUIRE(falling.size() == 8);
    std::sort(onFloor.begin(), onFloor.end());
    const std::vector<float> m = sim.particles().downloadFloats(field::mass);
    const double cubeMass = 8.0 * m[0];

    // The cube, its lowest centre at 0.005 m, falls out of the box after sqrt(2 0.14 / g) = 0.17 s.
    sim.advanceTo(0.1);
    CHECK(sim.particles().size() == n);
    CHECK(sim.stats().removed == 0);
    sim.advanceTo(0.2);
    MMSIM_MEASURED("removed " << sim.stats().removed << " particles, " << sim.stats().removedMass << " kg");
    CHECK(sim.stats().removed == 8);
    CHECK(sim.stats().removedMass == Approx(cubeMass).epsilon(1e-6));
    CHECK(sim.particles().size() == n - 8);
    CHECK(idsOf(sim) == onFloor);
    // The rest steps on over a store that shrank, and the count survives a checkpoint.
    sim.advanceTo(0.25);
    CHECK(idsOf(sim) == onFloor);
    const std::string path = (std::filesystem::temp_directory_path() / "mmsim_removed_test.ckpt.h5").string();
    Checkpoint c;
    c.state = sim.saveState();
    writeCheckpoint(path, c);
    const Checkpoint back = readCheckpoint(path);
    std::filesystem::remove(path);
    CHECK(back.state.particleCount == n - 8);
    CHECK(back.state.stats.removed == 8);
    CHECK(back.state.stats.removedMass == sim.stats().removedMass);
}

TEST_CASE("without walls nothing is removed; a domain given is the box", "[unit][solver]") {
    CHECK_FALSE(buildSetup(collidingBlocks(), Backend::Cpu).hasKeepBox);
    Scene scene = blockAndFallingCube();
    scene.simulation.hasDomain = true;
    scene.simulation.domainMin = {-0.5, -0.5, -0.5};
    scene.simulation.domainMax = {0.5, 0.05, 0.5};
    const SimulationSetup s = buildSetup(scene, Backend::Cpu);
    CHECK(s.hasKeepBox);
    CHECK(s.keepLower.y == -0.5f);
    CHECK(s.keepUpper.y == 0.05f);
}
