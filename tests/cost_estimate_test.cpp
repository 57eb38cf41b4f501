// The cost `mmsim check` and `mmsim run` state before a run: the steps it takes, from the
// initial time step (and the smallest a module's bound can come to), against the steps the
// run then takes.
#include <catch2/catch.hpp>

#include "driver/cost_estimate.h"
#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("the estimated steps of a run are within 15 % of its steps", "[unit][cost]") {
    // The dam break's surge speeds up to a tenth of the speed of sound, which shortens the step
    // by up to a tenth: the estimate, made at rest, is low by that much at most. A coarse slab,
    // 10 frames (0.1 s, the surge well under way).
    const Scene scene = test::loadConfig("dam_break.json", {"simulation.particle_spacing=0.01", "simulation.frames=10"});
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    const CostEstimate e = estimateCost(sim, Backend::Cpu, scene.simulation.fps, scene.simulation.frames);
    sim.advanceTo(scene.simulation.frames / scene.simulation.fps);
    const double ratio = e.steps / double(sim.stats().steps);
    INFO("measured: estimated " << e.steps << " steps, took " << sim.stats().steps);
    CHECK(ratio > 0.85);
    CHECK(ratio < 1.15);
    CHECK(e.wallSeconds == Approx(e.steps * e.secondsPerStep));
    // The GPU's floor: a step of a few thousand particles costs the launches, not the particles.
    CHECK(estimateCost(sim, Backend::Cuda, scene.simulation.fps, 1).secondsPerStep >= 1.5e-4);
}

TEST_CASE("a frame of more than 1e5 steps is named with the values that cause it", "[unit][cost]") {
    // c0 = 40 km/s at 5 mm: a time step of about 5e-8 s, 2e5 steps per 10 ms frame.
    const Scene scene = test::loadConfig("dam_break.json", {"materials.water.speed_of_sound=40000"});
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    const CostEstimate e = estimateCost(sim, Backend::Cpu, scene.simulation.fps, scene.simulation.frames);
    INFO("measured: " << e.stepsPerFrame << " steps a frame");
    CHECK(e.stepsPerFrame > kManyStepsPerFrame);
    const std::string warning = manyStepsWarning(e);
    CHECK(warning.find("steps") != std::string::npos);
    CHECK(warning.find("speed of sound") != std::string::npos);
    CHECK(e.firstBound == "cfl");  // the sound speed's bound, named in the warning
    CHECK(warning.find("set by the cfl bound") != std::string::npos);
}

TEST_CASE("with artificial stress the estimate spans the initial step and the stiffest", "[unit][cost]") {
    // An elastic block on the SPH sums with artificial stress 0.3, dropped on its edge: its
    // pairs in tension may close in, and the artificial stress's step (c_P sqrt(1 + eps f^4) / h)
    // shortens, at most to that of a pair closed to one point, f = W(0) / W(dp). The run's
    // steps lie between the counts at the initial and at that smallest step.
    const Scene scene = parseScene(nlohmann::json::parse(R"({
      "name": "dropped_block",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 25},
      "materials": {"block": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3,
                              "stress_operators": "sph", "artificial_stress": 0.3}},
      "sources": [{"shape": "box", "min": [0, 0.05, 0], "max": [0.1, 0.15, 0.1], "material": "block", "rotation": [0, 0, 20]}],
      "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.1, -0.04, -0.1], "max": [0.3, 0.0, 0.2], "friction": 0.5}]
    })"));
    const SimulationSetup setup = buildSetup(scene, Backend::Cpu);
    Simulation sim(setup);
    sim.initialize();
    const CostEstimate e = estimateCost(sim, Backend::Cpu, scene.simulation.fps, scene.simulation.frames);
    const KernelParams& k = sim.kernel();
    const double f = kernelW(k, 0.0f) / kernelW(k, 0.01f);
    const double stiffest = setup.timeStep.cfl * 0.5 * k.H /
                            (setup.solids[0].waveSpeed * std::sqrt(1.0 + 0.3 * f * f * f * f));
    CHECK(e.smallestBound == "artificial_stress");
    CHECK(e.smallestTimeStep == Approx(stiffest).epsilon(1e-5));
    CHECK(e.steps == Approx(std::sqrt(e.fewestSteps * e.mostSteps)));
    sim.advanceTo(scene.simulation.frames / scene.simulation.fps);  // through the impact at about 0.1 s
    INFO("measured: " << sim.stats().steps << " steps, estimated " << e.steps << " within " << e.fewestSteps << " to "
                      << e.mostSteps);
    CHECK(sim.stats().steps >= e.fewestSteps);
    CHECK(sim.stats().steps <= e.mostSteps);
}

TEST_CASE("the estimate adds the fit's cost on the share of particles that take it", "[unit][cost]") {
    // Two equal blocks of one elastic material, then with one of them on the fit: the cost of a
    // particle-step rises by half of what a particle on the fit adds (5.7 us on one CPU thread;
    // on the GPU these 2,662 particles cost its launches' floor either way).
    auto scene = [](const char* second) {
        nlohmann::json j = nlohmann::json::parse(R"({
          "name": "two_blocks",
          "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
          "materials": {"a": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3,
                              "stress_operators": "sph"},
                        "b": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3}},
          "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "a"},
                      {"shape": "box", "min": [0.2, 0, 0], "max": [0.3, 0.1, 0.1], "material": "b"}]
        })");
        j["materials"]["b"]["stress_operators"] = second;
        return parseScene(j);
    };
    Simulation sph(buildSetup(scene("sph"), Backend::Cpu)), half(buildSetup(scene("quadratic_fit"), Backend::Cpu));
    sph.initialize();
    half.initialize();
    REQUIRE(sph.particles().size() == half.particles().size());
    const double n = sph.particles().size();
    const double perThread = double(cpuThreadCount()) / n;
    const double perParticleSph = estimateCost(sph, Backend::Cpu, 100, 1).secondsPerStep * perThread;
    const double perParticleHalf = estimateCost(half, Backend::Cpu, 100, 1).secondsPerStep * perThread;
    CHECK(perParticleHalf - perParticleSph == Approx(0.5 * 5.7e-6).epsilon(1e-6));
}
