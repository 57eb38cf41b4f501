// CUDA backend: device memory, CUB radix sort, the step's max reductions, launch checks.
#include <cuda_runtime.h>

#include <cub/block/block_reduce.cuh>
#include <cub/device/device_radix_sort.cuh>

#include <algorithm>
#include <cstring>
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

/// Scratch memory reused across calls: the sort's temporary storage and second buffers.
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
Scratch sortScratch;

/// Floats as unsigned keys of the same order, so that one atomicMax reduces them; a NaN becomes
/// the largest key, so that it wins (reduceMaxEach's contract).
__device__ unsigned orderedKey(float f) {
    const unsigned u = __float_as_uint(f);
    if (f != f) return 0xffffffffu;
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

float fromOrderedKey(unsigned k) {
    const unsigned u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
    float f;
    std::memcpy(&f, &u, 4);
    return f;
}

constexpr int kMaxArrays = 8;  // arrays of one launch; more take further launches
constexpr int kReduceBlock = 256;
struct MaxEachArrays {
    const float* data[kMaxArrays];
};

/// blockIdx.y picks the array; each block reduces a grid-stride share and merges it atomically.
__global__ void maxEachKernel(MaxEachArrays arrays, int n, unsigned* keys) {
    const float* data = arrays.data[blockIdx.y];
    unsigned key = 0;
    for (int i = int(blockIdx.x * blockDim.x + threadIdx.x); i < n; i += int(gridDim.x * blockDim.x))
        key = max(key, orderedKey(data[i]));
    using Reduce = cub::BlockReduce<unsigned, kReduceBlock>;
    __shared__ typename Reduce::TempStorage temp;
    key = Reduce(temp).Reduce(key, [](unsigned a, unsigned b) { return max(a, b); });
    if (threadIdx.x == 0) atomicMax(&keys[blockIdx.y], key);
}
unsigned* reduceKeys = nullptr;  // kMaxArrays keys on the device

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

void reduceMaxEach(const float* const* arrays, int count, int n, float* out) {
    if (!reduceKeys) check(cudaMalloc(&reduceKeys, sizeof(unsigned) * kMaxArrays), "reduce keys");
    const int blocks = std::min((n + kReduceBlock - 1) / kReduceBlock, 256);
    for (int first = 0; first < count; first += kMaxArrays) {
        const int c = std::min(kMaxArrays, count - first);
        MaxEachArrays a{};
        for (int k = 0; k < c; ++k) a.data[k] = arrays[first + k];
        check(cudaMemsetAsync(reduceKeys, 0, sizeof(unsigned) * c), "reduce keys reset");
        maxEachKernel<<<dim3(unsigned(blocks), unsigned(c)), kReduceBlock>>>(a, n, reduceKeys);
        check(cudaGetLastError(), "reduce_max");
        unsigned keys[kMaxArrays];
        check(cudaMemcpy(keys, reduceKeys, sizeof(unsigned) * c, cudaMemcpyDeviceToHost), "reduce copy");
        for (int k = 0; k < c; ++k) out[first + k] = fromOrderedKey(keys[k]);
    }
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
