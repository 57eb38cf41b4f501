// The launch seam's reductions and gathers: the same answers on both backends, whatever the
// values (signs, infinities, NaN) and however many arrays one call takes.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "solver/device_buffer.h"
#include "solver/particle_store.h"

using namespace mmsim;

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

/// Eleven arrays of n values (more than one launch's eight), the k-th holding its own extreme.
std::vector<std::vector<float>> testArrays(int n) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1e3f, 1e3f);
    std::vector<std::vector<float>> arrays(11, std::vector<float>(static_cast<std::size_t>(n)));
    for (auto& a : arrays)
        for (float& x : a) x = u(rng);
    for (float& x : arrays[1]) x = -std::fabs(x) - 1.0f;  // all negative
    arrays[2][std::size_t(n) / 3] = kInf;
    arrays[3][std::size_t(n) - 1] = std::numeric_limits<float>::quiet_NaN();
    for (float& x : arrays[4]) x = -kInf;
    arrays[5][0] = 5e3f;  // the largest in the first element
    for (float& x : arrays[6]) x = -0.0f;
    return arrays;
}

std::vector<float> maxEach(Backend b, const std::vector<std::vector<float>>& host, int n) {
    std::vector<DeviceArray<float>> device;
    std::vector<const float*> pointers;
    for (const auto& a : host) {
        device.emplace_back(b, a.size());
        device.back().upload(a);
    }
    for (const auto& d : device) pointers.push_back(d.data());
    std::vector<float> out(host.size());
    reduceMaxEach(b, pointers.data(), int(pointers.size()), n, out.data());
    return out;
}
}  // namespace

TEST_CASE("reduceMaxEach gives each array's largest value, NaN where there is one", "[unit]") {
    const int n = 1000;
    const auto arrays = testArrays(n);
    const std::vector<float> m = maxEach(Backend::Cpu, arrays, n);
    for (std::size_t k = 0; k < arrays.size(); ++k) {
        if (k == 3) {
            CHECK(std::isnan(m[k]));
            continue;
        }
        float expected = -kInf;
        for (float x : arrays[k]) expected = std::max(expected, x);
        CHECK(m[k] == expected);
    }
    CHECK(m[2] == kInf);
    CHECK(m[4] == -kInf);
    CHECK(m[5] == 5e3f);
    CHECK(m[1] < 0.0f);
    std::vector<float> none(2, 0.0f);
    const float* empty[2] = {arrays[0].data(), arrays[1].data()};
    reduceMaxEach(Backend::Cpu, empty, 2, 0, none.data());
    CHECK(none[0] == -kInf);
    CHECK(none[1] == -kInf);
}

TEST_CASE("reduceMaxEach gives the same bits on the GPU as on the CPU", "[gpu]") {
    for (int n : {1, 255, 1000, 300001}) {
        const auto arrays = testArrays(n);
        const std::vector<float> cpu = maxEach(Backend::Cpu, arrays, n), gpu = maxEach(Backend::Cuda, arrays, n);
        for (std::size_t k = 0; k < arrays.size(); ++k) {
            INFO("n = " << n << ", array " << k << ": " << cpu[k] << " against " << gpu[k]);
            if (std::isnan(cpu[k]))
                CHECK(std::isnan(gpu[k]));
            else
                CHECK(std::signbit(cpu[k]) == std::signbit(gpu[k]));
            if (!std::isnan(cpu[k])) CHECK(cpu[k] == gpu[k]);
        }
    }
}

TEST_CASE("a permute gathers every state field and leaves scratch fields alone", "[unit]") {
    ParticleStore p(Backend::Cpu);
    // More state fields than one gather launch takes (16), of one and three words.
    const int fields = 20, n = 50;
    for (int f = 0; f < fields; ++f)
        p.addField({"f" + std::to_string(f), FieldType::UInt32, f % 2 ? 3 : 1, "1", "test"});
    FieldSpec scratch{"scratch", FieldType::UInt32, 1, "1", "test"};
    scratch.scratch = true;
    p.addField(scratch);
    p.resize(n);
    for (int f = 0; f < fields; ++f) {
        const int c = f % 2 ? 3 : 1;
        std::vector<uint32_t> w(std::size_t(n * c));
        for (int i = 0; i < n * c; ++i) w[std::size_t(i)] = uint32_t(1000 * f + i);
        p.uploadWords("f" + std::to_string(f), w);
    }
    std::vector<uint32_t> s(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) s[std::size_t(i)] = uint32_t(i);
    p.uploadWords("scratch", s);
    std::vector<uint32_t> order(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) order[std::size_t(i)] = uint32_t((i * 17 + 5) % n);  // 17 is prime to 50
    p.permute(order.data());
    for (int f = 0; f < fields; ++f) {
        const int c = f % 2 ? 3 : 1;
        const std::vector<uint32_t> w = p.downloadWords("f" + std::to_string(f));
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < c; ++k) REQUIRE(w[std::size_t(i * c + k)] == uint32_t(1000 * f + int(order[std::size_t(i)]) * c + k));
    }
    CHECK(p.downloadWords("scratch") == s);
}
