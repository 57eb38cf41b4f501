#pragma once
// 3x3 tensors for stress and velocity gradients, host and device. A symmetric tensor is stored
// as six words (xx, yy, zz, xy, yz, xz), the layout of the particle store's `stress` field.
#include "kernels/vec3.h"

namespace mmsim {

struct Mat3 {
    float m[3][3];  // m[a][b]: row a, column b; for a velocity gradient du_a / dx_b
};

struct SymTensor {
    float xx, yy, zz, xy, yz, xz;
};

MM_INLINE Mat3 zeroMat3() {
    Mat3 r{};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r.m[a][b] = 0.0f;
    return r;
}

MM_INLINE Mat3 identityMat3() {
    Mat3 r = zeroMat3();
    r.m[0][0] = r.m[1][1] = r.m[2][2] = 1.0f;
    return r;
}

/// r += u (x) v, the outer product u_a v_b.
MM_INLINE void addOuter(Mat3& r, Vec3 u, Vec3 v, float scale) {
    const float ua[3] = {u.x, u.y, u.z}, va[3] = {v.x, v.y, v.z};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) r.m[a][b] += scale * ua[a] * va[b];
}

MM_INLINE Mat3 mul(const Mat3& A, const Mat3& B) {
    Mat3 r = zeroMat3();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int k = 0; k < 3; ++k) r.m[a][b] += A.m[a][k] * B.m[k][b];
    return r;
}

MM_INLINE float det(const Mat3& A) {
    const float(*m)[3] = A.m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/// Inverse by cofactors; the caller checks det first.
MM_INLINE Mat3 inverse(const Mat3& A, float d) {
    const float(*m)[3] = A.m;
    const float s = 1.0f / d;
    Mat3 r;
    r.m[0][0] = s * (m[1][1] * m[2][2] - m[1][2] * m[2][1]);
    r.m[0][1] = s * (m[0][2] * m[2][1] - m[0][1] * m[2][2]);
    r.m[0][2] = s * (m[0][1] * m[1][2] - m[0][2] * m[1][1]);
    r.m[1][0] = s * (m[1][2] * m[2][0] - m[1][0] * m[2][2]);
    r.m[1][1] = s * (m[0][0] * m[2][2] - m[0][2] * m[2][0]);
    r.m[1][2] = s * (m[0][2] * m[1][0] - m[0][0] * m[1][2]);
    r.m[2][0] = s * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    r.m[2][1] = s * (m[0][1] * m[2][0] - m[0][0] * m[2][1]);
    r.m[2][2] = s * (m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    return r;
}

MM_INLINE Mat3 toMat3(const SymTensor& s) {
    Mat3 r;
    r.m[0][0] = s.xx, r.m[0][1] = s.xy, r.m[0][2] = s.xz;
    r.m[1][0] = s.xy, r.m[1][1] = s.yy, r.m[1][2] = s.yz;
    r.m[2][0] = s.xz, r.m[2][1] = s.yz, r.m[2][2] = s.zz;
    return r;
}

/// The symmetric part (A + A^T) / 2.
MM_INLINE SymTensor symmetricPart(const Mat3& A) {
    return SymTensor{A.m[0][0], A.m[1][1], A.m[2][2], 0.5f * (A.m[0][1] + A.m[1][0]), 0.5f * (A.m[1][2] + A.m[2][1]),
                     0.5f * (A.m[0][2] + A.m[2][0])};
}

MM_INLINE float trace(const SymTensor& s) { return s.xx + s.yy + s.zz; }

/// s : t, the double contraction.
MM_INLINE float ddot(const SymTensor& s, const SymTensor& t) {
    return s.xx * t.xx + s.yy * t.yy + s.zz * t.zz + 2.0f * (s.xy * t.xy + s.yz * t.yz + s.xz * t.xz);
}

MM_INLINE SymTensor deviatoric(const SymTensor& s) {
    const float m = trace(s) / 3.0f;
    return SymTensor{s.xx - m, s.yy - m, s.zz - m, s.xy, s.yz, s.xz};
}

MM_INLINE SymTensor operator+(const SymTensor& a, const SymTensor& b) {
    return {a.xx + b.xx, a.yy + b.yy, a.zz + b.zz, a.xy + b.xy, a.yz + b.yz, a.xz + b.xz};
}
MM_INLINE SymTensor operator*(float k, const SymTensor& a) {
    return {k * a.xx, k * a.yy, k * a.zz, k * a.xy, k * a.yz, k * a.xz};
}

/// t . v for a symmetric t.
MM_INLINE Vec3 mul(const SymTensor& t, Vec3 v) {
    return Vec3{t.xx * v.x + t.xy * v.y + t.xz * v.z, t.xy * v.x + t.yy * v.y + t.yz * v.z,
                t.xz * v.x + t.yz * v.y + t.zz * v.z};
}

/// A . v.
MM_INLINE Vec3 mul(const Mat3& A, Vec3 v) {
    return Vec3{A.m[0][0] * v.x + A.m[0][1] * v.y + A.m[0][2] * v.z, A.m[1][0] * v.x + A.m[1][1] * v.y + A.m[1][2] * v.z,
                A.m[2][0] * v.x + A.m[2][1] * v.y + A.m[2][2] * v.z};
}

/// w . s - s . w for an antisymmetric spin w and symmetric s: the rotation term of the Jaumann
/// rate. The result is symmetric ((w s - s w)^T = s^T w^T - w^T s^T = -s w + w s).
MM_INLINE SymTensor spinCommutator(const Mat3& w, const SymTensor& s) {
    const Mat3 S = toMat3(s);
    const Mat3 ws = mul(w, S), sw = mul(S, w);
    Mat3 d;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) d.m[a][b] = ws.m[a][b] - sw.m[a][b];
    return symmetricPart(d);
}

/// Eigenvalues and eigenvectors of a symmetric tensor by cyclic Jacobi rotations (fixed sweep
/// count, so the same work on every thread). Columns of V are the eigenvectors: s = V diag V^T.
MM_INLINE void symmetricEigen(const SymTensor& s, float eig[3], Mat3& V) {
    Mat3 A = toMat3(s);
    V = identityMat3();
    for (int sweep = 0; sweep < 6; ++sweep)
        for (int p = 0; p < 2; ++p)
            for (int q = p + 1; q < 3; ++q) {
                const float apq = A.m[p][q];
                if (fabsf(apq) < 1e-30f) continue;
                const float theta = 0.5f * (A.m[q][q] - A.m[p][p]) / apq;
                const float t = (theta >= 0.0f ? 1.0f : -1.0f) / (fabsf(theta) + sqrtf(theta * theta + 1.0f));
                const float c = 1.0f / sqrtf(t * t + 1.0f), sn = t * c;
                for (int k = 0; k < 3; ++k) {  // A <- J^T A J
                    const float akp = A.m[k][p], akq = A.m[k][q];
                    A.m[k][p] = c * akp - sn * akq;
                    A.m[k][q] = sn * akp + c * akq;
                }
                for (int k = 0; k < 3; ++k) {
                    const float apk = A.m[p][k], aqk = A.m[q][k];
                    A.m[p][k] = c * apk - sn * aqk;
                    A.m[q][k] = sn * apk + c * aqk;
                }
                for (int k = 0; k < 3; ++k) {
                    const float vkp = V.m[k][p], vkq = V.m[k][q];
                    V.m[k][p] = c * vkp - sn * vkq;
                    V.m[k][q] = sn * vkp + c * vkq;
                }
            }
    eig[0] = A.m[0][0], eig[1] = A.m[1][1], eig[2] = A.m[2][2];
}

/// V diag(d) V^T.
MM_INLINE SymTensor fromEigen(const float d[3], const Mat3& V) {
    Mat3 r = zeroMat3();
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int k = 0; k < 3; ++k) r.m[a][b] += V.m[a][k] * d[k] * V.m[b][k];
    return symmetricPart(r);
}

}  // namespace mmsim
