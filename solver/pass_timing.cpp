#include "solver/pass_timing.h"

#include <chrono>

namespace mmsim {

namespace {
bool timingOn = false;
std::vector<std::pair<std::string, double>> totals;  // few passes: a linear search is enough

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

void setPassTiming(bool on) {
    timingOn = on;
    totals.clear();
}

bool passTimingOn() { return timingOn; }

std::vector<std::pair<std::string, double>> passTimes() { return totals; }

namespace detail {
double passClockStart(Backend b) {
    synchronize(b);
    return now();
}

void passClockStop(Backend b, const char* name, double start) {
    synchronize(b);
    const double seconds = now() - start;
    for (auto& [n, t] : totals)
        if (n == name) {
            t += seconds;
            return;
        }
    totals.emplace_back(name, seconds);
}
}  // namespace detail

}  // namespace mmsim
