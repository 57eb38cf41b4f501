#pragma once
// An owning array in the memory of one backend (host RAM for the CPU, cudaMalloc for CUDA).
#include <cstddef>
#include <utility>
#include <vector>

#include "solver/backend.h"

namespace mmsim {

template <class T>
class DeviceArray {
public:
    // No default constructor: an array must know its backend (a CPU array handed to a kernel
    // is an illegal address on the GPU).
    DeviceArray(Backend backend, std::size_t count) : backend_(backend) { resize(count); }
    DeviceArray(const DeviceArray&) = delete;
    DeviceArray& operator=(const DeviceArray&) = delete;
    DeviceArray(DeviceArray&& o) noexcept : backend_(o.backend_) { swap(o); }
    DeviceArray& operator=(DeviceArray&& o) noexcept {
        swap(o);
        return *this;
    }
    ~DeviceArray() { deviceFree(backend_, data_); }

    void swap(DeviceArray& o) noexcept {
        std::swap(backend_, o.backend_);
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
    }

    /// Reallocates to exactly `count` elements; contents are not kept.
    void resize(std::size_t count) {
        if (count == size_) return;
        deviceFree(backend_, data_);
        data_ = nullptr;
        size_ = 0;
        data_ = static_cast<T*>(deviceAlloc(backend_, count * sizeof(T)));
        size_ = count;
    }

    T* data() { return data_; }
    const T* data() const { return data_; }
    std::size_t size() const { return size_; }
    Backend backend() const { return backend_; }

    void upload(const std::vector<T>& host) {
        resize(host.size());
        copyHostToDevice(backend_, data_, host.data(), host.size() * sizeof(T));
    }
    std::vector<T> download() const {
        std::vector<T> host(size_);
        copyDeviceToHost(backend_, host.data(), data_, size_ * sizeof(T));
        return host;
    }
    void zero() { fillZero(backend_, data_, size_ * sizeof(T)); }

private:
    Backend backend_ = Backend::Cpu;
    T* data_ = nullptr;
    std::size_t size_ = 0;
};

}  // namespace mmsim
