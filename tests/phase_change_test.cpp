// Phase change (modules/phase_change_module.cpp, kernels/phase_field.h) on bodies at rest with
// no gravity, so that only temperature and phase evolve, and on bodies that move, for the
// blend of stress, tension and viscosity by phase.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <nlohmann/json.hpp>
#include <random>

#include "kernels/phase_field.h"
#include "kernels/sph_stress_operators.h"
#include "modules/heat_module.h"
#include "modules/solid_stress_module.h"
#include "solver/errors.h"
#include "tests/study_support.h"

using namespace mmsim;
using nlohmann::json;

namespace {

/// An elastic material that melts at 300 K with latent heat 200 J/kg, heat capacity 1 J/(kg K)
/// and conductivity 16.9 W/(m K) at 1000 kg/m^3 (diffusivity 0.0169 m^2/s, the heat tests'):
/// fronts move several spacings in a few hundred steps.
json meltingMaterial(double mobility = 1.0) {
    return json{{"kind", "elastic"},         {"density", 1000},       {"youngs_modulus", 1000},
                {"poisson_ratio", 0.3},      {"conductivity", 16.9},  {"heat_capacity", 1.0},
                {"phase_mobility", mobility}, {"transition_temperature", 300}, {"latent_heat", 200}};
}

json restingScene() {
    return json::parse(R"({
      "name": "phase",
      "simulation": {"particle_spacing": 0.01, "fps": 10, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {},
      "sources": []
    })");
}

/// The root of lambda e^(lambda^2) erf(lambda) = St / sqrt(pi), the one-phase Stefan problem's
/// front constant (Alexiades & Solomon 1993, section 2.1; Carslaw & Jaeger 1959, section 11.2),
/// by bisection: the left side increases with lambda.
double stefanLambda(double St) {
    double lo = 0.0, hi = 3.0;
    for (int k = 0; k < 100; ++k) {
        const double mid = 0.5 * (lo + hi);
        (mid * std::exp(mid * mid) * std::erf(mid) < St / std::sqrt(M_PI) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

struct Enthalpy {
    double latentPerMass;  // signed: the solid fraction's share of the enthalpy sum m (c T - L eta)
    double heatCapacity;
};

double enthalpyOf(const Simulation& sim, const std::vector<Enthalpy>& materials) {
    const std::vector<float> T = sim.particles().downloadFloats(field::temperature);
    const std::vector<float> eta = sim.particles().downloadFloats(field::phase);
    const std::vector<float> m = sim.particles().downloadFloats(field::mass);
    const std::vector<uint32_t> mat = sim.particles().downloadWords(field::material);
    double sum = 0.0;
    for (std::size_t i = 0; i < T.size(); ++i)
        sum += double(m[i]) * (materials[mat[i]].heatCapacity * T[i] - materials[mat[i]].latentPerMass * eta[i]);
    return sum;
}

}  // namespace

namespace {

struct StefanResult {
    double worst = 0.0;     // largest |front / exact - 1| over the times
    double seconds = 0.0;   // wall time of the run
    bool gainedHeat = false;
    long particles = 0, steps = 0;
};

// One-phase Stefan problem: the solid starts at its melting point, the wall is held at
// T_m + St L / c with St = 0.5 (lambda = 0.4648), so that only the melt conducts. The held
// plane is the first wall layer's centres, half a spacing behind the wall's face
// (tests/heat_conduction_test.cpp), and the front is the melt's thickness, sum (1 - eta) dx
// along the bar, from that plane. The mobility makes the transition fast against the front
// (a layer melts at most 1 K above T_m), so that the front is heat-limited as in Stefan's.
// The bar is `length` x `across` x `across` spacings on a wall 3 deep.
StefanResult stefanRun(double dx, const std::vector<double>& times, int length = 30, int across = 14,
                       const std::string& kernel = "cubic_spline") {
    json d = restingScene();
    d["simulation"]["particle_spacing"] = dx;
    d["simulation"]["kernel"] = kernel;
    d["materials"]["butter"] = meltingMaterial();
    d["sources"] = json::array({json{{"shape", "box"}, {"min", {3 * dx, 0, 0}}, {"max", {(3 + length) * dx, across * dx, across * dx}},
                                     {"material", "butter"}, {"temperature", 300}}});
    d["boundaries"] = json::array({json{{"shape", "box"}, {"min", {0, 0, 0}}, {"max", {3 * dx, across * dx, across * dx}},
                                        {"mode", "solid"}, {"temperature", 400}, {"conductivity", 16.9}}});
    const auto start = std::chrono::steady_clock::now();
    Simulation sim(buildSetup(parseScene(d), test::backend()));
    sim.initialize();
    const double a = 16.9 / 1000.0, lambda = stefanLambda(0.5);
    const double h0 = enthalpyOf(sim, {{200.0, 1.0}});
    StefanResult r;
    for (const double t : times) {
        sim.advanceTo(t);
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<float> eta = sim.particles().downloadFloats(field::phase);
        double melt = 0.0;
        int core = 0;
        for (std::size_t i = 0; i < x.size(); ++i) {
            // The bar's core, within 3.5 cm of its axis (at 1 cm and 14 across, 3.5 spacings from
            // its sides), where the problem is one-dimensional.
            const double axis = 0.5 * across * dx;
            if (std::fabs(x[i].y - axis) > 0.0351 || std::fabs(x[i].z - axis) > 0.0351) continue;
            if (x[i].x < 3.5 * dx + 1e-6) ++core;
            melt += (1.0 - eta[i]) * dx;
        }
        const double front = 0.5 * dx + melt / core;
        const double exact = 2.0 * lambda * std::sqrt(a * t);
        MMSIM_MEASURED("Stefan front at dx = " << dx << " m, t = " << t << " s: " << front << " m, exact " << exact
                                               << " m (" << 100.0 * (front / exact - 1.0) << " %)");
        r.worst = std::max(r.worst, std::fabs(front / exact - 1.0));
    }
    r.seconds = test::secondsSince(start);
    r.gainedHeat = enthalpyOf(sim, {{200.0, 1.0}}) > h0;
    r.particles = sim.particles().size();
    r.steps = long(sim.stats().steps);
    return r;
}

}  // namespace

TEST_CASE("a slab on a hot wall melts with the Stefan front 2 lambda sqrt(a t)", "[validation][phase]") {
    // CI-sized: 1 cm spacing, 30 x 14 x 14. The full length (error against run time) keeps the
    // bar 0.16 m long and 0.14 m across at 2 cm, 1 cm and 5 mm.
    // Both smoothing kernels (the melting scenes use Wendland C2).
    const std::string kernel = GENERATE(as<std::string>(), "cubic_spline", "wendland_c2");
    INFO("kernel " << kernel);
    double coarser = 1.0;
    for (const double dx : test::ciOrFull(std::vector<double>{0.01}, std::vector<double>{0.02, 0.01, 0.005})) {
        const bool full = test::fullValidation();
        const StefanResult r = full ? stefanRun(dx, {0.1, 0.2, 0.3}, int(std::lround(0.16 / dx)), int(std::lround(0.14 / dx)), kernel)
                                    : stefanRun(dx, {0.1, 0.2, 0.3}, 30, 14, kernel);
        MMSIM_MEASURED("Stefan at dx = " << dx << " m: worst " << 100.0 * r.worst << " % in " << r.seconds
                                         << " s wall (CPU)");
        // 5 %: the held plane's offset and the SPH Laplacian on a lattice of H = 2.6 spacings
        // (the erf tests' 1 % of the jump), over a front a few spacings deep (measured 0.9 %;
        // 2.4 % before the Laplacian's scale at the surface, brookshawScale).
        CHECK(r.worst < 0.05);
        if (full) CHECK(r.worst < coarser);
        coarser = r.worst;
        // What came in through the wall is the enthalpy gained: it must be positive and the melt
        // must hold it (a latent term of the wrong sign heats the melt instead of cooling it).
        CHECK(r.gainedHeat);
    }
}

TEST_CASE("study: Stefan front of a slab melting on a hot wall", "[.study]") {
    // The full-length bar, 0.16 m long and 0.14 m across, 4 cm to 5 mm (2.5 mm on a GPU).
    // One CFL factor: the step is the diffusion limit's or the solid's, as in the conduction study.
    for (const double dx : test::studyLadder(0.04)) {
        const StefanResult r = stefanRun(dx, {0.1, 0.2, 0.3}, int(std::lround(0.16 / dx)), int(std::lround(0.14 / dx)));
        test::reportStudy("stefan", "worst |front / exact - 1| at 0.1, 0.2 and 0.3 s", "%", dx, 0.4,
                          {r.particles, r.steps, r.seconds, 100.0 * r.worst});
    }
}

TEST_CASE("phase change conserves enthalpy and keeps the solid fraction in [0, 1] from random states",
          "[validation][phase]") {
    // A closed box with no walls: two materials, one that melts (q = eta) and one that sets
    // (q = eta^2 (3 - 2 eta)), random temperatures around their transitions and random solid
    // fractions, conduction between them. The enthalpy sum m (c T - L eta) (L negative for the
    // one that sets) changes only by conduction, which conserves sum m c T: it is conserved.
    json d = restingScene();
    d["materials"]["butter"] = meltingMaterial(1.0);
    json egg = meltingMaterial(1.0);
    egg["phase_change"] = "sets";
    egg["phase_interpolation"] = "smooth";
    egg["heat_capacity"] = 2.0;
    egg["latent_heat"] = 50;
    egg["transition_temperature"] = 340;
    d["materials"]["egg"] = egg;
    d["sources"] = json::parse(R"([
      {"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "butter"},
      {"shape": "box", "min": [0.1, 0, 0], "max": [0.2, 0.1, 0.1], "material": "egg"}])");
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    std::mt19937 random(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<float> T = sim.particles().downloadFloats(field::temperature);
    std::vector<float> eta = sim.particles().downloadFloats(field::phase);
    const std::vector<uint32_t> mat = sim.particles().downloadWords(field::material);
    for (std::size_t i = 0; i < T.size(); ++i) {
        T[i] = (mat[i] == 0 ? 300.0f : 340.0f) + 80.0f * (unit(random) - 0.5f);
        eta[i] = unit(random);
    }
    sim.particles().uploadFloats(field::temperature, T);
    sim.particles().uploadFloats(field::phase, eta);
    sim.initialize();
    const std::vector<Enthalpy> materials = {{200.0, 1.0}, {-50.0, 2.0}};
    const double h0 = enthalpyOf(sim, materials);
    float lowest = 1.0f, highest = 0.0f;
    for (int k = 0; k < 40; ++k) {
        sim.step(2e-3f);
        const std::vector<float> e = sim.particles().downloadFloats(field::phase);
        lowest = std::min(lowest, *std::min_element(e.begin(), e.end()));
        highest = std::max(highest, *std::max_element(e.begin(), e.end()));
    }
    const double change = (enthalpyOf(sim, materials) - h0) / h0;
    const std::vector<float> e = sim.particles().downloadFloats(field::phase);
    const std::vector<float> T1 = sim.particles().downloadFloats(field::temperature);
    const std::vector<uint32_t> mat1 = sim.particles().downloadWords(field::material);  // in the sorted order
    // Equilibrium of the melting material (q = eta, the latent exchange fast against the step):
    // each particle is in a pure phase or at its melting point, its latent heat having taken
    // the excess (a random state holds at most 40 K of the 200 K a whole transition takes).
    int butter = 0, settled = 0;
    for (std::size_t i = 0; i < e.size(); ++i) {
        REQUIRE(std::isfinite(T1[i]));
        if (mat1[i] != 0) continue;
        ++butter;
        settled += e[i] == 0.0f || e[i] == 1.0f || std::fabs(T1[i] - 300.0f) < 0.5f;
    }
    MMSIM_MEASURED("enthalpy change " << change << "; solid fraction in [" << lowest << ", " << highest << "]; "
                                      << settled << " of " << butter << " melting particles pure or at T_m");
    CHECK(std::fabs(change) < 1e-6);
    CHECK(lowest >= 0.0f);
    CHECK(highest <= 1.0f);
    CHECK(settled == butter);
}

TEST_CASE("a solid ball of phase diffuses at the rate of its analytic solution, the mean curvature rate",
          "[validation][phase]") {
    // At the transition temperature the bulk term of (20) is zero and Allen-Cahn is the
    // diffusion D eta_t = D lap eta, D = L_AC xi^2 (the paper's free energy (25) has no double
    // well). Its eta = 1/2 level set starts to move by mean curvature, dR/dt = -2 D / R
    // (Merriman, Bence & Osher 1992); the exact solution for a ball of radius R0 gives the
    // level's radius at every time (Crank 1975, eq. 6.18 with a unit initial value):
    //   eta(r, t) = (erf((R0 + r) / s) + erf((R0 - r) / s)) / 2
    //             - s / (2 sqrt(pi) r) (exp(-(R0 - r)^2 / s^2) - exp(-(R0 + r)^2 / s^2)),  s = 2 sqrt(D t).
    // D t as at D = 1.5e-3 to 1 s, in half the steps: the sound speed's step, not D's, is the limit.
    const double R0 = 0.1, D = 3e-3;  // L_AC = 30, xi = 0.01
    json d = restingScene();
    json ball = meltingMaterial(30.0);
    ball["conductivity"] = 0.0;  // the temperature stays at T_m
    ball["latent_heat"] = 0.0;   // and no bulk term: the phase only diffuses
    d["materials"]["ball"] = ball;
    d["simulation"]["dt_max"] = 0.01;
    d["sources"] = json::parse(R"([{"shape": "box", "min": [-0.2, -0.2, -0.2], "max": [0.2, 0.2, 0.2],
                                    "material": "ball", "temperature": 300, "solid_fraction": 0}])");
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    {
        const std::vector<Vec3> x = test::positionsOf(sim);
        std::vector<float> eta(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) eta[i] = length(x[i]) < R0 ? 1.0f : 0.0f;
        sim.particles().uploadFloats(field::phase, eta);
    }
    sim.initialize();
    auto exactEta = [&](double r, double t) {
        const double s = 2.0 * std::sqrt(D * t);
        return 0.5 * (std::erf((R0 + r) / s) + std::erf((R0 - r) / s)) -
               s / (2.0 * std::sqrt(M_PI) * r) * (std::exp(-(R0 - r) * (R0 - r) / (s * s)) - std::exp(-(R0 + r) * (R0 + r) / (s * s)));
    };
    auto halfLevel = [](auto etaAt) {  // the radius where eta falls through 1/2, by bisection
        double lo = 1e-4, hi = 0.2;
        for (int k = 0; k < 60; ++k) ((etaAt(0.5 * (lo + hi)) > 0.5) ? lo : hi) = 0.5 * (lo + hi);
        return 0.5 * (lo + hi);
    };
    const double t = 0.5;
    sim.advanceTo(t);
    const std::vector<Vec3> x = test::positionsOf(sim);
    const std::vector<float> eta = sim.particles().downloadFloats(field::phase);
    // The simulated profile: eta averaged in shells of half a spacing.
    std::vector<double> sum(40, 0.0), count(40, 0.0);
    for (std::size_t i = 0; i < x.size(); ++i) {
        const std::size_t shell = std::size_t(length(x[i]) / 0.005);
        if (shell < sum.size()) sum[shell] += eta[i], count[shell] += 1.0;
    }
    const double simulated = halfLevel([&](double r) {
        const double u = r / 0.005 - 0.5;  // linear between shell centres
        const std::size_t k = std::size_t(std::max(0.0, std::floor(u)));
        if (k + 1 >= sum.size() || count[k] == 0.0 || count[k + 1] == 0.0) return 0.0;
        const double f = std::clamp(u - double(k), 0.0, 1.0);
        return (1.0 - f) * sum[k] / count[k] + f * sum[k + 1] / count[k + 1];
    });
    const double exact = halfLevel([&](double r) { return exactEta(r, t); });
    const double curvatureFlow = std::sqrt(R0 * R0 - 4.0 * D * t);
    MMSIM_MEASURED("ball of phase at t = " << t << " s: eta = 1/2 at r = " << simulated << " m, exact " << exact
                                           << " m, mean-curvature flow " << curvatureFlow << " m (R0 = " << R0 << "), "
                                           << sim.stats().steps << " steps");
    // Within 10 % of the shrinkage the exact solution gives (about 3 spacings).
    CHECK(std::fabs((R0 - simulated) - (R0 - exact)) < 0.1 * (R0 - exact));
}

TEST_CASE("melted material carries no deviatoric stress, and solid material moves as before", "[validation][phase]") {
    // A jelly block dropped on a floor, on `sph` (what a material that changes phase takes):
    // with the phase module on and the block below its melting point it must move bit for bit
    // as without it (eta = 1 weighs nothing); above it, it melts at once, holds no deviatoric
    // stress and spreads as a liquid.
    auto scene = [](bool phase, double temperature) {
        json d = json::parse(R"({
          "name": "drop",
          "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1},
          "materials": {"jelly": {"kind": "elastic", "density": 1000, "youngs_modulus": 20000,
                                  "poisson_ratio": 0.3, "stress_operators": "sph"}},
          "sources": [{"shape": "box", "min": [-0.05, 0.0, -0.05], "max": [0.05, 0.1, 0.05],
                       "material": "jelly", "velocity": [0, -1, 0]}],
          "boundaries": [{"shape": "box", "min": [-0.3, -0.03, -0.3], "max": [0.3, 0, 0.3], "mode": "solid"}]
        })");
        if (phase) {
            json& m = d["materials"]["jelly"];
            m["conductivity"] = 0.0;
            m["heat_capacity"] = 1000.0;
            m["phase_mobility"] = 1.0;
            m["transition_temperature"] = 300.0;
            m["latent_heat"] = 1.0;
            d["sources"][0]["temperature"] = temperature;
        }
        return parseScene(d);
    };
    Simulation plain(buildSetup(scene(false, 0.0), Backend::Cpu)), cold(buildSetup(scene(true, 280.0), Backend::Cpu)),
        hot(buildSetup(scene(true, 400.0), Backend::Cpu));
    for (Simulation* s : {&plain, &cold, &hot}) {
        s->initialize();
        for (int k = 0; k < 150; ++k) s->step(4e-4f);
    }
    CHECK(plain.particles().downloadWords(field::position) == cold.particles().downloadWords(field::position));
    CHECK(plain.particles().downloadWords(field::stress) == cold.particles().downloadWords(field::stress));
    const std::vector<float> eta = hot.particles().downloadFloats(field::phase);
    const std::vector<float> stress = hot.particles().downloadFloats(field::stress);
    CHECK(*std::max_element(eta.begin(), eta.end()) == 0.0f);
    CHECK(*std::max_element(stress.begin(), stress.end()) == 0.0f);
    CHECK(*std::min_element(stress.begin(), stress.end()) == 0.0f);
    // Spread: the melt's footprint is wider than the elastic block's.
    auto halfWidth = [](const Simulation& s) {
        double w = 0.0;
        for (const Vec3& p : test::positionsOf(s)) w = std::max(w, double(std::fabs(p.x)));
        return w;
    };
    MMSIM_MEASURED("half width after 0.06 s: solid " << halfWidth(cold) << " m, melted " << halfWidth(hot) << " m");
    CHECK(halfWidth(hot) > halfWidth(cold) + 0.01);
}

TEST_CASE("an irreversible change moves the phase only towards the one stable above T_m", "[unit][phase]") {
    // A material that sets (Z < 0): below T_m its phase would melt back, unless irreversible.
    PhaseMaterial m{1, PhaseInterpolation::Linear, 340.0f, -2e6f, -0.5f, 1e-3f, 0.0f, 0};
    const uint32_t material = 0;
    const float laplacian = 0.0f;
    auto step = [&](float eta, float T, int irreversible) {
        m.irreversible = irreversible;
        updatePhase(0, &material, &m, MixtureView{}, &laplacian, &eta, &T, 1e-3f);
        return eta;
    };
    CHECK(step(0.3f, 320.0f, 0) < 0.3f);   // reversible: liquefies below T_m
    CHECK(step(0.3f, 320.0f, 1) == 0.3f);  // irreversible: holds
    CHECK(step(0.3f, 360.0f, 1) > 0.3f);   // and sets above T_m
}

TEST_CASE("the stress of a half-melted neighbourhood is blended by its solid fraction", "[unit][phase]") {
    // sphStressDivergence with eta on both sides of every pair scales as eta: the solid share of (24).
    const int n = 27;
    std::vector<Vec3> x;
    for (int k = 0; k < n; ++k) x.push_back(Vec3{0.01f * float(k % 3), 0.01f * float((k / 3) % 3), 0.01f * float(k / 9)});
    std::vector<float> mass(n, 1e-3f), density(n, 1000.0f);
    std::vector<uint32_t> material(n, 0u);
    std::vector<SymTensor> stress(n), artificial(n, SymTensor{0, 0, 0, 0, 0, 0});
    for (int k = 0; k < n; ++k) stress[k] = SymTensor{float(k), -float(k), 0.5f, 0.1f * float(k), 0.0f, 0.2f};
    const KernelParams kernel = makeKernelParams(0.026f);
    NeighbourGrid grid(Backend::Cpu, Vec3{-0.1f, -0.1f, -0.1f}, Vec3{0.1f, 0.1f, 0.1f}, 0.026f);
    ParticleStore store(Backend::Cpu);
    for (const FieldSpec& f : coreFieldSpecs()) store.addField(f);
    store.resize(n);
    std::vector<float> flat;
    for (const Vec3& p : x) flat.insert(flat.end(), {p.x, p.y, p.z});
    store.uploadFloats(field::position, flat);
    grid.sortAndBuild(store);
    const std::vector<float> sorted = store.downloadFloats(field::position);
    for (int k = 0; k < n; ++k) x[k] = Vec3{sorted[3 * k], sorted[3 * k + 1], sorted[3 * k + 2]};
    const std::vector<float> half(n, 0.5f), none(n, 0.0f);
    const Vec3 full = sphStressDivergence(13, x.data(), mass.data(), density.data(), material.data(), nullptr,
                                          stress.data(), artificial.data(), grid.view(), kernel, 1.0f);
    const Vec3 halfway = sphStressDivergence(13, x.data(), mass.data(), density.data(), material.data(), half.data(),
                                             stress.data(), artificial.data(), grid.view(), kernel, 1.0f);
    const Vec3 melted = sphStressDivergence(13, x.data(), mass.data(), density.data(), material.data(), none.data(),
                                            stress.data(), artificial.data(), grid.view(), kernel, 1.0f);
    REQUIRE(length(full) > 0.0f);
    CHECK(length(halfway - 0.5f * full) < 1e-6f * length(full));
    CHECK(length(melted) == 0.0f);
}

TEST_CASE("phase keys that make no sense are refused naming the key", "[unit][phase]") {
    auto errorOf = [](const json& d) -> std::string {
        try {
            parseScene(d);
        } catch (const Error& e) {
            CHECK(e.kind() == ErrorKind::InvalidScene);
            return e.what();
        }
        return "accepted";
    };
    json d = restingScene();
    d["sources"] = json::parse(R"([{"shape": "box", "min": [0, 0, 0], "max": [0.05, 0.05, 0.05], "material": "butter"}])");
    json m = meltingMaterial();
    m.erase("conductivity");
    m.erase("heat_capacity");
    d["materials"]["butter"] = m;
    CHECK_THAT(errorOf(d), Catch::Contains("needs the module 'heat'") && Catch::Contains("conductivity"));
    d["materials"]["butter"] = meltingMaterial();
    d["materials"]["butter"]["transition_temperature"] = -5;
    CHECK_THAT(errorOf(d), Catch::Contains("materials.butter.transition_temperature"));
    d["materials"]["butter"] = meltingMaterial();
    d["materials"]["butter"].erase("transition_temperature");
    CHECK_THAT(errorOf(d), Catch::Contains("materials.butter.transition_temperature: required when phase_mobility > 0"));
    d["materials"]["butter"] = meltingMaterial();
    d["materials"]["butter"]["stress_operators"] = "quadratic_fit";
    CHECK_THAT(errorOf(d), Catch::Contains("materials.butter.stress_operators"));
    d["materials"]["butter"] = meltingMaterial();
    d["sources"][0]["solid_fraction"] = 1.5;
    CHECK_THAT(errorOf(d), Catch::Contains("sources[0].solid_fraction"));
    d["materials"]["butter"]["conductivity"] = -1;
    d["sources"][0].erase("solid_fraction");
    CHECK_THAT(errorOf(d), Catch::Contains("materials.butter.conductivity"));
}

TEST_CASE("a scene with phase keys keeps its phase field even where nothing changes phase", "[unit][phase]") {
    // Its phase_solid grid is written by default: the field must exist (all solid) when every
    // mobility is 0.
    json d = restingScene();
    d["materials"]["butter"] = meltingMaterial(0.0);
    d["sources"] = json::parse(R"([{"shape": "box", "min": [0, 0, 0], "max": [0.05, 0.05, 0.05], "material": "butter"}])");
    Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
    REQUIRE(sim.particles().has(field::phase));
    const std::vector<float> eta = sim.particles().downloadFloats(field::phase);
    CHECK(*std::min_element(eta.begin(), eta.end()) == 1.0f);
}

TEST_CASE("a melt diffuses density as a liquid does (delta-SPH)", "[unit][phase]") {
    // A block at rest, one particle in its middle given 20 % more density, one step of 1 us:
    // at rest the continuity term moves density only at second order in the step, delta-SPH
    // at first. A melt's density must leave the particle as a liquid's does (its density is
    // floored at rho0, and without diffusion it could only ratchet up: README, The paper's
    // scenes); a solid's must not (its density is its compression).
    auto lossInOneStep = [](double delta, double solidFraction) {
        json d = json::parse(R"({
          "name": "melt",
          "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 1, "gravity": [0, 0, 0]},
          "materials": {"jelly": {"kind": "elastic", "density": 1000, "youngs_modulus": 20000,
                                  "poisson_ratio": 0.3, "stress_operators": "sph", "conductivity": 0,
                                  "heat_capacity": 1000, "phase_mobility": 1, "transition_temperature": 300,
                                  "latent_heat": 1}},
          "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.07, 0.07, 0.07], "material": "jelly"}]
        })");
        d["simulation"]["delta_sph"] = delta;
        d["sources"][0]["solid_fraction"] = solidFraction;
        d["sources"][0]["temperature"] = solidFraction > 0.5 ? 280.0 : 400.0;  // stays as it starts
        Simulation sim(buildSetup(parseScene(d), Backend::Cpu));
        sim.initialize();
        const std::vector<float> x = sim.particles().downloadFloats(field::position);
        std::vector<float> rho = sim.particles().downloadFloats(field::density);
        std::size_t centre = 0;
        double nearest = 1e30;
        for (std::size_t i = 0; i < rho.size(); ++i) {
            const double r = std::hypot(x[3 * i] - 0.035, x[3 * i + 1] - 0.035, x[3 * i + 2] - 0.035);
            if (r < nearest) nearest = r, centre = i;
        }
        const uint32_t id = sim.particles().downloadWords(field::id)[centre];
        const float before = 1.2f * rho[centre];
        rho[centre] = before;
        sim.particles().uploadFloats(field::density, rho);
        sim.step(1e-6f);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        const std::vector<float> after = sim.particles().downloadFloats(field::density);
        for (std::size_t i = 0; i < ids.size(); ++i)
            if (ids[i] == id) return double(before) - after[i];
        return 0.0;
    };
    const double melt = lossInOneStep(0.1, 0.0), meltWithout = lossInOneStep(0.0, 0.0), solid = lossInOneStep(0.1, 1.0);
    MMSIM_MEASURED("density lost in 1 us: melt " << melt << " kg/m^3 with delta-SPH, " << meltWithout
                                                 << " without; solid " << solid << " with");
    CHECK(melt > 0.0);
    CHECK(std::abs(meltWithout) < 0.01 * melt);
    CHECK(std::abs(solid) < 0.01 * melt);
}
