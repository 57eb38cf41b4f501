// CPU/GPU parity: the dam break stepped with the same time steps on both backends. Both run the
// same kernels/ source on the same particle order (the radix sorts are stable, so the order is
// identical), so they differ only by float32 rounding: nvcc contracts a * b + c into fused
// multiply-adds and g++ does not, about 6e-8 relative per operation, summed over ~80 neighbours.
//  - After one step: accelerations agree within 1e-4 of the largest acceleration (a sum of
//    80 terms of similar size, each off by a few ulp, cancels to the net force); densities
//    within 1e-6 relative (one step of a rate that is itself a small difference).
//  - After 400 steps (0.05 s of collapse) rounding has grown through the dynamics, but the flow
//    is smooth: positions within 1 % of the particle spacing, and the front within 0.5 %.
// The jelly (elastic and plastic solids, stress module) is held to the same bounds in free
// fall, and so is a spinning cube with the quadratic fit of the solids' operators. Through its impact on the floor, contact and plastic yield are switches: rounding flips
// single particles to the other side of them, so particles then differ by up to a spacing (RMS
// 0.1 spacing on an H100), while the bodies agree: each jelly's centre of mass within 10 % of a
// spacing, above what the impact's own chaos moves it (checkJellyParity).
// Tagged [gpu]: it needs a CUDA device (ctest label gpu).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <map>

#include "solver/field_sampler.h"
#include "modules/solid_stress_module.h"
#include "tests/validation_support.h"

using namespace mmsim;

namespace {
/// Field values keyed by particle id, so that the two runs compare particle by particle.
std::map<uint32_t, std::vector<float>> byId(const Simulation& sim, const char* name) {
    const std::vector<float> values = sim.particles().downloadFloats(name);
    const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
    const std::size_t c = values.size() / ids.size();
    std::map<uint32_t, std::vector<float>> out;
    for (std::size_t i = 0; i < ids.size(); ++i)
        out[ids[i]] = std::vector<float>(values.begin() + long(i * c), values.begin() + long((i + 1) * c));
    return out;
}

double maxDifference(const Simulation& a, const Simulation& b, const char* name, double* scale) {
    const auto va = byId(a, name), vb = byId(b, name);
    double worst = 0.0, largest = 0.0;
    for (const auto& [id, x] : va) {
        const std::vector<float>& y = vb.at(id);
        for (std::size_t k = 0; k < x.size(); ++k) {
            worst = std::max(worst, std::fabs(double(x[k]) - double(y[k])));
            largest = std::max(largest, std::fabs(double(x[k])));
        }
    }
    if (scale) *scale = largest;
    return worst;
}

/// Steps a scene on both backends with the CPU's time steps and compares them (see the top).
/// The first step's accelerations agree to 1e-4 of the largest, or of `accelerationFloor` in a
/// scene at rest, whose sums cancel to their rounding; stresses to 1 % of the largest, or of
/// `stressFloor` in a body in free fall, whose stress is rounding too.
void checkParity(const Scene& scene, int steps, Simulation& cpu, Simulation& gpu, double accelerationFloor = 0.0,
                 double stressFloor = 0.0) {
    const double dx = scene.simulation.particleSpacing;
    cpu.initialize();
    gpu.initialize();
    WARN(scene.name << " on " << deviceName(Backend::Cuda) << ", " << cpu.particles().size() << " particles");

    float dt = cpu.chooseTimeStep();
    CHECK(gpu.chooseTimeStep() == Approx(dt).epsilon(1e-5));
    cpu.step(dt);
    gpu.step(dt);
    double aScale = 0.0, rhoScale = 0.0;
    const double da = maxDifference(cpu, gpu, field::acceleration, &aScale);
    const double drho = maxDifference(cpu, gpu, field::density, &rhoScale);
    WARN("after 1 step: max |a_cpu - a_gpu| = " << da << " m/s^2 of " << aScale << "; max |rho diff| = " << drho);
    CHECK(da <= 1e-4 * std::max(aScale, accelerationFloor));  // <=: a scene at rest may have none at all
    CHECK(drho < 1e-6 * rhoScale);

    for (int s = 0; s < steps; ++s) {
        dt = cpu.chooseTimeStep();
        cpu.step(dt);
        gpu.step(dt);
    }
    const double dxMax = maxDifference(cpu, gpu, field::position, nullptr);
    double frontCpu = 0.0, frontGpu = 0.0;
    for (const Vec3& p : test::positionsOf(cpu)) frontCpu = std::max(frontCpu, double(p.x));
    for (const Vec3& p : test::positionsOf(gpu)) frontGpu = std::max(frontGpu, double(p.x));
    WARN("after " << steps + 1 << " steps (t = " << cpu.time() << " s): max position difference " << dxMax / dx
                  << " spacings; fronts " << frontCpu << " / " << frontGpu << " m");
    CHECK(dxMax < 0.01 * dx);
    CHECK(std::fabs(frontCpu - frontGpu) < 0.005 * std::fabs(frontCpu));
    if (cpu.particles().has(field::stress)) {
        double sScale = 0.0;
        const double ds = maxDifference(cpu, gpu, field::stress, &sScale);
        WARN("stress: max difference " << ds << " Pa of " << sScale << " Pa");
        CHECK(ds <= 1e-2 * std::max(sScale, stressFloor));
    }
}

/// The jelly coarser than its own spacing, with overrides: 700 steps of free fall, then on to
/// t = 0.24 s, through the impact (the lowest corners land at about 0.16 s), by time, since the
/// fit takes shorter steps than the SPH sums.
void checkJellyParity(std::vector<std::string> overrides) {
    REQUIRE(cudaAvailable());
    overrides.push_back("simulation.particle_spacing=0.008");
    const Scene scene = test::loadConfig("jelly.json", overrides);
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    // In free fall the fit's stresses are rounding, some 1e-6 of E (0.2 Pa on an H100, where
    // `sph`'s stay 0): held to the stress of the bodies' weight that the floor will hold,
    // rho g L = 1000 kg/m^3 x 9.81 m/s^2 x 0.1 m.
    checkParity(scene, 700, cpu, gpu, 0.0, 1000.0 * 9.81 * 0.1);
    while (cpu.time() < 0.24) {
        const float dt = cpu.chooseTimeStep();
        cpu.step(dt);
        gpu.step(dt);
    }
    const double dx = scene.simulation.particleSpacing;
    const auto xc = byId(cpu, field::position), xg = byId(gpu, field::position);
    const std::vector<uint32_t> mat = cpu.particles().downloadWords(field::material);
    const std::vector<uint32_t> ids = cpu.particles().downloadWords(field::id);
    std::map<uint32_t, uint32_t> materialOf;
    for (std::size_t i = 0; i < ids.size(); ++i) materialOf[ids[i]] = mat[i];
    double sumSq = 0.0, com[3][2][3] = {};
    int count[3] = {0, 0, 0};
    for (const auto& [id, a] : xc) {
        const std::vector<float>& b = xg.at(id);
        const uint32_t m = materialOf.at(id);
        ++count[m];
        for (int k = 0; k < 3; ++k) {
            sumSq += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
            com[m][0][k] += a[k];
            com[m][1][k] += b[k];
        }
    }
    const double rms = std::sqrt(sumSq / double(xc.size()));
    WARN("after the impact (t = " << cpu.time() << " s): RMS particle difference " << rms / dx << " spacings");
    // The impact makes the particles' paths chaotic: on the CPU alone, positions moved by 3e-8 m
    // (what the backends differ by after the free fall) ended 0.21 spacings apart (RMS), and the
    // three bodies' centres up to 0.054 spacings (the fit, 2026-12-20). A wrong force on the GPU
    // moves a body's centre by spacings.
    for (int m = 0; m < 3; ++m)
        for (int k = 0; k < 3; ++k) CHECK(std::fabs(com[m][0][k] - com[m][1][k]) / count[m] < 0.1 * dx);
}
}  // namespace

TEST_CASE("CPU and CUDA backends agree on the dam break", "[gpu]") {
    REQUIRE(cudaAvailable());
    const Scene scene = test::loadConfig("dam_break.json");
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    checkParity(scene, 400, cpu, gpu);
}

TEST_CASE("CPU and CUDA backends agree on heat conduction (a dam break on a hot floor)", "[gpu]") {
    // The heat module on top of the flow: water at 280 K on a floor held at 360 K, conducting
    // strongly enough (k = 600 W/(m K)) that the floor warms the water within 400 steps.
    // Temperatures follow positions, so they may differ by what 1 % of a spacing moves across
    // the floor's gradient: within 1 % of the 80 K range.
    REQUIRE(cudaAvailable());
    const Scene scene = test::loadConfig("dam_break.json",
                                         {"materials.water.conductivity=600", "materials.water.heat_capacity=4186",
                                          "sources.0.temperature=280", "boundaries.1.temperature=360",
                                          "boundaries.1.conductivity=600"});
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    checkParity(scene, 400, cpu, gpu);
    const std::vector<float> T = cpu.particles().downloadFloats("temperature");
    const double warmest = *std::max_element(T.begin(), T.end());
    const double worst = maxDifference(cpu, gpu, "temperature", nullptr);
    WARN("heat: warmest particle " << warmest << " K; CPU and CUDA temperatures within " << worst << " K");
    CHECK(warmest > 281.0);
    CHECK(worst < 0.8);
}

TEST_CASE("CPU and CUDA backends agree on melting (the butter bunny at 4 mm)", "[gpu]") {
    // Heat, phase change and the phase-blended stress together: the bunny starts 1 K below its
    // melting point with 100 times the scene's conductivity, so that its lowest layers melt
    // within the 400 steps. The melt (sum of 1 - eta) and the temperatures follow positions.
    REQUIRE(cudaAvailable());
    const Scene scene = test::loadConfig("butter_bunny.json", {"simulation.particle_spacing=0.004",
                                                               "materials.butter.conductivity=1700",
                                                               "sources.0.temperature=304"});
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    checkParity(scene, 400, cpu, gpu);
    auto melt = [](const Simulation& s) {
        double sum = 0.0;
        for (float eta : s.particles().downloadFloats("phase")) sum += 1.0 - eta;
        return sum;
    };
    const double cpuMelt = melt(cpu), gpuMelt = melt(gpu);
    const double worst = maxDifference(cpu, gpu, "temperature", nullptr);
    WARN("melting: " << cpuMelt << " particles' worth melted on the CPU, " << gpuMelt
                     << " on CUDA; temperatures within " << worst << " K");
    CHECK(cpuMelt > 50.0);
    CHECK(std::fabs(gpuMelt - cpuMelt) < 0.01 * cpuMelt);
    CHECK(worst < 1.2);  // 1 % of the 116 K between the bunny and the plate
}

TEST_CASE("CPU and CUDA backends agree on concentrations (a separating mixture)", "[gpu]") {
    // tests/cahn_hilliard_test.cpp's box at chi = 3 from a mixture varying along x and z: the
    // concentrations at rest, exchanged over 300 steps of about two diffusion substeps each.
    REQUIRE(cudaAvailable());
    nlohmann::json material{{"kind", "fluid"}, {"density", 1000}, {"speed_of_sound", 1},
                            {"concentration_mobility", 1e-3}, {"molar_volume", 2437.4},
                            {"mixing_energy", 3.0}, {"concentration_interface_energy", 4.6e-3}};
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "mixture",
      "simulation": {"particle_spacing": 0.005, "fps": 10, "frames": 1, "gravity": [0, 0, 0]},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.12, 0.12, 0.02], "material": "a"}]
    })");
    j["materials"] = {{"a", material}, {"b", material}};
    const Scene scene = parseScene(j);
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    for (Simulation* s : {&cpu, &gpu}) {
        const std::vector<float> x = s->particles().downloadFloats(field::position);
        std::vector<float> c(2 * (x.size() / 3));
        for (std::size_t i = 0; i < c.size() / 2; ++i) {
            c[2 * i] = 0.5f + 0.05f * std::sin(97.0f * x[3 * i]) * std::cos(61.0f * x[3 * i + 1] + 300.0f * x[3 * i + 2]);
            c[2 * i + 1] = 1.0f - c[2 * i];
        }
        s->particles().uploadFloats("concentration", c);
    }
    // At rest the pressure terms, c0^2 (drho / rho) / h, are of order 1 m/s^2 at the box's faces
    // and cancel to some 1e-5 m/s^2 (measured 1.3e-5 on each backend, 1.4e-5 apart on an H200):
    // their rounding, which the floor of 1 m/s^2 takes.
    checkParity(scene, 300, cpu, gpu, 1.0);
    const double worst = maxDifference(cpu, gpu, "concentration", nullptr);
    WARN("concentrations: CPU and CUDA within " << worst);
    CHECK(worst < 1e-3);
}

TEST_CASE("CPU and CUDA backends agree on mixtures (23) in motion", "[gpu]") {
    // Two columns of mixed liquids (1000 and 3000 kg/m^3, different conductivities and heat
    // capacities) collapsing onto a floor held at 360 K, exchanging concentrations: the mixture
    // densities, viscosities, conductivities and heat capacities on both backends.
    REQUIRE(cudaAvailable());
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "mixed_dam",
      "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1},
      "materials": {
        "a": {"kind": "fluid", "density": 1000, "conductivity": 300, "heat_capacity": 4000,
              "concentration_mobility": 1e-9},
        "b": {"kind": "fluid", "density": 3000, "conductivity": 100, "heat_capacity": 1000,
              "concentration_mobility": 1e-9}
      },
      "sources": [
        {"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.3, 0.1], "material": "a",
         "concentration": {"a": 0.8, "b": 0.2}, "temperature": 280},
        {"shape": "box", "min": [0.1, 0, 0], "max": [0.2, 0.3, 0.1], "material": "b",
         "concentration": {"a": 0.2, "b": 0.8}, "temperature": 300}
      ],
      "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.6, 0.4, 0.1], "open": ["+y"],
                      "temperature": 360, "conductivity": 300}]
    })");
    const Scene scene = parseScene(j);
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    checkParity(scene, 400, cpu, gpu);
    const double temperatures = maxDifference(cpu, gpu, "temperature", nullptr);
    const double concentrations = maxDifference(cpu, gpu, "concentration", nullptr);
    WARN("mixtures: temperatures within " << temperatures << " K, concentrations within " << concentrations);
    CHECK(temperatures < 0.8);  // 1 % of the 80 K range, as for heat alone
    CHECK(concentrations < 1e-3);
}

TEST_CASE("CPU and CUDA backends agree on the jelly on the sph operators", "[gpu]") {
    checkJellyParity({"materials.elastic_jelly.stress_operators=sph", "materials.plastic_jelly_soft.stress_operators=sph",
                      "materials.plastic_jelly_firm.stress_operators=sph"});
}

TEST_CASE("CPU and CUDA backends agree on the jelly with the quadratic fit (walls in the fit)", "[gpu]") {
    checkJellyParity({"materials.elastic_jelly.stress_operators=quadratic_fit",
                      "materials.elastic_jelly.artificial_stress=0.3",
                      "materials.plastic_jelly_soft.stress_operators=quadratic_fit",
                      "materials.plastic_jelly_firm.stress_operators=quadratic_fit"});
}

TEST_CASE("CPU and CUDA backends agree on the quadratic fit (spinning elastic cube)", "[gpu]") {
    // The solids' second set of operators (kernels/solid_operators.h): a free cube spun at two
    // turns a second, as in rotating_cube_test.cpp; 600 steps are about a third of a turn.
    REQUIRE(cudaAvailable());
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "spinning_cube_quadratic_fit",
      "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"cube": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e4, "poisson_ratio": 0.3,
                            "stress_operators": "quadratic_fit"}},
      "sources": [{"shape": "box", "min": [-0.05, -0.05, -0.05], "max": [0.05, 0.05, 0.05], "material": "cube",
                   "angular_velocity": [0, 0, 12.566]}]
    })");
    const Scene scene = parseScene(j);
    Simulation cpu(buildSetup(scene, Backend::Cpu)), gpu(buildSetup(scene, Backend::Cuda));
    checkParity(scene, 600, cpu, gpu);
}

TEST_CASE("the grid sampler gives the same fields on both backends", "[gpu][vdb]") {
    // The jelly's three bodies at its own spacing, sampled at voxel-like points across them:
    // one kernel sum per point, so the backends differ by float rounding only (1e-5 relative).
    const Scene scene = test::loadConfig("jelly.json");
    Simulation sim(buildSetup(scene, Backend::Cpu));
    const std::vector<uint32_t> x = sim.particles().downloadWords(field::position);
    const std::vector<uint32_t> m = sim.particles().downloadWords(field::mass);
    const std::vector<uint32_t> mat = sim.particles().downloadWords(field::material);
    const std::vector<uint32_t> u = sim.particles().downloadWords(field::velocity);
    std::vector<Vec3> points;
    for (float px = 0.0f; px < 0.6f; px += 0.0037f)
        for (float py = 0.12f; py < 0.28f; py += 0.0041f) points.push_back(Vec3{px, py, 0.1f});
    FieldSampler cpu(Backend::Cpu, sim.kernel()), gpu(Backend::Cuda, sim.kernel());
    cpu.setParticles(x, m, mat, u);
    gpu.setParticles(x, m, mat, u);
    const SampledFields a = cpu.sample(points, {0, 2}, true), b = gpu.sample(points, {0, 2}, true);
    double worst = 0.0, largest = 0.0;
    for (std::size_t k = 0; k < points.size(); ++k) {
        worst = std::max({worst, std::fabs(double(a.density[k]) - b.density[k]),
                          std::fabs(double(a.materialDensity[0][k]) - b.materialDensity[0][k]),
                          std::fabs(double(a.materialDensity[1][k]) - b.materialDensity[1][k])});
        largest = std::max(largest, double(a.density[k]));
    }
    WARN("sampled " << points.size() << " points: largest density difference " << worst << " of " << largest);
    CHECK(largest > 900.0);
    CHECK(worst < 1e-5 * largest);
}

TEST_CASE("the CUDA backend is deterministic, and a restored state continues bit for bit", "[gpu]") {
    // No atomics in the step: CUB's radix sort is stable and a max-reduction's result does not
    // depend on its order, so two GPU runs of one scene must agree in every bit, and a run
    // restored from a saved state (what --resume does) must continue as if never stopped.
    REQUIRE(cudaAvailable());
    const Scene scene = test::loadConfig("jelly.json", {"simulation.particle_spacing=0.008"});
    const SimulationSetup setup = buildSetup(scene, Backend::Cuda);
    auto advance = [](Simulation& sim, int steps) {
        for (int s = 0; s < steps; ++s) sim.step(sim.chooseTimeStep());
    };
    Simulation whole(setup), first(setup);
    whole.initialize();
    first.initialize();
    advance(whole, 1500);  // through the impact, where contact and yield switch
    advance(first, 700);
    const SimulationState saved = first.saveState();
    Simulation resumed(setup);
    resumed.initialize();
    resumed.restoreState(saved);
    advance(resumed, 800);
    advance(first, 800);
    const SimulationState a = whole.saveState(), b = first.saveState(), c = resumed.saveState();
    CHECK(a.time == b.time);
    CHECK(a.time == c.time);
    for (const auto& [name, words] : a.particles) {
        INFO("field " << name);
        CHECK(words == b.particles.at(name));
        CHECK(words == c.particles.at(name));
    }
}
