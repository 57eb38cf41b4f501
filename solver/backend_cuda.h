#pragma once
// Plain C++ face of the CUDA backend (backend_cuda.cu), so that g++-built files can call it.
// Without CUDA in the build, backend_nocuda.cpp implements it: available() is false and every
// other call throws the "CUDA unavailable" error.
#include <cstddef>
#include <cstdint>
#include <string>

namespace mmsim::cuda {

enum class CopyKind { HostToDevice, DeviceToHost, DeviceToDevice };

bool available();
std::string deviceName();
void* alloc(std::size_t bytes);
void free(void* p);
void copy(void* dst, const void* src, std::size_t bytes, CopyKind kind);
void fillZero(void* dst, std::size_t bytes);
void synchronize();
void sortPairs(uint32_t* keys, uint32_t* values, int n);
void reduceMaxEach(const float* const* arrays, int count, int n, float* out);

}  // namespace mmsim::cuda
