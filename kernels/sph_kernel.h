#pragma once
// SPH smoothing kernels. Everything is written in terms of the support radius H (W = 0 for
// r >= H), the convention of SPlisHSPlasH; the smoothing length is h = H / 2.
//
// - The smoothing kernel W, one shape per scene (`simulation.kernel`), for density, pressure,
//   viscous and stress forces, heat, the phase field and rasterised fields:
//   - cubic spline (Monaghan 1992), 8 / (pi H^3) (6 q^2 (q - 1) + 1 | 2 (1 - q)^3), q = r / H;
//   - Wendland C2 (Wendland 1995), 21 / (2 pi H^3) (1 - q)^4 (1 + 4 q). Its Fourier transform
//     is positive, so it does not pair particles at many neighbours (Dehnen & Aly 2012).
// - Spiky gradient (Mueller et al. 2003), 15 / (pi H^6) (H - r)^3: the paper's velocity
//   gradients (equation 26), whose gradient does not vanish as r -> 0.
// The kernel holds no static state: its constants travel by value in KernelParams.
#include "kernels/vec3.h"

namespace mmsim {

enum class KernelShape : int { CubicSpline = 0, WendlandC2 = 1 };

struct KernelParams {
    float H;             // support radius (m)
    float invH;          // 1 / H
    KernelShape shape;   // the smoothing kernel W
    float sigma;         // W's normalisation: 8 / (pi H^3) or 21 / (2 pi H^3)
    float secondMoment;  // int W (x / h)^2 dV per axis: 0.3 (cubic spline) or 4 / 15 (Wendland C2)
    float spikySigma;    // 15 / (pi H^6)
};

inline KernelParams makeKernelParams(float supportRadius, KernelShape shape = KernelShape::CubicSpline) {
    const double pi = 3.14159265358979323846;
    const double H = supportRadius;
    KernelParams k;
    k.H = float(H);
    k.invH = float(1.0 / H);
    k.shape = shape;
    const bool wendland = shape == KernelShape::WendlandC2;
    k.sigma = float((wendland ? 21.0 / (2.0 * pi) : 8.0 / pi) / (H * H * H));
    k.secondMoment = wendland ? float(4.0 / 15.0) : 0.3f;
    k.spikySigma = float(15.0 / (pi * H * H * H * H * H * H));
    return k;
}

/// The default support H / spacing: 2.6 for the cubic spline; for Wendland C2 the same width
/// (second moment, 0.075 H^2 against H^2 / 15), 2.6 sqrt(1.125) = 2.76, rounded to 2.8, which
/// still holds the 81 lattice neighbours. At 2.6 Wendland C2's lattice gradient is 2.1 % low
/// and a hydrostatic tank stirs itself to 0.1 m/s within 0.4 s (README, The method, as implemented: Kernel).
inline double defaultSupportRatio(KernelShape shape) { return shape == KernelShape::WendlandC2 ? 2.8 : 2.6; }

/// Shape = kShapeOfParams reads the shape from k. The loops that dominate a step are compiled
/// once per shape instead (kernelGradW<int(KernelShape::WendlandC2)>), which takes the shape's
/// branch out of every pair (BENCHMARKS.md, Where a step's time goes).
constexpr int kShapeOfParams = -1;

template <int Shape>
MM_INLINE bool isWendland(const KernelParams& k) {
    return Shape == kShapeOfParams ? k.shape == KernelShape::WendlandC2 : Shape == int(KernelShape::WendlandC2);
}

/// The smoothing kernel W(r).
template <int Shape = kShapeOfParams>
MM_INLINE float kernelW(const KernelParams& k, float r) {
    const float q = r * k.invH;
    if (q >= 1.0f) return 0.0f;
    const float t = 1.0f - q;
    if (isWendland<Shape>(k)) return k.sigma * (t * t) * (t * t) * (1.0f + 4.0f * q);
    if (q <= 0.5f) return k.sigma * (6.0f * q * q * (q - 1.0f) + 1.0f);
    return k.sigma * 2.0f * t * t * t;
}

/// dW/dr of the smoothing kernel (<= 0).
template <int Shape = kShapeOfParams>
MM_INLINE float kernelDWdr(const KernelParams& k, float r) {
    const float q = r * k.invH;
    if (q >= 1.0f) return 0.0f;
    const float t = 1.0f - q;
    if (isWendland<Shape>(k)) return -20.0f * k.sigma * k.invH * q * t * t * t;
    if (q <= 0.5f) return k.sigma * k.invH * 6.0f * q * (3.0f * q - 2.0f);
    return -k.sigma * k.invH * 6.0f * t * t;
}

/// grad_i W(x_i - x_j) for xij = x_i - x_j, r = |xij|. Zero at r = 0 (the self pair).
template <int Shape = kShapeOfParams>
MM_INLINE Vec3 kernelGradW(const KernelParams& k, Vec3 xij, float r) {
    if (r <= 1e-12f * k.H) return Vec3{0.0f, 0.0f, 0.0f};
    return (kernelDWdr<Shape>(k, r) / r) * xij;
}

/// Spiky kernel value, for tests of its gradient.
MM_INLINE float spikyW(const KernelParams& k, float r) {
    if (r >= k.H) return 0.0f;
    const float t = k.H - r;
    return k.spikySigma * t * t * t;
}

/// grad_i of the spiky kernel, -3 sigma (H - r)^2 xij / r (Mueller et al. 2003); used for the
/// velocity gradient of equation (26).
MM_INLINE Vec3 spikyGradW(const KernelParams& k, Vec3 xij, float r) {
    if (r >= k.H || r <= 1e-12f * k.H) return Vec3{0.0f, 0.0f, 0.0f};
    const float t = k.H - r;
    return (-3.0f * k.spikySigma * t * t / r) * xij;
}

/// The Brookshaw (1985) pair weight -2 x_ij . grad W_ij / (r^2 + 0.01 h^2) >= 0 of the SPH
/// Laplacian lap A_i = -sum_j V_j (A_i - A_j) w_ij (phase field, concentrations).
MM_INLINE float brookshawWeight(const KernelParams& k, Vec3 xij, float r2) {
    const float h = 0.5f * k.H;
    return -2.0f * dot(xij, kernelGradW(k, xij, sqrtf(r2))) / (r2 + 0.01f * h * h);
}

/// Brookshaw's sum is the Laplacian where the neighbourhood is full: there its moment
/// sum_j V_j w_ij r_ij^2 is 2 d = 6 (the Laplacian of r^2 / 2). Where neighbours are missing (a
/// free surface, or whatever a diffusing quantity does not flow into) it falls short, and the
/// outer layer diffuses along the surface at 77 % of the bulk; on a lattice at H = 2.6 spacings
/// the bulk itself is 1.6 % short. The scale s_i = 6 / moment restores it; pairs take
/// (s_i + s_j) / 2, which keeps each exchange antisymmetric. Capped at 2, so that a particle
/// with few neighbours (spray) is not made to diffuse through them alone.
MM_INLINE float brookshawMoment(const KernelParams& k, Vec3 xij, float r2) { return brookshawWeight(k, xij, r2) * r2; }
MM_INLINE float brookshawScale(float moment) { return moment > 3.0f ? 6.0f / moment : 2.0f; }

}  // namespace mmsim
