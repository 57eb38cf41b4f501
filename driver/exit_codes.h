#pragma once
// The exit codes of the command line (sysexits.h values), one per kind of error: what a farm
// script acts on (README, exit codes).
#include "solver/errors.h"

namespace mmsim {

constexpr int kExitOk = 0;

constexpr int exitCodeOf(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::Usage: return 64;
        case ErrorKind::InvalidScene: return 65;
        case ErrorKind::MissingInput: return 66;
        case ErrorKind::CudaUnavailable: return 69;
        case ErrorKind::SolverFailure: return 70;
        case ErrorKind::CannotCreateOutput: return 73;
        case ErrorKind::IoError: return 74;
        case ErrorKind::Interrupted: return 75;
    }
    return 70;
}

}  // namespace mmsim
