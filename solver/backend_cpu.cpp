// CPU backend: TBB threads, host memory, an LSD radix sort. Also dispatches the memory and
// sort calls of either backend, so callers hold one Backend value and nothing else.
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "solver/backend.h"
#include "solver/backend_cuda.h"
#include "solver/errors.h"
#include "solver/pass_timing.h"

namespace mmsim {

namespace {
std::unique_ptr<tbb::global_control> threadLimit;

std::string cpuModelName() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(colon + 2);
        }
    return "CPU";
}

void radixSortPairs(uint32_t* keys, uint32_t* values, int n) {
    std::vector<uint32_t> k2(static_cast<std::size_t>(n)), v2(static_cast<std::size_t>(n));
    uint32_t* srcK = keys;
    uint32_t* srcV = values;
    uint32_t* dstK = k2.data();
    uint32_t* dstV = v2.data();
    for (int shift = 0; shift < 32; shift += 8) {
        std::size_t count[257] = {0};
        for (int i = 0; i < n; ++i) ++count[((srcK[i] >> shift) & 0xffu) + 1];
        if (count[1 + ((srcK[0] >> shift) & 0xffu)] == std::size_t(n)) continue;  // one bucket
        for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
        for (int i = 0; i < n; ++i) {
            const std::size_t pos = count[(srcK[i] >> shift) & 0xffu]++;
            dstK[pos] = srcK[i];
            dstV[pos] = srcV[i];
        }
        std::swap(srcK, dstK);
        std::swap(srcV, dstV);
    }
    if (srcK != keys) {
        std::memcpy(keys, srcK, sizeof(uint32_t) * std::size_t(n));
        std::memcpy(values, srcV, sizeof(uint32_t) * std::size_t(n));
    }
}
}  // namespace

const char* backendName(Backend b) { return b == Backend::Cuda ? "cuda" : "cpu"; }

int cpuThreadCount() {
    return int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

void setCpuThreads(int threads) {
    threadLimit.reset();
    if (threads > 0)
        threadLimit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                            std::size_t(threads));
}

std::string deviceName(Backend b) {
    if (b == Backend::Cuda) return cuda::deviceName();
    return cpuModelName() + " (" + std::to_string(cpuThreadCount()) + " threads)";
}

bool cudaAvailable() { return cuda::available(); }

void* deviceAlloc(Backend b, std::size_t bytes) {
    if (bytes == 0) return nullptr;
    if (b == Backend::Cuda) return cuda::alloc(bytes);
    void* p = std::aligned_alloc(64, (bytes + 63) / 64 * 64);
    if (!p) throw Error(ErrorKind::SolverFailure, "out of host memory allocating " + std::to_string(bytes) + " bytes");
    return p;
}

void deviceFree(Backend b, void* p) {
    if (!p) return;
    if (b == Backend::Cuda)
        cuda::free(p);
    else
        std::free(p);
}

void copyHostToDevice(Backend b, void* dst, const void* src, std::size_t bytes) {
    if (bytes == 0) return;
    if (b == Backend::Cuda)
        cuda::copy(dst, src, bytes, cuda::CopyKind::HostToDevice);
    else
        std::memcpy(dst, src, bytes);
}

void copyDeviceToHost(Backend b, void* dst, const void* src, std::size_t bytes) {
    if (bytes == 0) return;
    if (b == Backend::Cuda)
        cuda::copy(dst, src, bytes, cuda::CopyKind::DeviceToHost);
    else
        std::memcpy(dst, src, bytes);
}

void copyDeviceToDevice(Backend b, void* dst, const void* src, std::size_t bytes) {
    if (bytes == 0) return;
    if (b == Backend::Cuda)
        cuda::copy(dst, src, bytes, cuda::CopyKind::DeviceToDevice);
    else
        std::memcpy(dst, src, bytes);
}

void fillZero(Backend b, void* dst, std::size_t bytes) {
    if (bytes == 0) return;
    if (b == Backend::Cuda)
        cuda::fillZero(dst, bytes);
    else
        std::memset(dst, 0, bytes);
}

void synchronize(Backend b) {
    if (b == Backend::Cuda) cuda::synchronize();
}

void sortPairs(Backend b, uint32_t* keys, uint32_t* values, int n) {
    if (n <= 1) return;
    const detail::PassClock clock(b, "sort");
    if (b == Backend::Cuda)
        cuda::sortPairs(keys, values, n);
    else
        radixSortPairs(keys, values, n);
}

void reduceMaxEach(Backend b, const float* const* arrays, int count, int n, float* out) {
    if (count <= 0) return;
    if (n <= 0) {
        std::fill(out, out + count, -std::numeric_limits<float>::infinity());
        return;
    }
    const detail::PassClock clock(b, "reduce_max");
    if (b == Backend::Cuda) return cuda::reduceMaxEach(arrays, count, n, out);
    for (int k = 0; k < count; ++k) {
        float m = -std::numeric_limits<float>::infinity();
        bool nan = false;
        for (int i = 0; i < n; ++i) {
            nan |= std::isnan(arrays[k][i]);
            m = std::max(m, arrays[k][i]);
        }
        out[k] = nan ? std::numeric_limits<float>::quiet_NaN() : m;
    }
}

namespace detail {
void cpuParallelFor(int n, const std::function<void(int, int)>& range) {
    // Every i is independent (reductions are elsewhere), so any split gives the same bits. A
    // 1000-particle solid's pair loops cost far more per item than a task does: split anything
    // above a few grains, about four chunks a thread so that uneven neighbourhoods balance.
    constexpr int minGrain = 16;
    const int grain = std::max(minGrain, n / (4 * std::max(1, cpuThreadCount())));
    if (n <= 2 * minGrain) {
        range(0, n);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<int>(0, n, grain),
                      [&](const tbb::blocked_range<int>& r) { range(r.begin(), r.end()); });
}
}  // namespace detail

}  // namespace mmsim
