// The smoothing kernels on lattices (the SPlisHSPlasH KernelTests pattern): normalisation,
// second moment, positivity, compact support, and gradients that match finite differences and
// reproduce the identity  sum_j V_j (x_j - x_i) (x) grad W_ij = I.
#include <catch2/catch.hpp>
#include <cmath>

#include "kernels/sph_kernel.h"

using namespace mmsim;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Sums f over a cubic lattice of spacing dx centred on the origin, out to the support.
template <class F>
void forLattice(double dx, double H, F f) {
    const int n = int(std::ceil(H / dx)) + 1;
    for (int z = -n; z <= n; ++z)
        for (int y = -n; y <= n; ++y)
            for (int x = -n; x <= n; ++x) f(Vec3{float(x * dx), float(y * dx), float(z * dx)});
}
}  // namespace

TEST_CASE("both smoothing kernels integrate to one", "[unit][kernel]") {
    const KernelShape shape = GENERATE(KernelShape::CubicSpline, KernelShape::WendlandC2);
    INFO("shape " << int(shape));
    const float H = 0.1f;
    const KernelParams k = makeKernelParams(H, shape);
    // A fine lattice approximates the integral; the quadrature error falls as dx^2 and is
    // below 1e-4 at dx = H / 20.
    const double dx = H / 20.0;
    double sum = 0.0;
    forLattice(dx, H, [&](Vec3 x) { sum += kernelW(k, length(x)) * dx * dx * dx; });
    CHECK(sum == Approx(1.0).margin(1e-4));

    // At the default support (2.6 dx for the cubic spline, 2.8 dx for Wendland C2) a lattice of
    // particles of volume dx^3 still sums to within 1 % of one (0.9973 and 1.0045).
    const double coarse = H / defaultSupportRatio(shape);
    double lattice = 0.0;
    forLattice(coarse, H, [&](Vec3 x) { lattice += kernelW(k, length(x)) * coarse * coarse * coarse; });
    CHECK(lattice == Approx(1.0).epsilon(0.01));
}

TEST_CASE("kernel values: positive, compact, continuous, second moment", "[unit][kernel]") {
    const KernelParams k = makeKernelParams(1.0f);
    for (float r = 0.0f; r < 1.2f; r += 0.01f) {
        CHECK(kernelW(k, r) >= 0.0f);
        if (r >= 1.0f) CHECK(kernelW(k, r) == 0.0f);
    }
    // Continuity of value and slope at q = 1/2, where the two pieces meet.
    // (The two samples are 2e-4 apart on a slope of about -6 sigma / 4: 1.2e-3 relative.)
    CHECK(kernelW(k, 0.5f - 1e-4f) == Approx(kernelW(k, 0.5f + 1e-4f)).epsilon(2e-3));
    CHECK(kernelDWdr(k, 0.5f - 1e-4f) == Approx(kernelDWdr(k, 0.5f + 1e-4f)).epsilon(1e-3));
    CHECK(kernelW(k, 0.0f) == Approx(8.0 / kPi));
    // Spiky kernel normalisation, in closed form: 15 / (pi H^6) * 4 pi * H^6 / 60 = 1.
    double spiky = 0.0;
    const int steps = 20000;
    for (int s = 0; s < steps; ++s) {
        const double r = (s + 0.5) / steps;
        spiky += spikyW(k, float(r)) * 4.0 * kPi * r * r / steps;
    }
    CHECK(spiky == Approx(1.0).epsilon(1e-4));
    // The cubic spline's width: int x^2 W dV = 0.3 h^2 = 0.075 H^2 per axis (Monaghan's M4;
    // radially int 4 pi r^4 W dr = 0.225 H^2). A profile that still integrates to one but is
    // wrongly shaped or scaled (h taken for H) fails it.
    double second = 0.0;
    for (int s = 0; s < steps; ++s) {
        const double r = (s + 0.5) / steps;
        second += kernelW(k, float(r)) * 4.0 * kPi * r * r * r * r / steps;
    }
    CHECK(second / 3.0 == Approx(0.075).epsilon(1e-4));
}

TEST_CASE("Wendland C2: value at the centre, smooth at the support, second moment", "[unit][kernel]") {
    const KernelParams k = makeKernelParams(1.0f, KernelShape::WendlandC2);
    CHECK(kernelW(k, 0.0f) == Approx(21.0 / (2.0 * kPi)));
    CHECK(kernelDWdr(k, 0.0f) == 0.0f);
    for (float r = 0.0f; r < 1.2f; r += 0.01f) CHECK(kernelW(k, r) >= 0.0f);
    CHECK(kernelW(k, 0.999f) < 2e-11f);  // 21 / (2 pi) 5 (1e-3)^4 = 1.7e-11: (1 - q)^4, C2 at the support
    // int x^2 W dV per axis = (H^2 / 3) 42 (B(5,5) + 4 B(6,5)) = H^2 / 15 = (4 / 15) h^2, the
    // value the solid operators' uncorrected fallback divides by.
    double second = 0.0;
    const int steps = 20000;
    for (int s = 0; s < steps; ++s) {
        const double r = (s + 0.5) / steps;
        second += kernelW(k, float(r)) * 4.0 * kPi * r * r * r * r / steps;
    }
    CHECK(second / 3.0 == Approx(1.0 / 15.0).epsilon(1e-4));
    CHECK(k.secondMoment == Approx(4.0 * (1.0 / 15.0)));
    CHECK(makeKernelParams(1.0f).secondMoment == Approx(4.0 * 0.075));
}

// The Fourier transform of a radial kernel, W^(k) = 4 pi int W(r) r^2 sin(k r) / (k r) dr.
// Where it is negative, a lattice's particles attract in pairs under pressure: the pairing
// instability of B-spline kernels at many neighbours (Dehnen & Aly 2012, section 2.4).
static double kernelFourier(const KernelParams& k, double wave) {
    double sum = 0.0;
    const int steps = 20000;
    for (int s = 0; s < steps; ++s) {
        const double r = (s + 0.5) / steps * k.H;
        sum += kernelW(k, float(r)) * 4.0 * kPi * r * r * std::sin(wave * r) / (wave * r) * k.H / steps;
    }
    return sum;
}

TEST_CASE("Wendland C2's Fourier transform stays positive; the cubic spline's goes negative at the lattice", "[unit][kernel]") {
    const KernelParams wendland = makeKernelParams(1.0f, KernelShape::WendlandC2);
    const KernelParams cubic = makeKernelParams(1.0f);
    double lowest = 1.0;
    for (double wave = 0.1; wave <= 40.0; wave += 0.1) lowest = std::min(lowest, kernelFourier(wendland, wave));
    CHECK(lowest > 0.0);  // 5e-6 at k H = 40
    // The first reciprocal lattice vector of the default spacing, k H = 2 pi H / dx at H = 2.6 dx,
    // falls into the cubic spline's negative lobe (-5.4e-4 of W^(0)); Wendland C2 has +1.1e-3 there.
    const double lattice = 2.0 * kPi * 2.6;
    CHECK(kernelFourier(cubic, lattice) < -4e-4);
    CHECK(kernelFourier(wendland, lattice) > 1e-3);
}

TEST_CASE("kernel gradients match finite differences and point from i towards j", "[unit][kernel]") {
    const KernelShape shape = GENERATE(KernelShape::CubicSpline, KernelShape::WendlandC2);
    INFO("shape " << int(shape));
    const KernelParams k = makeKernelParams(0.5f, shape);
    const Vec3 dirs[] = {{1, 0, 0}, {0.3f, -0.8f, 0.52f}, {-0.6f, 0.0f, 0.8f}};
    for (Vec3 d : dirs) {
        d = (1.0f / length(d)) * d;
        for (float r = 0.02f; r < 0.5f; r += 0.037f) {
            const Vec3 x = r * d;
            const Vec3 g = kernelGradW(k, x, r);
            // grad_i W(x_i - x_j) points from i towards j: W falls with distance, so moving i
            // away from j (along x) lowers it. (Both signs pass a check of antisymmetry.)
            CHECK(dot(g, x) < 0.0f);
            CHECK(dot(spikyGradW(k, x, r), x) < 0.0f);
            // Central difference of W along the direction (double precision reference).
            const float e = 1e-3f;
            const double fd = (double(kernelW(k, r + e)) - double(kernelW(k, r - e))) / (2.0 * e);
            CHECK(dot(g, d) == Approx(fd).margin(2e-3 * std::fabs(k.sigma * k.invH)));
            const Vec3 gs = spikyGradW(k, x, r);
            const double fds = (double(spikyW(k, r + e)) - double(spikyW(k, r - e))) / (2.0 * e);
            CHECK(dot(gs, d) == Approx(fds).epsilon(2e-3));
        }
    }
    CHECK(length(kernelGradW(k, Vec3{0, 0, 0}, 0.0f)) == 0.0f);
}

TEST_CASE("gradient consistency on a lattice: sum V (x_j - x_i) grad W = I", "[unit][kernel]") {
    // The first-moment identity behind every SPH velocity gradient (paper equation 26). On a
    // regular lattice it holds to the lattice error of the kernel, which depends on where the
    // support cuts the lattice shells: 1.8 % low for the cubic spline at H = 2.4 dx, 0.65 % at
    // the default H = 2.6 dx (chosen for this: a hydrostatic pressure gradient carries the
    // error one to one), and under 0.1 % at H = 4 dx. Wendland C2, narrower at the same H, is
    // 2.1 % low at 2.6 dx and 0.86 % at its default 2.8 dx.
    const KernelShape shape = GENERATE(KernelShape::CubicSpline, KernelShape::WendlandC2);
    INFO("shape " << int(shape));
    for (double ratio : {defaultSupportRatio(shape), 4.0}) {
        const double dx = 0.01, H = ratio * dx;
        const KernelParams k = makeKernelParams(float(H), shape);
        double m[3][3] = {{0}}, ms[3][3] = {{0}};
        const double V = dx * dx * dx;
        forLattice(dx, H, [&](Vec3 xj) {
            const Vec3 xij = -xj;  // particle i at the origin
            const float r = length(xij);
            const Vec3 g = kernelGradW(k, xij, r), gs = spikyGradW(k, xij, r);
            const float xa[3] = {xj.x, xj.y, xj.z}, ga[3] = {g.x, g.y, g.z}, gsa[3] = {gs.x, gs.y, gs.z};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b) {
                    m[a][b] += V * xa[a] * ga[b];
                    ms[a][b] += V * xa[a] * gsa[b];
                }
        });
        const bool wendland = shape == KernelShape::WendlandC2;
        const double tol = ratio < 3.0 ? (wendland ? 0.01 : 0.008) : 0.002, tolSpiky = ratio < 3.0 ? 0.07 : 0.01;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                CHECK(m[a][b] == Approx(a == b ? 1.0 : 0.0).margin(tol));
                CHECK(ms[a][b] == Approx(a == b ? 1.0 : 0.0).margin(tolSpiky));
            }
    }
}
