// The cost `mmsim check` and `mmsim run` state before a run: the steps it takes, from the
// initial time step, against the steps the run then takes.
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
