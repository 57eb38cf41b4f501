// Elastic cantilever (after Gray, Monaghan & Swift 2001): a beam of square section h, length
// L = 10 h, clamped at one end (a block of held particles of the same material), set moving in
// its first bending mode. Its period must match Euler-Bernoulli theory,
//   omega_1 = (1.8751 / L)^2 sqrt(E I / (rho A)),  I / A = h^2 / 12,
// within 5 % at 8 particles across: shear and rotary inertia lower the true frequency of a beam
// this slender by about 1 %, the clamp's compliance a little more; the rest is the method's
// error, which falls as the spacing (README). CI-sized at 5 across, within 10 %: the method's
// error there is 7 %, and the first-order fit ran 34 % long at 4 across and 17 % at 6.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "tests/study_support.h"

using namespace mmsim;

namespace {

struct CantileverResult {
    double period = 0.0;           // Euler-Bernoulli's, s
    double measured = 0.0;         // s; 0 if the tip never came back through rest
    double peak = 0.0;             // m, the tip's largest deflection
    double linearAmplitude = 0.0;  // V0 / omega, m
    test::StudyRun run;
};

CantileverResult runCantilever(int across, double cfl = 0.4) {
    const auto start = std::chrono::steady_clock::now();
    const double L = 0.2, h = 0.02, E = 2e6, rho = 1000.0, dx = h / across;
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "cantilever",
      "simulation": {"fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"beam": {"kind": "elastic", "density": 1000, "youngs_modulus": 2e6, "poisson_ratio": 0.3}},
      "sources": [
        {"shape": "box", "min": [-0.03, 0, 0], "max": [0, 0.02, 0.02], "material": "beam", "fixed": true},
        {"shape": "box", "min": [0, 0, 0], "max": [0.2, 0.02, 0.02], "material": "beam"}
      ]
    })");
    j["simulation"]["particle_spacing"] = dx;
    j["simulation"]["cfl"] = cfl;
    const Scene scene = parseScene(j);
    SimulationSetup setup = buildSetup(scene, test::backend());

    // First-mode shape f(x) (clamped-free, kL = 1.8751), normalised to 1 at the tip.
    const double kL = 1.87510407, k = kL / L;
    const double sigma = (std::cos(kL) + std::cosh(kL)) / (std::sin(kL) + std::sinh(kL));
    auto mode = [&](double x) {
        return (std::cos(k * x) - std::cosh(k * x)) - sigma * (std::sin(k * x) - std::sinh(k * x));
    };
    const double tipShape = mode(L), V0 = 0.02;  // m/s at the tip: amplitude about h / 20
    for (std::size_t i = 0; i < setup.position.size(); ++i)
        if (!setup.sourceValues[setup.sourceOf[i]].flag("fixed"))
            setup.velocity[i].y = float(V0 * mode(setup.position[i].x) / tipShape);

    const double omega = (kL / L) * (kL / L) * std::sqrt(E * h * h / (12.0 * rho));
    const double period = 2.0 * 3.14159265358979 / omega;
    CantileverResult r;
    r.period = period;
    r.linearAmplitude = V0 / omega;
    Simulation sim(setup);
    sim.initialize();

    // The tip: the particles of the beam's last layer at the start, followed by id.
    std::vector<uint32_t> tip;
    {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        for (std::size_t i = 0; i < x.size(); ++i)
            if (x[i].x > L - dx) tip.push_back(ids[i]);
    }
    auto tipDeflection = [&]() {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        std::vector<float> yById(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) yById[ids[i]] = x[i].y;
        double sum = 0.0;
        for (uint32_t id : tip) sum += yById[id];
        return sum / double(tip.size());
    };
    const double rest = tipDeflection();
    // Sample the tip and find its first return through rest, half a period after the start
    // (released at rest position with the mode's velocity).
    double tPrev = 0.0, yPrev = 0.0, measured = 0.0, peak = 0.0;
    for (int s = 1; s <= 140 && measured == 0.0; ++s) {
        const double t = s * period / 200.0;
        sim.advanceTo(t);
        const double y = tipDeflection() - rest;
        peak = std::max(peak, y);
        if (yPrev > 0.0 && y <= 0.0) measured = 2.0 * (tPrev + (t - tPrev) * yPrev / (yPrev - y));
        tPrev = t;
        yPrev = y;
    }
    r.measured = measured;
    r.peak = peak;
    r.run = {long(sim.particles().size()), long(sim.stats().steps), test::secondsSince(start),
             measured > 0.0 ? std::fabs(measured / period - 1.0) : 1.0};
    return r;
}

}  // namespace

TEST_CASE("cantilever beam oscillates at its first-mode frequency", "[validation][solid]") {
    const int across = test::ciOrFull(5, 8);  // CI-sized: 1/7 of the particle-steps
    const CantileverResult c = runCantilever(across);
    const double period = c.period, measured = c.measured, peak = c.peak;
    MMSIM_MEASURED(across << " across: analytic period " << period << " s, measured " << measured << " s, tip amplitude " << peak
                            << " m (V0 / omega = " << c.linearAmplitude << " m)");
    REQUIRE(measured > 0.0);
    CHECK(std::fabs(measured - period) / period < test::ciOrFull(0.10, 0.05));
    // It is a bending oscillation of the expected size, not a drift: the amplitude is within a
    // factor 1.5 of the linear theory's V0 / omega.
    CHECK(peak > c.linearAmplitude / 1.5);
    CHECK(peak < c.linearAmplitude * 1.5);
}

TEST_CASE("study: cantilever period against Euler-Bernoulli", "[.study]") {
    // 2 to 16 particles across the 2 cm beam (spacings 1 cm to 1.25 mm).
    for (const double dx : test::studyLadder(0.01))
        for (const double cfl : test::studyCfls())
            test::reportStudy("cantilever", "|period / Euler-Bernoulli's - 1|", "1", dx, cfl,
                              runCantilever(int(std::lround(0.02 / dx)), cfl).run);
}
