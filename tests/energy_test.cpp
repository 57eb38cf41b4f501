// The energy measured per frame (solver/energy.h): an elastic block in free fall keeps its
// kinetic plus gravitational energy (the leapfrog is exact for a constant acceleration, and a
// uniformly falling block stays unstressed); after it lands, the floor, viscosity and friction
// only take energy away, and the block resting on the floor stores elastic energy.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/validation_support.h"

using namespace mmsim;

TEST_CASE("energy: kept in free fall, lost on landing, stored by a resting solid", "[validation][energy]") {
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "dropped_block",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1},
      "materials": {"block": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e5, "poisson_ratio": 0.3}},
      "sources": [{"shape": "box", "min": [0, 0.1, 0], "max": [0.05, 0.15, 0.05], "material": "block"}],
      "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.1, -0.04, -0.1], "max": [0.15, 0.0, 0.15],
                      "friction": 0.5}]
    })");
    Simulation sim(buildSetup(parseScene(j), Backend::Cpu));
    sim.initialize();
    const Energy start = sim.energy();
    REQUIRE(start.kinetic == 0.0);
    REQUIRE(start.elastic == 0.0);

    sim.advanceTo(0.1);  // 4.9 cm of its 9.5 cm fall to the floor's reach
    const Energy falling = sim.energy();
    const double converted = start.gravitational - falling.gravitational;
    MMSIM_MEASURED("free fall: " << converted << " J of potential energy converted, total changed by "
                                 << falling.total() - start.total() << " J, elastic " << falling.elastic << " J");
    CHECK(converted > 0.0);
    CHECK(falling.kinetic == Approx(converted).epsilon(1e-3));
    CHECK(std::abs(falling.total() - start.total()) < 1e-3 * converted);

    sim.advanceTo(0.6);  // landed, bounced, settling
    const Energy resting = sim.energy();
    MMSIM_MEASURED("after landing: total " << resting.total() - start.total() << " J against the start, kinetic "
                                           << resting.kinetic << " J, elastic " << resting.elastic << " J");
    CHECK(resting.total() < start.total());
    CHECK(resting.kinetic < 0.2 * converted);
    CHECK(resting.elastic > 0.0);
}
