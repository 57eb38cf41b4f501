#pragma once
// Progress of a run, one report per frame: a bar on a terminal (frame, sim time, ms/step, ETA,
// redrawn in place on stderr), plain log lines off a terminal, or `ALF_PROGRESS n%` lines on
// stdout, the form the Tractor and Alfred farm managers parse.
#include <chrono>
#include <string>

namespace mmsim {

struct FrameProgress {
    int frame = 0, lastFrame = 0, firstFrame = 0;  // firstFrame: where this run started
    double time = 0.0;                             // s of simulated time
    long long steps = 0;                           // in this frame
    double msPerStep = 0.0;
    std::string stepBound;                         // the bound that set most of this frame's steps
};

class ProgressReporter {
public:
    enum class Mode { Auto, Bar, Lines, Alf, None };
    static Mode parse(const std::string& name);  // "auto" | "bar" | "lines" | "alf" | "none"

    explicit ProgressReporter(Mode mode);
    void report(const FrameProgress& p);
    /// Ends the bar's line so that later log lines start clean.
    void finish();

private:
    Mode mode_;
    std::chrono::steady_clock::time_point start_;
    bool drawn_ = false;
};

}  // namespace mmsim
