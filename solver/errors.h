#pragma once
// Errors that end a run, each with the kind of failure it is; the command line maps kinds to
// the exit codes a farm script acts on (driver/exit_codes.h).
#include <stdexcept>
#include <string>

namespace mmsim {

enum class ErrorKind {
    Usage,               // bad command line
    InvalidScene,        // the scene file parses but is not a valid scene, or does not parse
    MissingInput,        // a named input file does not exist or cannot be read
    CudaUnavailable,     // the CUDA backend asked for, no usable GPU or no CUDA build
    SolverFailure,       // NaN, explosion, time step collapse, a CUDA error mid-run
    CannotCreateOutput,  // output folder cannot be created, holds another scene's caches, or is locked
    IoError,             // a write failed (disk full, permission)
    Interrupted,         // SIGTERM / SIGINT: checkpoint written, safe to requeue with --resume
};

class Error : public std::runtime_error {
public:
    Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const { return kind_; }

private:
    ErrorKind kind_;
};

}  // namespace mmsim
