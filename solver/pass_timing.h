#pragma once
// Per-pass timing for `mmsim bench --passes`: while on, every launch of the seam (parallelFor,
// sort, reduce) is synchronised before and after, and its wall time is added under its name.
// The synchronisation costs a few microseconds a launch, so the sum exceeds an untimed step;
// the shares are what it is for. Off (the default), a launch pays one branch.
#include <string>
#include <utility>
#include <vector>

#include "solver/backend.h"

namespace mmsim {

void setPassTiming(bool on);
bool passTimingOn();
/// Seconds per pass name since the last setPassTiming(true), in order of first launch.
std::vector<std::pair<std::string, double>> passTimes();

namespace detail {
double passClockStart(Backend b);
void passClockStop(Backend b, const char* name, double start);

/// Times the scope it lives in under `name` while pass timing is on.
class PassClock {
public:
    PassClock(Backend b, const char* name) : backend_(b), name_(passTimingOn() ? name : nullptr) {
        if (name_) start_ = passClockStart(backend_);
    }
    ~PassClock() {
        if (name_) passClockStop(backend_, name_, start_);
    }
    PassClock(const PassClock&) = delete;
    PassClock& operator=(const PassClock&) = delete;

private:
    Backend backend_;
    const char* name_;
    double start_ = 0.0;
};
}  // namespace detail

}  // namespace mmsim
