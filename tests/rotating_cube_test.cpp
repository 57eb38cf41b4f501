// A rigidly rotating elastic cube (the paper's figure 3). A free cube spun about z at omega
// carries only the centrifugal stress, of order rho omega^2 a^2 (a the half side), steady in the
// frame that turns with it, so its invariants stay put. The Jaumann rate (5) turns each
// particle's stress with the material; without it the stress stays fixed in space while the
// body turns, each quarter turn it pulls along the wrong axis, the error feeds on itself, the
// stress grows and the cube changes shape. Both runs are compared, so the test fails if the
// rotation term is dropped or has the wrong sign.
//
// This test and the cantilever (cantilever_test.cpp) chose the solids' operators
// (kernels/solid_operators.h); both run on the default ones (the quadratic fit), and the
// variants measured against both are in the README's validation section.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "modules/solid_stress_module.h"
#include "solver/errors.h"
#include "tests/study_support.h"

using namespace mmsim;

namespace {

struct CubeState {
    double cornerShift;  // mean distance of the corners from where the best-fit rigid motion
                         // of the whole cube puts them, in particle spacings
    double meanJ2;       // mean sqrt(J2) of the deviatoric stress, Pa
    double maxJ2;        // largest sqrt(J2), Pa
};

struct SpinRecord {
    std::vector<CubeState> turns;  // after each turn it finished
    std::string stopped;           // why it stopped before its last turn; empty if it did not
    test::StudyRun run;  // its error: the corners' shift after the last turn, in the cube's sides
    const CubeState& afterFirstTurn() const { return turns.front(); }
    const CubeState& atEnd() const { return turns.back(); }
};

std::ostream& operator<<(std::ostream& out, const CubeState& s) {
    return out << "corners shifted " << s.cornerShift << " dp, mean sqrt J2 " << s.meanJ2 << " Pa, max " << s.maxJ2
               << " Pa";
}

/// `hourglassControl`: false turns the fit's hourglass damping and stiffness off.
SpinRecord spinCube(bool jaumann, double omega, int turns, double dx = 0.01, double cfl = 0.4,
                    bool hourglassControl = true) {
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json j = nlohmann::json::parse(R"({
      "name": "rotating_cube",
      "simulation": {"fps": 100, "frames": 1, "gravity": [0, 0, 0]},
      "materials": {"cube": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e4, "poisson_ratio": 0.3}},
      "sources": [{"shape": "box", "min": [-0.05, -0.05, -0.05], "max": [0.05, 0.05, 0.05], "material": "cube"}]
    })");
    j["sources"][0]["angular_velocity"] = {0.0, 0.0, omega};
    j["simulation"]["particle_spacing"] = dx;
    j["simulation"]["cfl"] = cfl;
    if (!hourglassControl) {
        j["materials"]["cube"]["hourglass_control"] = 0;
        j["materials"]["cube"]["hourglass_stiffness"] = 0;
    }
    SimulationSetup setup = buildSetup(parseScene(j), test::backend());
    for (SolidMaterial& s : setup.solids) s.jaumann = jaumann ? 1 : 0;
    Simulation sim(setup);
    sim.initialize();

    // The corners: the 8 particles farthest from the centre at the start, followed by id.
    std::vector<uint32_t> corners;
    {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        std::vector<std::size_t> order(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) order[i] = i;
        std::partial_sort(order.begin(), order.begin() + 8, order.end(),
                          [&](std::size_t a, std::size_t b) { return length(x[a]) > length(x[b]); });
        for (int k = 0; k < 8; ++k) corners.push_back(ids[order[k]]);
    }
    // The rigid motion that best maps the initial cube onto the present one (Kabsch): what the
    // corners have moved beyond it is the cube's change of shape.
    std::vector<Eigen::Vector3d> initial;
    {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        initial.resize(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) initial[ids[i]] = Eigen::Vector3d(x[i].x, x[i].y, x[i].z);
    }
    auto cornerShift = [&]() {
        const std::vector<Vec3> x = test::positionsOf(sim);
        const std::vector<uint32_t> ids = sim.particles().downloadWords(field::id);
        std::vector<Eigen::Vector3d> now(x.size());
        for (std::size_t i = 0; i < x.size(); ++i) now[ids[i]] = Eigen::Vector3d(x[i].x, x[i].y, x[i].z);
        Eigen::Vector3d c0 = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
        for (std::size_t i = 0; i < now.size(); ++i) c0 += initial[i], c += now[i];
        c0 /= double(now.size());
        c /= double(now.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (std::size_t i = 0; i < now.size(); ++i) cov += (initial[i] - c0) * (now[i] - c).transpose();
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
        D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
        const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
        double sum = 0.0;
        for (uint32_t id : corners) sum += ((now[id] - c) - R * (initial[id] - c0)).norm();
        return sum / double(corners.size()) / dx;
    };
    auto state = [&]() {
        const std::vector<float> s = sim.particles().downloadFloats(field::stress);
        double sum = 0.0, largest = 0.0;
        for (std::size_t i = 0; i + 5 < s.size(); i += 6) {
            const double diag = s[i] * s[i] + s[i + 1] * s[i + 1] + s[i + 2] * s[i + 2];
            const double off = s[i + 3] * s[i + 3] + s[i + 4] * s[i + 4] + s[i + 5] * s[i + 5];
            const double sqrtJ2 = std::sqrt(0.5 * diag + off);
            sum += sqrtJ2;
            largest = std::max(largest, sqrtJ2);
        }
        return CubeState{cornerShift(), sum / double(s.size() / 6), largest};
    };
    const double period = 2.0 * 3.14159265358979 / omega;
    SpinRecord record{};
    for (int turn = 1; turn <= turns; ++turn) {
        try {
            sim.advanceTo(turn * period);
        } catch (const Error& e) {
            record.stopped = e.what();
            std::cout << "measured: " << (jaumann ? "with" : "without") << " Jaumann, stopped in turn " << turn << ": "
                      << e.what() << std::endl;
            break;
        }
        record.turns.push_back(state());
        std::cout << "measured: " << (jaumann ? "with" : "without") << " Jaumann, turn " << turn << ": " << record.atEnd()
                  << std::endl;
    }
    record.run = {long(sim.particles().size()), long(sim.stats().steps), test::secondsSince(start),
                  record.turns.empty() ? 1.0 : record.atEnd().cornerShift * dx / 0.1};
    return record;
}

}  // namespace

TEST_CASE("a rotating elastic cube keeps its corners and stress only with the Jaumann rate", "[validation][solid][rotating_cube]") {
    // 10 particles a side, 2 turns a second for 6 turns (CI-sized: 3). Centrifugal stress scale
    // rho omega^2 a^2 = 1000 * (4 pi)^2 * 0.05^2 = 395 Pa, strain about 4 % (E = 10 kPa).
    const double omega = 4.0 * 3.14159265358979;
    const int turns = test::ciOrFull(3, 6);
    // Both without the fit's hourglass control, which also holds the shape and damps the stress
    // that the missing rotation term leaves (with the damping alone, to 0.9 times its value
    // after the first turn, from 3.1 times, CI-sized; with the stiffness too, 0.67 times, and
    // the corners 0.29 spacings off against 0.27 with the Jaumann rate).
    const SpinRecord with = spinCube(true, omega, turns, 0.01, 0.4, false),
                     without = spinCube(false, omega, turns, 0.01, 0.4, false);
    REQUIRE(with.stopped.empty());
    const std::size_t k = without.turns.size();
    REQUIRE(k >= 3);
    MMSIM_MEASURED("after " << turns << " turns, with Jaumann: " << with.atEnd() << " (" << with.afterFirstTurn().meanJ2
                            << " Pa after the first); without, after " << k << ": " << without.atEnd() << " ("
                            << without.afterFirstTurn().meanJ2 << " Pa after the first)"
                            << (without.stopped.empty() ? "" : "; without stopped: " + without.stopped));
    // Invariants kept: the mean sqrt J2 stays near its value after the first turn (it breathes
    // with the cube's radial oscillation, to -38 % after two turns, README), and below the
    // centrifugal scale. Without the rotation term it grows, and faster with every turn.
    CHECK(std::fabs(with.atEnd().meanJ2 / with.afterFirstTurn().meanJ2 - 1.0) < test::ciOrFull(0.4, 0.25));
    CHECK(with.atEnd().meanJ2 < 395.0);
    // Without the rotation term the full length blows up in its fourth turn (README, validation
    // table). That stop is its failure to keep the cube, and the turns it finished must already
    // show it, against the Jaumann run at the same turn.
    CHECK(without.atEnd().meanJ2 / without.afterFirstTurn().meanJ2 > 2.0);
    CHECK(with.turns[k - 1].maxJ2 < 0.6 * without.atEnd().maxJ2);
    // Corners kept: within one particle spacing of where the cube's rigid motion puts them
    // (their drift is nearly all radial, inward, and shrinks with the time step). Without the
    // rotation term the cube changes shape: its corners move off, more with every turn.
    CHECK(with.atEnd().cornerShift < 1.0);
    CHECK(without.atEnd().cornerShift > (without.stopped.empty() ? test::ciOrFull(0.5, 1.0) : 0.5));
    CHECK(without.atEnd().cornerShift > 2.0 * with.turns[k - 1].cornerShift);
}

TEST_CASE("study: rotating cube's corners against its rigid motion", "[.study]") {
    // The CI cube (10 cm, 2 turns a second) from 5 to 40 particles a side, 3 turns.
    const double omega = 4.0 * 3.14159265358979;
    for (const double dx : test::studyLadder(0.02))
        for (const double cfl : test::studyCfls())
            test::reportStudy("rotating_cube", "corners' distance from the rigid motion / side", "1", dx, cfl,
                              spinCube(true, omega, 3, dx, cfl).run);
}
