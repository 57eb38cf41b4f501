// The CUDA backend of a build without CUDA: reports itself unavailable.
#include "solver/backend.h"
#include "solver/backend_cuda.h"
#include "solver/errors.h"

namespace mmsim {
namespace {
[[noreturn]] void unavailable() {
    throw Error(ErrorKind::CudaUnavailable, "this mmsim was built without CUDA; use --backend cpu");
}
}  // namespace

namespace cuda {
bool available() { return false; }
std::string deviceName() { return "none (built without CUDA)"; }
void* alloc(std::size_t) { unavailable(); }
void free(void*) {}
void copy(void*, const void*, std::size_t, CopyKind) { unavailable(); }
void fillZero(void*, std::size_t) { unavailable(); }
void synchronize() {}
void sortPairs(uint32_t*, uint32_t*, int) { unavailable(); }
void reduceMaxEach(const float* const*, int, int, float*) { unavailable(); }
}  // namespace cuda

namespace detail {
void checkCudaLaunch(const char*) {}
[[noreturn]] void cudaNotCompiled(const char*) { unavailable(); }
}  // namespace detail
}  // namespace mmsim
