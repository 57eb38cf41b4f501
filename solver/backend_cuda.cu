// CUDA backend: device memory, CUB radix sort and reduction, launch checks.
#include <cuda_runtime.h>

#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_reduce.cuh>

#include <string>

#include "solver/backend.h"
#include "solver/backend_cuda.h"
#include "solver/errors.h"

namespace mmsim {
namespace {

void check(cudaError_t err, const char* what) {
    if (err != cudaSuccess)
        throw Error(ErrorKind::SolverFailure, std::string("CUDA error in ") + what + ": " + cudaGetErrorString(err));
}

/// Scratch memory reused across calls: CUB's temporary storage and the sort's second buffers.
struct Scratch {
    void* ptr = nullptr;
    std::size_t bytes = 0;
    void* reserve(std::size_t need) {
        if (need > bytes) {
            if (ptr) cudaFree(ptr);
            bytes = need + need / 4;
            check(cudaMalloc(&ptr, bytes), "scratch allocation");
        }
        return ptr;
    }
};
Scratch sortScratch, reduceScratch;
float* reduceResult = nullptr;

std::size_t alignUp(std::size_t v) { return (v + 255) / 256 * 256; }

}  // namespace

namespace cuda {

bool available() {
    int count = 0;
    if (cudaGetDeviceCount(&count) != cudaSuccess) {
        cudaGetLastError();  // clear the sticky "no driver" error
        return false;
    }
    return count > 0;
}

std::string deviceName() {
    int dev = 0;
    cudaDeviceProp prop{};
    if (cudaGetDevice(&dev) != cudaSuccess || cudaGetDeviceProperties(&prop, dev) != cudaSuccess)
        return "unknown CUDA device";
    return std::string(prop.name) + " (sm_" + std::to_string(prop.major) + std::to_string(prop.minor) + ", " +
           std::to_string(prop.multiProcessorCount) + " SMs)";
}

void* alloc(std::size_t bytes) {
    void* p = nullptr;
    const cudaError_t err = cudaMalloc(&p, bytes);
    if (err != cudaSuccess)
        throw Error(ErrorKind::SolverFailure, "GPU out of memory allocating " + std::to_string(bytes) +
                                                 " bytes: " + cudaGetErrorString(err));
    return p;
}

void free(void* p) { cudaFree(p); }

void copy(void* dst, const void* src, std::size_t bytes, CopyKind kind) {
    const cudaMemcpyKind k = kind == CopyKind::HostToDevice   ? cudaMemcpyHostToDevice
                             : kind == CopyKind::DeviceToHost ? cudaMemcpyDeviceToHost
                                                              : cudaMemcpyDeviceToDevice;
    check(cudaMemcpy(dst, src, bytes, k), "cudaMemcpy");
}

void fillZero(void* dst, std::size_t bytes) { check(cudaMemset(dst, 0, bytes), "cudaMemset"); }

void synchronize() { check(cudaDeviceSynchronize(), "cudaDeviceSynchronize"); }

void sortPairs(uint32_t* keys, uint32_t* values, int n) {
    const std::size_t arrays = alignUp(sizeof(uint32_t) * std::size_t(n));
    std::size_t tempBytes = 0;
    cub::DoubleBuffer<uint32_t> k(keys, nullptr), v(values, nullptr);
    check(cub::DeviceRadixSort::SortPairs(nullptr, tempBytes, k, v, n), "radix sort size query");
    char* base = static_cast<char*>(sortScratch.reserve(2 * arrays + tempBytes));
    k = cub::DoubleBuffer<uint32_t>(keys, reinterpret_cast<uint32_t*>(base));
    v = cub::DoubleBuffer<uint32_t>(values, reinterpret_cast<uint32_t*>(base + arrays));
    check(cub::DeviceRadixSort::SortPairs(base + 2 * arrays, tempBytes, k, v, n), "radix sort");
    if (k.Current() != keys) {
        check(cudaMemcpyAsync(keys, k.Current(), sizeof(uint32_t) * n, cudaMemcpyDeviceToDevice), "sort copy");
        check(cudaMemcpyAsync(values, v.Current(), sizeof(uint32_t) * n, cudaMemcpyDeviceToDevice), "sort copy");
    }
}

float reduceMax(const float* data, int n) {
    if (!reduceResult) check(cudaMalloc(&reduceResult, sizeof(float)), "reduce result");
    std::size_t tempBytes = 0;
    check(cub::DeviceReduce::Max(nullptr, tempBytes, data, reduceResult, n), "reduce size query");
    check(cub::DeviceReduce::Max(reduceScratch.reserve(tempBytes), tempBytes, data, reduceResult, n), "reduce");
    float result = 0.0f;
    check(cudaMemcpy(&result, reduceResult, sizeof(float), cudaMemcpyDeviceToHost), "reduce copy");
    return result;
}

}  // namespace cuda

namespace detail {
void checkCudaLaunch(const char* name) { check(cudaGetLastError(), name); }

[[noreturn]] void cudaNotCompiled(const char* name) {
    throw Error(ErrorKind::SolverFailure,
                std::string("launch '") + name + "' was compiled without nvcc; it cannot run on the GPU");
}
}  // namespace detail

}  // namespace mmsim
