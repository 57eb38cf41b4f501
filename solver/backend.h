#pragma once
// The non-template half of the launch seam: memory, sort, reduce and device queries for each
// backend. The CPU versions live in backend_cpu.cpp; the CUDA ones in backend_cuda.cu (CUB for
// sort and reduce), or in backend_nocuda.cpp when the build has no CUDA.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

namespace mmsim {

enum class Backend { Cpu, Cuda };

const char* backendName(Backend b);

/// True when this build has CUDA and a usable device is present.
bool cudaAvailable();
/// "NVIDIA H100 80GB HBM3" or the CPU's model line and thread count.
std::string deviceName(Backend b);

void* deviceAlloc(Backend b, std::size_t bytes);
void deviceFree(Backend b, void* p);
void copyHostToDevice(Backend b, void* dst, const void* src, std::size_t bytes);
void copyDeviceToHost(Backend b, void* dst, const void* src, std::size_t bytes);
void copyDeviceToDevice(Backend b, void* dst, const void* src, std::size_t bytes);
void fillZero(Backend b, void* dst, std::size_t bytes);
void synchronize(Backend b);

/// Stable ascending sort of (keys, values) pairs, in place; both backends give the same order.
void sortPairs(Backend b, uint32_t* keys, uint32_t* values, int n);
/// The largest element of each of `count` arrays of n floats, into out[0, count): -inf when
/// n == 0, NaN where the array holds one. All in one pass and one device round trip, as the
/// step's limits are read together.
void reduceMaxEach(Backend b, const float* const* arrays, int count, int n, float* out);

/// Sets the CPU worker-thread count (0 = all hardware threads).
void setCpuThreads(int threads);
/// The CPU worker threads parallelFor uses.
int cpuThreadCount();

namespace detail {
void cpuParallelFor(int n, const std::function<void(int, int)>& range);
void checkCudaLaunch(const char* name);
[[noreturn]] void cudaNotCompiled(const char* name);
}  // namespace detail

}  // namespace mmsim
