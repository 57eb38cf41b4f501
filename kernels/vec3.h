#pragma once
// Small POD vector types shared by host and device code. Plain structs (not float3) so that
// kernels/ needs no CUDA header and the particle store can treat them as three 4-byte words.
#include <cmath>
#include <cstdint>

#include "kernels/platform.h"

namespace mmsim {

struct Vec3 {
    float x, y, z;
};

struct Int3 {
    int x, y, z;
};

MM_INLINE Vec3 make_vec3(float x, float y, float z) { return Vec3{x, y, z}; }
MM_INLINE Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
MM_INLINE Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
MM_INLINE Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
MM_INLINE Vec3 operator*(float s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
MM_INLINE Vec3 operator*(Vec3 a, float s) { return {s * a.x, s * a.y, s * a.z}; }
MM_INLINE Vec3& operator+=(Vec3& a, Vec3 b) {
    a.x += b.x;
    a.y += b.y;
    a.z += b.z;
    return a;
}
MM_INLINE Vec3& operator-=(Vec3& a, Vec3 b) {
    a.x -= b.x;
    a.y -= b.y;
    a.z -= b.z;
    return a;
}
/// Component k (0, 1, 2) of a, for loops over the axes.
MM_INLINE float& at(Vec3& a, int k) { return k == 0 ? a.x : k == 1 ? a.y : a.z; }
MM_INLINE float at(const Vec3& a, int k) { return k == 0 ? a.x : k == 1 ? a.y : a.z; }
MM_INLINE float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
MM_INLINE float length(Vec3 a) { return sqrtf(dot(a, a)); }
/// False for NaN and +-inf (no <cmath> macro games, same on both compilers).
MM_INLINE bool isFinite(float v) { return v == v && fabsf(v) <= 3.402823466e38f; }

}  // namespace mmsim
