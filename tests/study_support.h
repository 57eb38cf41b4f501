#pragma once
// The error-against-run-time study (scripts/accuracy_study.sh): hidden test cases, tagged
// [.study], that run a validation case over a ladder of spacings (each half the last) and two
// CFL factors, on the backend MMSIM_TEST_BACKEND names, and print one line per run,
// `study: {json}`, that scripts/accuracy_report.py turns into ACCURACY.md and its plots.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/validation_support.h"

namespace mmsim::test {

/// What one run of a case cost and the error it made.
struct StudyRun {
    long particles = 0;
    long steps = 0;
    double seconds = 0.0;  // wall time from building the simulation to the last measurement
    double error = 0.0;
};

/// The spacings of a ladder, coarse to fine: the first MMSIM_STUDY_LEVELS (default 4) of
/// `coarse`, `coarse` / 2, `coarse` / 4, ... (the CPU leaves out the finest, a GPU runs them).
inline std::vector<double> studyLadder(double coarse) {
    const char* v = std::getenv("MMSIM_STUDY_LEVELS");
    const int levels = v ? std::atoi(v) : 4;
    std::vector<double> dx;
    for (int k = 0; k < levels; ++k) dx.push_back(coarse / double(1 << k));
    return dx;
}

/// The CFL factors of the study: the default and half of it.
inline std::vector<double> studyCfls() { return {0.4, 0.2}; }

/// Seconds since `start`.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

inline void reportStudy(const std::string& study, const std::string& errorName, const std::string& unit, double dx,
                        double cfl, const StudyRun& r) {
    const nlohmann::json j = {{"case", study},         {"error_name", errorName}, {"unit", unit},
                              {"dx", dx},              {"cfl", cfl},              {"backend", backendName(backend())},
                              {"device", deviceName(backend())}, {"particles", r.particles}, {"steps", r.steps},
                              {"wall_s", r.seconds},   {"error", r.error}};
    std::cout << "study: " << j.dump() << std::endl;
}

}  // namespace mmsim::test
