#include "driver/progress.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>

namespace mmsim {

ProgressReporter::Mode ProgressReporter::parse(const std::string& name) {
    if (name == "bar") return Mode::Bar;
    if (name == "lines") return Mode::Lines;
    if (name == "alf") return Mode::Alf;
    if (name == "none") return Mode::None;
    return Mode::Auto;
}

ProgressReporter::ProgressReporter(Mode mode) : mode_(mode), start_(std::chrono::steady_clock::now()) {
    if (mode_ == Mode::Auto) mode_ = isatty(STDERR_FILENO) ? Mode::Bar : Mode::Lines;
}

void ProgressReporter::report(const FrameProgress& p) {
    const int total = p.lastFrame - p.firstFrame, done = p.frame - p.firstFrame;
    const double fraction = total > 0 ? double(done) / total : 1.0;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    switch (mode_) {
        case Mode::Lines:
            spdlog::info("frame {}/{}  t = {:.4f} s  {} steps (set by {})  {:.3f} ms/step  ETA {:.0f} s", p.frame,
                         p.lastFrame, p.time, p.steps, p.stepBound, p.msPerStep, eta);
            break;
        case Mode::Alf:
            std::printf("ALF_PROGRESS %d%%\n", int(100.0 * fraction));
            std::fflush(stdout);
            break;
        case Mode::Bar: {
            constexpr int width = 30;
            const int filled = int(width * fraction);
            std::fprintf(stderr, "\r[%.*s%*s] frame %d/%d  t = %.4f s  %.3f ms/step  ETA %.0f s ", filled,
                         "##############################", width - filled, "", p.frame, p.lastFrame, p.time,
                         p.msPerStep, eta);
            std::fflush(stderr);
            drawn_ = true;
            break;
        }
        default:
            break;
    }
}

void ProgressReporter::finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
}

}  // namespace mmsim
