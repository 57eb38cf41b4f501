// Per-pass timing (solver/pass_timing.h), which `mmsim bench --passes` prints.
#include <catch2/catch.hpp>
#include <chrono>

#include "solver/pass_timing.h"
#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("pass timing names each launch of a step and adds up to no more than the step", "[unit]") {
    const Scene scene = test::loadConfig("dam_break.json", {"simulation.particle_spacing=0.02"});
    Simulation sim(buildSetup(scene, Backend::Cpu));
    sim.initialize();
    sim.step(sim.chooseTimeStep());
    REQUIRE(passTimes().empty());  // off by default: nothing recorded

    setPassTiming(true);
    const auto start = std::chrono::steady_clock::now();
    for (int s = 0; s < 3; ++s) sim.step(sim.chooseTimeStep());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto passes = passTimes();
    setPassTiming(false);

    double sum = 0.0;
    const char* expected[4] = {"kick_drift", "sort", "wcsph_forces", "kick"};  // in launch order
    int at[4] = {-1, -1, -1, -1};
    for (std::size_t p = 0; p < passes.size(); ++p) {
        CHECK(passes[p].second > 0.0);
        sum += passes[p].second;
        for (int k = 0; k < 4; ++k)
            if (passes[p].first == expected[k]) at[k] = int(p);
    }
    CHECK(at[0] >= 0);
    for (int k = 1; k < 4; ++k) CHECK(at[k] > at[k - 1]);
    CHECK(sum <= wall);
    // The step's other work (modules' bookkeeping, the time step's host side) is small beside
    // its neighbour loops: the passes hold most of it.
    CHECK(sum > 0.5 * wall);
    CHECK(passTimes().empty());  // switching off clears it
}
