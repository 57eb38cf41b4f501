#pragma once
// The launch seam: parallelFor(backend, name, n, f) runs f(i) for i in [0, n) on CPU threads or
// as a CUDA kernel. Physics never knows where it runs. Files that launch are compiled by nvcc
// when CUDA is on (see DEVICE_SOURCES in CMakeLists.txt), so that the kernel below is
// instantiated for each f; with g++ the CUDA branch reports that the build has no CUDA.
// f must capture by value only (device pointers and POD parameter structs; never `this`).
#include "solver/backend.h"
#include "solver/pass_timing.h"

namespace mmsim {

#if defined(__CUDACC__)
namespace detail {
constexpr int kBlock = 256;

template <class F>
__global__ void parallelForKernel(int n, F f) {
    const int i = int(blockIdx.x * blockDim.x + threadIdx.x);
    if (i < n) f(i);
}

template <int MinBlocksPerSm, class F>
__global__ void __launch_bounds__(kBlock, MinBlocksPerSm) parallelForKernelBounded(int n, F f) {
    const int i = int(blockIdx.x * blockDim.x + threadIdx.x);
    if (i < n) f(i);
}
}  // namespace detail
#endif

/// MinBlocksPerSm (CUDA only): the blocks of 256 threads that one SM must hold at once, which
/// caps the kernel's registers at 65536 / (256 MinBlocksPerSm), 64 for 4. For a neighbour loop
/// a few registers over a step of 8 above 64 cost a quarter of the resident threads; 0 leaves
/// the compiler's choice. Check a cap with `nvcc -Xptxas -v` (spills) and `mmsim bench --passes`.
template <int MinBlocksPerSm = 0, class F>
void parallelFor(Backend backend, const char* name, int n, F f) {
    if (n <= 0) return;
    const detail::PassClock clock(backend, name);
    if (backend == Backend::Cuda) {
#if defined(__CUDACC__)
        constexpr int block = detail::kBlock;
        if constexpr (MinBlocksPerSm > 0)
            detail::parallelForKernelBounded<MinBlocksPerSm><<<(n + block - 1) / block, block>>>(n, f);
        else
            detail::parallelForKernel<<<(n + block - 1) / block, block>>>(n, f);
        detail::checkCudaLaunch(name);
#else
        detail::cudaNotCompiled(name);
#endif
    } else {
        detail::cpuParallelFor(n, [&f](int begin, int end) {
            for (int i = begin; i < end; ++i) f(i);
        });
    }
}

}  // namespace mmsim
