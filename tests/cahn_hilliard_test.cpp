// Concentrations (modules/concentration_module.cpp, kernels/cahn_hilliard.h) in a closed box of
// particles at rest with no gravity, from a random half-and-half mixture of two materials.
// With R T / V_M = 1 J/m^3 and the regular-solution term chi c_a c_b, the mixture's free energy
// f = c_a ln c_a + c_b ln c_b + chi c_a c_b is concave at c = 1/2 for chi > 2: the mixture then
// separates (spinodal decomposition, Cahn & Hilliard 1958), and for chi < 2 it stays mixed.
// Linearised about c = 1/2 with the degenerate mobility L c (1 - c), a mode of wavenumber k
// grows at sigma = L k^2 (chi / 2 - 1 - xi^2 k^2 / 2) (the pair sums of kernels/cahn_hilliard.h
// with Lambda = 1/2: D lap c + L / 4 lap (mu'_a - mu'_b)): at chi = 3 and xi^2 = 0.5 h^2 the
// fastest has a wavelength of about 8 spacings and grows e-fold in 0.08 s at L = 1e-3. A single
// mode at chi = 1 decays at that rate, which the last two cases measure.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "kernels/cahn_hilliard.h"
#include "modules/concentration_module.h"
#include "tests/study_support.h"

using namespace mmsim;
using nlohmann::json;

namespace {

constexpr double kSpacing = 0.005, kSupport = 2.6 * kSpacing, kXi2 = 0.5 * (0.5 * kSupport) * (0.5 * kSupport);

Simulation mixtureBox(double chi, unsigned seed) {
    json material{{"kind", "fluid"},
                  {"density", 1000},
                  {"speed_of_sound", 1},
                  {"concentration_mobility", 1e-3},
                  {"molar_volume", kGasConstant * 293.15},  // R T / V_M = 1 J/m^3
                  {"mixing_energy", chi},
                  {"concentration_interface_energy", std::sqrt(kXi2)}};
    json d = json::parse(R"({
      "name": "mixture",
      "simulation": {"particle_spacing": 0.005, "fps": 10, "frames": 1, "gravity": [0, 0, 0]},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.12, 0.12, 0.02], "material": "a"}]
    })");
    d["materials"] = {{"a", material}, {"b", material}};
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    std::mt19937 random(seed);
    std::uniform_real_distribution<float> noise(-0.05f, 0.05f);
    std::vector<float> c = sim.particles().downloadFloats(field::concentration);
    for (std::size_t i = 0; i < c.size() / 2; ++i) {
        c[2 * i] = 0.5f + noise(random);
        c[2 * i + 1] = 1.0f - c[2 * i];
    }
    sim.particles().uploadFloats(field::concentration, c);
    sim.initialize();
    return sim;
}

struct Measures {
    double massA, massB;  // sum m c_m, kg
    double energy;        // the discrete free energy, J
    double spread;        // standard deviation of c_a
    double worstSum;      // largest |sum_m c_m - 1|
    double lowest, highest;
};

/// E = sum_i V_i f(c_i) + xi^2 / 4 sum_i sum_j V_i V_j |c_i - c_j|^2 w_ij, whose gradient in
/// c_i / V_i is mu = f' - xi^2 lap c with the module's own Laplacian (w_ij of brookshawWeight).
Measures measure(const Simulation& sim, double chi) {
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> c = sim.particles().downloadFloats(field::concentration);
    const std::vector<float> m = sim.particles().downloadFloats(field::mass);
    const std::vector<float> rho = sim.particles().downloadFloats(field::density);
    const KernelParams kernel = makeKernelParams(float(kSupport));
    Measures r{0, 0, 0, 0, 0, 1, 0};
    double mean = 0.0, square = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double a = c[2 * i], b = c[2 * i + 1], V = m[i] / rho[i];
        r.massA += m[i] * a;
        r.massB += m[i] * b;
        auto xlnx = [](double v) { return v > 0.0 ? v * std::log(v) : 0.0; };
        r.energy += V * (xlnx(a) + xlnx(b) + chi * a * b);
        mean += a;
        square += a * a;
        r.worstSum = std::max(r.worstSum, std::fabs(a + b - 1.0));
        r.lowest = std::min({r.lowest, a, b});
        r.highest = std::max({r.highest, a, b});
        for (std::size_t j = 0; j < x.size(); ++j) {
            const Vec3 xij = x[i] - x[j];
            const float r2 = dot(xij, xij);
            if (i == j || r2 >= kernel.H * kernel.H) continue;
            const double Vj = m[j] / rho[j], da = a - c[2 * j], db = b - c[2 * j + 1];
            r.energy += 0.25 * kXi2 * V * Vj * (da * da + db * db) * brookshawWeight(kernel, xij, r2);
        }
    }
    mean /= double(x.size());
    r.spread = std::sqrt(std::max(0.0, square / double(x.size()) - mean * mean));
    return r;
}

struct History {
    Measures first, last;
    double largestRise = 0.0;  // of the free energy between checks, relative to |E0|
    /// The larger relative change of the two materials' masses.
    double massChange() const {
        return std::max(std::fabs(last.massA / first.massA - 1.0), std::fabs(last.massB / first.massB - 1.0));
    }
};

History run(double chi) {
    Simulation sim = mixtureBox(chi, 11);
    History h;
    h.first = measure(sim, chi);
    Measures previous = h.first;
    for (int k = 1; k <= 10; ++k) {
        sim.advanceTo(0.1 * k);
        const Measures now = measure(sim, chi);
        h.largestRise = std::max(h.largestRise, (now.energy - previous.energy) / std::fabs(h.first.energy));
        CHECK(now.worstSum < 1e-6);
        CHECK(now.lowest >= 0.0);
        CHECK(now.highest <= 1.0);
        previous = now;
    }
    h.last = previous;
    return h;
}

/// A single mode c_a = 1/2 + A cos(k x) in a box one wavelength long (the mode's slope is zero
/// at both ends, where nothing flows), 0.024 m wide and deep, chi = 1 and xi = 0.1 wavelengths
/// (its term is 0.2 of the 0.7 in the bracket of sigma): its measured decay rate against the
/// linearised one.
struct ModeDecay {
    double rate = 0.0, exact = 0.0;  // 1/s
    test::StudyRun run;
};

ModeDecay decayOfMode(double dx, Backend backend) {
    constexpr double length = 0.048, width = 0.024, xi = 0.0048, chi = 1.0, mobility = 1e-4, amplitude = 0.05;
    const auto start = std::chrono::steady_clock::now();
    json material{{"kind", "fluid"},
                  {"density", 1000},
                  {"speed_of_sound", 1},
                  {"concentration_mobility", mobility},
                  {"molar_volume", kGasConstant * 293.15},  // R T / V_M = 1 J/m^3
                  {"mixing_energy", chi},
                  {"concentration_interface_energy", xi}};
    json d = json::parse(R"({"name": "mode", "simulation": {"fps": 10, "frames": 1, "gravity": [0, 0, 0]}})");
    d["simulation"]["particle_spacing"] = dx;
    d["sources"] = {{{"shape", "box"}, {"min", {0, 0, 0}}, {"max", {length, width, width}}, {"material", "a"}}};
    d["materials"] = {{"a", material}, {"b", material}};
    Simulation sim(buildSetup(parseScene(d), backend));
    const double k = 2.0 * M_PI / length;
    std::vector<Vec3> x = test::positionsOf(sim);
    std::vector<float> c = sim.particles().downloadFloats(field::concentration);
    for (std::size_t i = 0; i < x.size(); ++i) {
        c[2 * i] = float(0.5 + amplitude * std::cos(k * x[i].x));
        c[2 * i + 1] = 1.0f - c[2 * i];
    }
    sim.particles().uploadFloats(field::concentration, c);
    sim.initialize();
    // ln A(t) of the box's core (the middle half of its width and depth: the surface layers
    // decay the mode at their own rate) at five
    // times, after the first 0.02 s, fitted by a line. The amplitude of 0.05 keeps a substep's
    // change of c at 1 mm a dozen float steps of 0.5 (at 0.01: two, and the rate 3 % off).
    double st = 0, sa = 0, stt = 0, sta = 0;
    for (int s = 1; s <= 5; ++s) {
        const double t = 0.02 * s;
        sim.advanceTo(t);
        x = test::positionsOf(sim);
        c = sim.particles().downloadFloats(field::concentration);
        double mean = 0.0, along = 0.0, norm = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) mean += c[2 * i];
        mean /= double(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (std::fabs(x[i].y - 0.5 * width) > 0.26 * width || std::fabs(x[i].z - 0.5 * width) > 0.26 * width) continue;
            const double mode = std::cos(k * x[i].x);
            along += (c[2 * i] - mean) * mode;
            norm += mode * mode;
        }
        const double a = std::log(along / norm);
        st += t, sa += a, stt += t * t, sta += t * a;
    }
    ModeDecay r;
    r.rate = (5.0 * sta - st * sa) / (5.0 * stt - st * st);
    r.exact = mobility * k * k * (0.5 * chi - 1.0 - 0.5 * xi * xi * k * k);
    r.run = {long(x.size()), long(sim.stats().steps), test::secondsSince(start), std::fabs(r.rate / r.exact - 1.0)};
    return r;
}

}  // namespace

TEST_CASE("a single mode decays at the rate of the linearised Cahn-Hilliard equation", "[validation][concentration]") {
    // 12 spacings across the box's width, 24 a wavelength. Within 3 %: Brookshaw's Laplacian on
    // a lattice at H = 2.6 spacings, scaled to its full moment (brookshawScale), is 0.8 % low at
    // 24 spacings a wavelength, and the gradient term takes it twice. Measured 0.6 % (8.3 % at
    // 4 mm, where the core is 1.5 spacings from the surface; 1.1 % at 1 mm). The
    // gradient term taken half as large (xi^2 k^2 / 4) is 15 % off; the whole box's mean, its
    // outer layers included, decays 6 % faster (13 % slower before the scale at the surface).
    const ModeDecay m = decayOfMode(0.002, Backend::Cpu);
    MMSIM_MEASURED("mode at dx = 2 mm: decays at " << m.rate << " 1/s against " << m.exact << " (" << m.run.error * 100
                                                   << " %), " << m.run.particles << " particles, " << m.run.steps
                                                   << " steps");
    CHECK(m.run.error < 0.03);
}

TEST_CASE("study: Cahn-Hilliard decay of a mode", "[.study]") {
    // The mode of the case above at 4 mm to 1 mm (0.5 mm on a GPU): 12 to 96 spacings a
    // wavelength. One CFL factor: the diffusion substeps set the concentrations' step.
    for (const double dx : test::studyLadder(0.004)) {
        const ModeDecay m = decayOfMode(dx, test::backend());
        test::reportStudy("cahn_hilliard", "relative error of the decay rate of a mode", "1", dx, 0.4, m.run);
    }
}

TEST_CASE("a mixture whose free energy is concave separates, conserving each material's mass",
          "[validation][concentration]") {
    const History h = run(3.0);
    const double massChange = h.massChange();
    MMSIM_MEASURED("chi = 3: spread of c_a " << h.first.spread << " -> " << h.last.spread << "; free energy "
                                             << h.first.energy << " -> " << h.last.energy << " J (largest rise "
                                             << h.largestRise << " of |E0|); mass change " << massChange);
    CHECK(massChange < 1e-6);
    CHECK(h.largestRise <= 1e-6);
    CHECK(h.last.energy < h.first.energy);
    // Separated: from the noise's 0.029 towards the two phases of the miscibility gap
    // (c = 0.07 and 0.93 at chi = 3: spread 0.43 when complete).
    CHECK(h.last.spread > 0.2);
    // ... and no further: the common tangent of f at chi = 3 puts the poorer phase at c = 0.071.
    CHECK(h.last.lowest > 0.06);
}

TEST_CASE("a mixture whose free energy is convex stays mixed", "[validation][concentration]") {
    const History h = run(1.0);
    const double massChange = h.massChange();
    MMSIM_MEASURED("chi = 1: spread of c_a " << h.first.spread << " -> " << h.last.spread << "; free energy "
                                             << h.first.energy << " -> " << h.last.energy << " J (largest rise "
                                             << h.largestRise << " of |E0|); mass change " << massChange);
    CHECK(massChange < 1e-6);
    CHECK(h.largestRise <= 1e-6);
    CHECK(h.last.spread < 0.5 * h.first.spread);
}

TEST_CASE("concentrations start pure, reach the caches and need the keys they name", "[unit][concentration]") {
    // Each particle starts as its own material; a scene without concentration keys has no field.
    json d = json::parse(R"({
      "name": "two",
      "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1},
      "materials": {"water": {"kind": "fluid", "density": 1000, "concentration_mobility": 1e-12},
                    "syrup": {"kind": "fluid", "density": 1300}},
      "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.03, 0.03, 0.03], "material": "syrup"},
                  {"shape": "box", "min": [0.03, 0, 0], "max": [0.06, 0.03, 0.03], "material": "water"}]
    })");
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    const std::vector<float> c = sim.particles().downloadFloats(field::concentration);
    const std::vector<uint32_t> material = sim.particles().downloadWords(field::material);
    REQUIRE(c.size() == 2 * material.size());
    for (std::size_t i = 0; i < material.size(); ++i) {
        CHECK(c[2 * i + material[i]] == 1.0f);
        CHECK(c[2 * i + 1 - material[i]] == 0.0f);
    }
    CHECK(sim.particles().spec(field::concentration).exported == FieldExport::Always);
    d["materials"]["water"].erase("concentration_mobility");
    Simulation plain(buildSetup(parseScene(d), Backend::Cpu));
    CHECK_FALSE(plain.particles().has(field::concentration));
}
