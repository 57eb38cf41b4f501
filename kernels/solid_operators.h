#pragma once
// Differential operators of solids: a quadratic moving-least-squares (MLS) fit for the velocity
// gradient, and the force of the total stress as its exact adjoint.
//
// A material's stress_operators = "quadratic_fit" (elastic and plastic bodies); "sph" takes the
// paper's sums (kernels/sph_stress_operators.h), and both are dispatched from here.
// Walls are members of each particle's fit, as a free-slip mirror of the body
// (wallGhostVelocityOffset), and push with the adjoint of that, so that the walls balance the
// fit's traction at the body's face.
//
// Why a quadratic fit: a first-order (Bonet & Lok 1999) gradient reads the bending field at a
// free surface as if from inside it, and at edges and corners reads rigid spin as strain; the
// quadratic fit is exact for bending and rigid motion everywhere (README, Solids, has the
// measurements of each variant).
//
// The fit, for particle i and its neighbours j of the same material, d = (x_j - x_i) / h:
//   P(d) = (dx, dy, dz, dx^2, dy^2, dz^2, dx dy, dy dz, dx dz),
//   A_i = sum_j V_j W_ij P P^T / S_i,  S_i = sum_j V_j W_ij,  plus a ridge on the quadratic diagonal,
//   w_ij = V_j W_ij B_i P(d_ij),  B_i = [A_i^-1]_{rows 0..2} / (S_i h),
//   (grad u)_i = sum_j (u_j - u_i) (x) w_ij.
// The smoothing kernel weighs the fit. The continuity equation of a solid takes the trace of this
// gradient. The force follows from the stress power sum_i V_i sigma_i : (grad u)_i: its
// derivative by u_k is
//   a_i = (1 / rho_i) sum_j V_j W_ij [sigma_i B_i P(d_ij) - sigma_j B_j P(d_ji)],
// for the total stress sigma = s - p I, so that the discrete elastic energy is conserved and
// the pair forces are equal and opposite (linear momentum exact).
#include <cstdint>

#include "kernels/walls.h"
#include "kernels/elastoplastic.h"
#include "kernels/sph_stress_operators.h"
#include "kernels/neighbour_grid.h"
#include "kernels/sph_kernel.h"
#include "kernels/tensor.h"

namespace mmsim {

/// B_i: the three rows of the inverse moment matrix that give the linear coefficients, scaled
/// by 1 / (S_i h), and the walls' weight in the fit this step (wallsInFit, wallContactWeight).
struct SolidOperatorRows {
    float r[3][9];
    float wallWeight;  // the walls' share in the gradient (wallContactWeight), and so in the adjoint push
};

/// Ridge added to the quadratic diagonal of the normalised moment matrix: it keeps the fit
/// determined where a neighbourhood holds too few distinct points for nine terms (an edge, a
/// corner, a thin sheet) and is too small to bias a full one (A's quadratic diagonal is near 1).
constexpr float kSolidOperatorRidge = 1e-3f;

/// The nine-term fit needs at least this many neighbours of the particle's own body (walls not
/// counted; a lattice corner has 19 within H = 2.6 spacings). With fewer, only the ridge bounds
/// the quadratic terms, and the weights grow without bound (tests/solid_operators_test.cpp).
constexpr int kMinQuadraticFitMembers = 12;

/// The fit is taken where every squared pivot of the linear fit's normalised moments is at least
/// this: a full neighbourhood's are about 0.3 (the kernel's second moment), so the linear
/// weights, which the gain cap blends in, are within about ten times a full one's.
constexpr float kLinearFitMinPivot = 0.03f;

/// The largest gain h sum_j |w_ij| the quadratic fit keeps. A lattice's interior particles have
/// 2.85, faces about 5.4, edges 7.5, corners 9.1; the time step follows the largest.
constexpr float kQuadraticFitGainCap = 7.5f;

/// The elastic time-step bound dt <= cfl kSolidWaveStepFactor / max_i (c_P sum_j |w_ij|).
/// The fastest elastic mode of the discrete operators is at most about omega = c_P max_i
/// sum_j |w_ij| (a row-sum estimate on the gradient and its adjoint), and leapfrog is stable
/// for omega dt <= 2, which the factor 5 takes at the default cfl 0.4. With the gain capped
/// that step is at least 2/3 of the sound speed's, cfl h / c_P; the estimate is loose by more
/// than 1.5 where it binds (README, Solids: the spinning cube is stable at 1.9 times it).
constexpr float kSolidWaveStepFactor = 5.0f;

/// The artificial stress follows the stress weighed by f^4 (or f^4 - 1), so where a pair in
/// tension closes in it stiffens the body by about 1 + eps f^4, and its waves run at
/// c_P sqrt(1 + eps max_j f_ij^4): the rate c / h the time step takes, as the CFL bound does.
MM_INLINE float artificialStressRate(const SolidMaterial& m, float closestWeight, const KernelParams& k) {
    return m.waveSpeed * sqrtf(1.0f + m.artificialStress * closestWeight) * (2.0f * k.invH);
}

/// The artificial stress's weight on a pair with f^4 = (W(r) / W(dp))^4: Gray et al.'s f^4 on
/// the SPH sums, f^4 - 1 where positive on the fit (addSolidStressForce says why).
MM_INLINE float artificialStressWeight(float f4, bool quadraticFit) {
    return quadraticFit ? fmaxf(f4 - 1.0f, 0.0f) : f4;
}

MM_INLINE void quadraticBasis(Vec3 d, float P[9]) {
    P[0] = d.x, P[1] = d.y, P[2] = d.z;
    P[3] = d.x * d.x, P[4] = d.y * d.y, P[5] = d.z * d.z;
    P[6] = d.x * d.y, P[7] = d.y * d.z, P[8] = d.x * d.z;
}

/// B P(d): the (unweighted) gradient weight of a neighbour at scaled offset d.
MM_INLINE Vec3 operatorWeight(const SolidOperatorRows& B, Vec3 d) {
    float P[9];
    quadraticBasis(d, P);
    float w[3];
    for (int k = 0; k < 3; ++k) {
        float s = 0.0f;
        for (int c = 0; c < 9; ++c) s += B.r[k][c] * P[c];
        w[k] = s;
    }
    return Vec3{w[0], w[1], w[2]};
}

/// Cholesky factorisation in place of a symmetric n x n matrix stored by rows in a[n * n];
/// false when a squared pivot falls below minPivot (a fit without spread in some direction).
MM_INLINE bool choleskyInPlace(double* a, int n, double minPivot) {
    for (int k = 0; k < n; ++k) {
        double d = a[k * n + k];
        for (int m = 0; m < k; ++m) d -= a[k * n + m] * a[k * n + m];
        if (!(d > minPivot)) return false;
        const double l = sqrt(d);
        a[k * n + k] = l;
        for (int r = k + 1; r < n; ++r) {
            double s = a[r * n + k];
            for (int m = 0; m < k; ++m) s -= a[r * n + m] * a[k * n + m];
            a[r * n + k] = s / l;
        }
    }
    return true;
}

/// Solves L L^T x = b for the factor of choleskyInPlace; b is overwritten with x.
MM_INLINE void choleskySolve(const double* l, int n, double* b) {
    for (int r = 0; r < n; ++r) {
        double s = b[r];
        for (int m = 0; m < r; ++m) s -= l[r * n + m] * b[m];
        b[r] = s / l[r * n + r];
    }
    for (int r = n - 1; r >= 0; --r) {
        double s = b[r];
        for (int m = r + 1; m < n; ++m) s -= l[m * n + r] * b[m];
        b[r] = s / l[r * n + r];
    }
}

/// u_b - u_i of a wall particle b in particle i's fit: the wall as a free-slip mirror of the
/// body, u_b = u_i - 2 (u_i . n) n for static walls, with n the unit normal from the walls
/// towards i (wallNormal, the direction of -sum_b V_b grad W_ib). The fit then reads a body
/// that approaches the wall as compressed along n, the contact's pressure, and one that slides
/// along it as unsheared; Coulomb friction acts in the force (addSolidStressForce).
MM_INLINE Vec3 wallGhostVelocityOffset(Vec3 vi, Vec3 wallNormal) {
    const float n2 = dot(wallNormal, wallNormal);
    if (!(n2 > 0.0f)) return Vec3{0.0f, 0.0f, 0.0f};
    return (-2.0f * dot(vi, wallNormal) / n2) * wallNormal;
}

/// A wall takes part in a particle's fit only once one of its particles is closer than this
/// many spacings (1 for a body particle resting over a wall particle, 1.22 over the middle of a
/// wall cell): engaged from the kernel's reach, the mirror would meet a falling body early and
/// hold it off the floor.
constexpr float kWallContactSpacings = 1.25f;

/// Over the last this many spacings of that reach the walls' members come in with a weight
/// rising smoothly from 0 to 1, so that their push grows from nothing as a particle closes in.
/// Switched on whole at the reach, the push of a compressed particle's stress appeared and
/// vanished there at full strength, more on the way out than on the way in, and a body landing
/// on its edge was pumped until its density exploded (README, Solids).
constexpr float kWallContactRamp = 0.25f;

/// The walls' weight in particle i's fit for its nearest wall particle at distance r, with
/// particle spacing dp: 0 beyond the reach, 1 within reach - ramp, a smoothstep between.
MM_INLINE float wallContactWeight(float r, float dp) {
    const float reach = kWallContactSpacings * dp, ramp = kWallContactRamp * dp;
    const float t = fminf(1.0f, fmaxf(0.0f, (reach - r) / ramp));
    return t * t * (3.0f - 2.0f * t);
}

/// Whether a wall in reach (kWallContactSpacings) is in contact with particle i, and so a
/// member of its fit: while it approaches the wall, or while its stress presses on it,
/// n . sigma_i n < 0 for the total stress sigma = s - p I. A mirror held in the fit as the body
/// leaves the wall would read the leaving as tension and pull the body back (the adjoint push
/// pulls). The contact is unilateral, as a floor is.
MM_INLINE bool wallsInFit(Vec3 vi, Vec3 wallNormal, const SymTensor& s, float p) {
    if (!(dot(wallNormal, wallNormal) > 0.0f)) return false;
    if (dot(vi, wallNormal) < 0.0f) return true;
    return dot(wallNormal, mul(s, wallNormal)) - p * dot(wallNormal, wallNormal) < 0.0f;
}

struct SolidOperatorArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    const SymTensor* stress;  // s and p of the last step, for wallsInFit
    const float* pressure;
    const float* solidFraction;  // eta of the phase field (26); null without phase change
    GridView grid;
    BoundaryView boundary;  // walls: members of the fit (see wallGhostVelocityOffset)
    float spacing;  // dp: the walls' contact reach is in spacings (wallContactWeight)
    KernelParams kernel;
    SolidOperatorRows* rows;  // out: B_i; null when no material uses the fit
    Mat3* gradient;           // out: (grad u)_ab = du_a / dx_b
    float* waveRate;          // out: c_P sum_j |w_ij| (1/s), for the time-step bound; null with rows
};

/// The fit's rows B_i, the velocity gradient and c_P sum_j |w_ij| of particle i: the operator's
/// gain times the wave speed bounds the fastest elastic frequency the particle takes part in. Where the nine-term
/// fit is not determined (fewer than kMinQuadraticFitMembers neighbours of its body, or a set
/// without spread in some direction) the uncorrected weights w_ij = V_j W_ij d_ij / (M h) are
/// used, M = int W (x / h)^2 dV: the gradient a full neighbourhood reads exactly, a sparse one less.
MM_INLINE void computeSolidOperator(int i, const SolidOperatorArgs& a) {
    SolidOperatorRows B{}, BL{};
    bool hasLinear = false;
    const uint32_t mi = a.material[i];
    if (a.solids[mi].model == SolidModel::None || !a.solids[mi].quadraticFit) {
        a.gradient[i] = a.solids[mi].model == SolidModel::None ? zeroMat3()
                                                : sphVelocityGradient(i, a.position, a.velocity, a.mass, a.density,
                                                                      a.material, a.solidFraction, a.grid, a.kernel);
        if (a.rows) {
            a.rows[i] = B;
            a.waveRate[i] = 0.0f;  // the sound speed's step holds for SPH sums
        }
        return;
    }
    const Vec3 xi = a.position[i], vi = a.velocity[i];
    const float h = 0.5f * a.kernel.H, invh = 1.0f / h;
    const float H2 = a.kernel.H * a.kernel.H;
    float A[45] = {};  // lower triangle by rows
    float S = 0.0f;
    auto addMoment = [&](float vw, Vec3 xij) {
        float P[9];
        quadraticBasis((-invh) * xij, P);
        int k = 0;
        for (int r = 0; r < 9; ++r)
            for (int c = 0; c <= r; ++c) A[k++] += vw * P[r] * P[c];
        S += vw;
    };
    int ownMembers = 0;
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        addMoment(a.mass[j] / a.density[j] * kernelW(a.kernel, sqrtf(r2)), xij);
        ++ownMembers;
    });
    Vec3 wallNormal{0.0f, 0.0f, 0.0f};
    float nearestWall2 = H2;
    if (a.boundary.count > 0)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            wallNormal -= a.boundary.volume[b] * kernelGradW(a.kernel, xib, sqrtf(r2));
            nearestWall2 = r2 < nearestWall2 ? r2 : nearestWall2;
        });
    B.wallWeight = wallsInFit(vi, wallNormal, a.stress[i], a.pressure[i])
                       ? wallContactWeight(sqrtf(nearestWall2), a.spacing)
                       : 0.0f;
    if (B.wallWeight > 0.0f)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            addMoment(B.wallWeight * a.boundary.volume[b] * kernelW(a.kernel, sqrtf(r2)), xib);
        });
    const Vec3 ghostOffset = wallGhostVelocityOffset(vi, wallNormal);
    // The linear fit's rows from the first three moments; false where they are ill-conditioned.
    auto linearRows = [&](SolidOperatorRows& out) {
        double L[9];
        for (int r = 0, k = 0; r < 3; ++r)
            for (int c = 0; c <= r; ++c, ++k) L[r * 3 + c] = L[c * 3 + r] = double(A[k]) / double(S);
        if (!choleskyInPlace(L, 3, double(kLinearFitMinPivot))) return false;
        for (int row = 0; row < 3; ++row) {
            double e[3] = {};
            e[row] = 1.0;
            choleskySolve(L, 3, e);
            for (int c = 0; c < 3; ++c) out.r[row][c] = float(e[c] / (double(S) * double(h)));
        }
        return true;
    };
    if (S > 0.0f) {
        double M[81];
        for (int r = 0, k = 0; r < 9; ++r)
            for (int c = 0; c <= r; ++c, ++k) M[r * 9 + c] = M[c * 9 + r] = double(A[k]) / double(S);
        for (int q = 3; q < 9; ++q) M[q * 9 + q] += double(kSolidOperatorRidge);
        // The normalised moments of a full neighbourhood are near 1 and the ridge keeps every
        // quadratic pivot above 1e-3, so a pivot below half of that is a direction without spread
        // (a sheet one particle thick), where the fit's weights would have no bound. A set too
        // flat for the linear fit leaves the quadratic one's linear terms unbounded as well.
        hasLinear = linearRows(BL);
        if (hasLinear && ownMembers >= kMinQuadraticFitMembers &&
            choleskyInPlace(M, 9, 0.5 * double(kSolidOperatorRidge))) {
            for (int row = 0; row < 3; ++row) {
                double e[9] = {};
                e[row] = 1.0;
                choleskySolve(M, 9, e);  // row `row` of the inverse (A is symmetric)
                for (int c = 0; c < 9; ++c) B.r[row][c] = float(e[c] / (double(S) * double(h)));
            }
        } else {
            // Too few neighbours, or too flat a set, for the fit: the uncorrected weights, not
            // the linear fit, whose weights there swing with every move of a neighbour and
            // with them the force of the stress (a splash's rim blew up on them at 10 m/s).
            hasLinear = false;
            for (int k = 0; k < 3; ++k) B.r[k][k] = 1.0f / (a.kernel.secondMoment * h);
        }
    }
    Mat3 G = zeroMat3(), GL = zeroMat3();
    float norm = 0.0f, normL = 0.0f;
    auto addMember = [&](float vw, Vec3 xij, Vec3 du) {
        const Vec3 w = vw * operatorWeight(B, (-invh) * xij);
        addOuter(G, du, w, 1.0f);
        norm += length(w);
        if (hasLinear) {
            const Vec3 wl = vw * operatorWeight(BL, (-invh) * xij);
            addOuter(GL, du, wl, 1.0f);
            normL += length(wl);
        }
    };
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        addMember(a.mass[j] / a.density[j] * kernelW(a.kernel, sqrtf(r2)), xij, a.velocity[j] - vi);
    });
    if (B.wallWeight > 0.0f)
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, H2, [&](uint32_t b, Vec3 xib, float r2) {
            if (r2 == 0.0f) return;
            addMember(B.wallWeight * a.boundary.volume[b] * kernelW(a.kernel, sqrtf(r2)), xib, ghostOffset);
        });
    // Gain cap: where h sum_j |w_ij| exceeds kQuadraticFitGainCap (at corners, and where an
    // impact crowds a neighbourhood), the rows are blended with the linear fit's, also exact
    // for rigid spin, just enough to meet it. By the triangle inequality the blend's gain is
    // at most the blend of the two gains, which is what the time step takes.
    const float cap = kQuadraticFitGainCap * invh;
    if (hasLinear && norm > cap && normL < norm) {
        const float t = fminf(1.0f, (norm - cap) / (norm - normL));
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 9; ++c) B.r[r][c] = (1.0f - t) * B.r[r][c] + t * BL.r[r][c];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) G.m[r][c] = (1.0f - t) * G.m[r][c] + t * GL.m[r][c];
        norm = (1.0f - t) * norm + t * normL;
    }
    a.rows[i] = B;
    a.gradient[i] = G;
    a.waveRate[i] = a.solids[mi].waveSpeed * norm;
}

/// T_i = sigma_i B_i in place of B_i, for the total stress sigma = s - p I plus the hourglass
/// damping's stress (null without it): what the force needs of each particle, computed once
/// rather than per pair.
MM_INLINE void multiplyStressIntoRows(int i, SolidOperatorRows* rows, const SymTensor* stress, const float* pressure,
                                      const Mat3* hourglassStress, const uint32_t* material,
                                      const SolidMaterial* solids) {
    if (!solids[material[i]].quadraticFit) return;
    const SymTensor s = stress[i];
    const float p = pressure[i];
    Mat3 sigma = toMat3(SymTensor{s.xx - p, s.yy - p, s.zz - p, s.xy, s.yz, s.xz});
    if (hourglassStress)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) sigma.m[r][c] += hourglassStress[i].m[r][c];
    const SolidOperatorRows B = rows[i];
    SolidOperatorRows T;
    T.wallWeight = B.wallWeight;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 9; ++c)
            T.r[r][c] = sigma.m[r][0] * B.r[0][c] + sigma.m[r][1] * B.r[1][c] + sigma.m[r][2] * B.r[2][c];
    rows[i] = T;
}

struct HourglassArgs {
    const Vec3* position;
    const Vec3* velocity;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    const SolidOperatorRows* rows;  // B_i, for the walls' weight in each fit
    const Mat3* gradient;           // (grad u)_i of computeSolidOperator
    const Vec3* referencePosition;  // X_i, the rest state; null without the stiffness
    const Mat3* deformation;        // F_i (computeRestGradient); null without the stiffness
    GridView grid;
    KernelParams kernel;
    Vec3* acceleration;  // in/out: the pairs' damping and stiffness are added
    Mat3* stress;        // out: the damping's share through the gradients, for multiplyStressIntoRows
    float* waveRate;     // in/out: the stiffness's springs raise the fastest frequency (computeSolidOperator)
};

/// Hourglass control of the quadratic fit. No fit sees a zigzag of particles (pairs closing in,
/// layers passing through each other): its gradient is the same with or without it, so no stress
/// resists it. Two pair terms act on it (Ganzenmueller 2015's control), each zero for every
/// quadratic field, so that rigid motion, stretch and bending are left alone.
///
/// Damping, on velocities. The part of a pair's relative velocity that the mean of their fitted
/// gradients does not explain, along the pair,
///   s_ij = (u_ji - (L_i + L_j) x_ji / 2) . n_ij,  n_ij = x_ji / r_ij,  x_ji = x_j - x_i,
/// is damped by the dissipation D = 1/2 sum_pairs m_i c_ij s_ij^2, c_ij = nu V_ij w_ij with the
/// Laplacian's pair weight w_ij (brookshawWeight), V_ij = 2 m_j / (rho_i + rho_j) and viscosity
/// nu = xi c_P h. The force is -dD/du: the pair term a_i = sum_j c_ij s_ij n_ij, and through the
/// gradients a stress -rho_i / 2 sum_j c_ij s_ij n_ij (x) x_ji that the fit's adjoint applies
/// (addSolidStressForce), so that the damping only ever takes energy out (the pair term alone,
/// with the gradients held, derives from no dissipation). Pairs with a wall in either fit are
/// left out: the wall's mirror is in that gradient, not in the pair's relative velocity.
///
/// Stiffness, on positions. The damping stops a zigzag growing fast, not one that creeps in at
/// rest, where the velocities are near zero. The part of a pair's offset that the mean of their
/// deformation gradients (computeRestGradient) does not explain, e_ij = (x_ji - (F_i + F_j) X_ji /
/// 2) . n_ij, with X the rest state, is held by a spring of stiffness
/// k_ij = alpha G (2 / (rho_i + rho_j))^2 m_j w(X_ij): a_i = sum_j k_ij e_ij n_ij, a central
/// pair force (momentum and angular momentum exact) that is -dE/dx of E = 1/2 sum m_i k_ij e_ij^2
/// to first order in e. Weighed in the rest state, a pair that was not neighbours there (a
/// fold, a tear closing) takes no spring. Its springs raise a particle's fastest frequency to at
/// most sqrt(omega^2 + 2 sum_j k_ij) (Gershgorin), which the time step takes.
MM_INLINE void addHourglassControl(int i, const HourglassArgs& a) {
    const uint32_t mi = a.material[i];
    const SolidMaterial& m = a.solids[mi];
    Mat3 H = zeroMat3();
    if (m.model == SolidModel::None || !m.quadraticFit) {
        a.stress[i] = H;
        return;
    }
    const float nu = m.hourglassControl * m.waveSpeed * (0.5f * a.kernel.H) * (1.0f - a.rows[i].wallWeight);
    const bool stiff = a.referencePosition && m.hourglassStiffness > 0.0f && det(a.deformation[i]) > 0.0f;
    const float stiffness = stiff ? m.hourglassStiffness * m.shearModulus : 0.0f;
    const float H2 = a.kernel.H * a.kernel.H;
    const Vec3 xi = a.position[i], ui = a.velocity[i];
    const Mat3 Li = a.gradient[i];
    Vec3 acc{0.0f, 0.0f, 0.0f};
    float springs = 0.0f;  // sum_j k_ij
    forEachNeighbour(a.grid, a.position, xi, H2, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        const Vec3 xji = -xij;
        const Vec3 n = (1.0f / sqrtf(r2)) * xji;
        const float pairDensity = 2.0f / (a.density[i] + a.density[j]);
        const float c = nu * (1.0f - a.rows[j].wallWeight) * a.mass[j] * pairDensity * brookshawWeight(a.kernel, xij, r2);
        if (c > 0.0f) {
            const Vec3 predicted = 0.5f * (mul(Li, xji) + mul(a.gradient[j], xji));  // (L_i + L_j) x_ji / 2
            const float cs = c * dot(a.velocity[j] - ui - predicted, n);
            acc += cs * n;
            addOuter(H, n, xji, -0.5f * a.density[i] * cs);
        }
        if (!stiff || !(det(a.deformation[j]) > 0.0f)) return;
        const Vec3 Xji = a.referencePosition[j] - a.referencePosition[i];
        const float R2 = dot(Xji, Xji);
        if (!(R2 > 0.0f && R2 < H2)) return;
        const float k = stiffness * pairDensity * pairDensity * a.mass[j] * brookshawWeight(a.kernel, Xji, R2);
        const Vec3 rest = 0.5f * (mul(a.deformation[i], Xji) + mul(a.deformation[j], Xji));  // (F_i + F_j) X_ji / 2
        acc += (k * dot(xji - rest, n)) * n;
        springs += k;
    });
    a.acceleration[i] += acc;
    a.stress[i] = H;
    if (springs > 0.0f) a.waveRate[i] = sqrtf(a.waveRate[i] * a.waveRate[i] + 2.0f * springs);
}

struct RestGradientArgs {
    const Vec3* position;
    const Vec3* referencePosition;  // X_i, the rest state
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    GridView grid;
    KernelParams kernel;
    Mat3* deformation;  // out: F_i; zero where the rest state cannot be read (no stiffness there)
};

/// F_i = dx/dX, the weighted least-squares affine map x = c + F X over the particle's own body,
/// itself included, with weights V_j W_ij: F = S_xX S_XX^-1 with the covariances S of the
/// members' offsets from their weighted means. Exact for every affine map, and for a quadratic
/// one where the neighbourhood is symmetric (the even terms do not tilt the fit). With the
/// particle as one member of the fit's centre, not its origin (as in computeSolidOperator), a
/// particle pushed into the body at an edge is not read as the body's deformation; read afresh
/// each step, F does not drift (README, Solids, has what either did to a landing jelly). Where
/// the rest neighbourhood is degenerate or det F is outside [0.1, 10] (a fold), F is zero and
/// the particle takes no stiffness.
MM_INLINE void computeRestGradient(int i, const RestGradientArgs& a) {
    const uint32_t mi = a.material[i];
    const SolidMaterial& m = a.solids[mi];
    a.deformation[i] = zeroMat3();
    if (m.model == SolidModel::None || !m.quadraticFit || !(m.hourglassStiffness > 0.0f)) return;
    const Vec3 xi = a.position[i], Xi = a.referencePosition[i];
    float S = a.mass[i] / a.density[i] * kernelW(a.kernel, 0.0f);
    Vec3 meanx{0.0f, 0.0f, 0.0f}, meanX{0.0f, 0.0f, 0.0f};  // weighted sums of the offsets from i
    Mat3 xX = zeroMat3(), XX = zeroMat3();
    forEachNeighbour(a.grid, a.position, xi, a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        const float w = a.mass[j] / a.density[j] * kernelW(a.kernel, sqrtf(r2));
        const Vec3 Xji = a.referencePosition[j] - Xi;
        S += w;
        meanx += w * (-xij);
        meanX += w * Xji;
        addOuter(xX, -xij, Xji, w);
        addOuter(XX, Xji, Xji, w);
    });
    meanx = (1.0f / S) * meanx;
    addOuter(xX, meanx, meanX, -1.0f);
    addOuter(XX, (1.0f / S) * meanX, meanX, -1.0f);
    const float h = 0.5f * a.kernel.H, dXX = det(XX), scale = S * h * h;
    if (!(dXX > 1e-3f * scale * scale * scale)) return;
    const Mat3 F = mul(xX, inverse(XX, dXX));
    const float dF = det(F);
    if (dF > 0.1f && dF < 10.0f) a.deformation[i] = F;
}

struct SolidForceArgs {
    const Vec3* position;
    const float* mass;
    const float* density;
    const uint32_t* material;
    const SolidMaterial* solids;
    const SolidOperatorRows* stressRows;  // T_i = sigma_i B_i (multiplyStressIntoRows)
    const SymTensor* stress;              // deviatoric s, for the SPH sums of granular matter
    const SymTensor* artificial;          // R of each particle (kernels/elastoplastic.h)
    const float* solidFraction;           // eta of the phase field (24); null without phase change
    GridView grid;
    BoundaryView boundary;
    KernelParams kernel;
    float spacingKernel;  // 1 / W(particle spacing), for f_ij = W(r) / W(dp)
    const Vec3* velocity; // for the walls' friction
    float dt;             // the step the accelerations will be applied over (0 at the initial state)
    Vec3* acceleration;   // in/out: the solid's internal force is added
    float* artificialRate;  // out: artificialStressRate (1/s), for the time step; null without artificial stress
};

/// a_i += (1 / rho_i) sum_j V_j W_ij [T_i P(d_ij) - T_j P(d_ji)]
///        + sum_j m_j max(f_ij^4 - 1, 0) (R_i + R_j) . grad W_ij
/// over neighbours of the same material: the adjoint of the gradient above for the total
/// stress (the WCSPH pass leaves these pairs' pressure to this one; P(d_ji) is P(d_ij) with its
/// linear terms negated), and the artificial stress of Gray et al. 2001 against clumping under
/// tension. Gray et al. weigh it by f^4 = (W(r) / W(dp))^4, which is 1 for a pair at the rest
/// spacing: on an undisturbed lattice it then acts as a second, softer stress, and a bent beam
/// runs slow by a few per cent. Weighed by f^4 - 1 for pairs closer than the spacing (f > 1)
/// and 0 otherwise, it repels a pair that closes in as strongly, and leaves the lattice alone.
MM_INLINE void addSolidStressForce(int i, const SolidForceArgs& a) {
    const uint32_t mi = a.material[i];
    if (a.solids[mi].model == SolidModel::None) {
        if (a.artificialRate) a.artificialRate[i] = 0.0f;
        return;
    }
    float closest = 0.0f;  // the largest weight of the artificial stress on a pair in tension
    const SolidMaterial& m = a.solids[mi];
    if (!m.quadraticFit) {
        a.acceleration[i] += sphStressDivergence(i, a.position, a.mass, a.density, a.material, a.solidFraction,
                                                 a.stress, a.artificial, a.grid, a.kernel, a.spacingKernel,
                                                 a.artificialRate ? &closest : nullptr);
        if (a.artificialRate) a.artificialRate[i] = artificialStressRate(m, closest, a.kernel);
        return;
    }
    const Vec3 xi = a.position[i];
    const float invh = 2.0f * a.kernel.invH;
    const SymTensor Ri = a.artificial[i];
    const SolidOperatorRows Ti = a.stressRows[i];
    Vec3 stressForce{0.0f, 0.0f, 0.0f}, acc{0.0f, 0.0f, 0.0f};
    forEachNeighbour(a.grid, a.position, xi, a.kernel.H * a.kernel.H, [&](uint32_t j, Vec3 xij, float r2) {
        if (r2 == 0.0f || a.material[j] != mi) return;
        const float r = sqrtf(r2);
        const float W = kernelW(a.kernel, r);
        const SolidOperatorRows& Tj = a.stressRows[j];
        float P[9];
        quadraticBasis((-invh) * xij, P);  // d = (x_j - x_i) / h
        float f[3];
        for (int k = 0; k < 3; ++k) {
            float sum = 0.0f;
            for (int c = 0; c < 3; ++c) sum += (Ti.r[k][c] + Tj.r[k][c]) * P[c];
            for (int c = 3; c < 9; ++c) sum += (Ti.r[k][c] - Tj.r[k][c]) * P[c];
            f[k] = sum;
        }
        stressForce += (a.mass[j] / a.density[j] * W) * Vec3{f[0], f[1], f[2]};
        const float q = W * a.spacingKernel, weight = artificialStressWeight(q * q * q * q, true);
        if (weight > 0.0f) {
            const SymTensor R = Ri + a.artificial[j];
            acc += (a.mass[j] * weight) * mul(R, kernelGradW(a.kernel, xij, r));
            if (weight > closest && ddot(R, R) > 0.0f) closest = weight;
        }
    });
    if (a.artificialRate) a.artificialRate[i] = artificialStressRate(m, closest, a.kernel);
    // Walls: the adjoint of their ghost velocities in the fit (wallGhostVelocityOffset), which
    // depend on u_i through -2 (u_i . n) n, so the force is 2 n (n . sigma_i sum_b w_ib): a
    // push along the normal only, of the body's stress across the contact.
    // Coulomb friction takes this push as the normal one where it pushes. It is not clipped
    // where it pulls: a particle's share of the contact alternates in sign between the layers
    // near a sheared contact, and clipping the pulls lifted a sliding block off the floor.
    if (Ti.wallWeight > 0.0f) {
        Vec3 wallTraction{0.0f, 0.0f, 0.0f}, wallNormal{0.0f, 0.0f, 0.0f};
        float mu = 0.0f;
        forEachNeighbour(a.boundary.grid, a.boundary.position, xi, a.kernel.H * a.kernel.H,
                         [&](uint32_t b, Vec3 xib, float r2) {
                             if (r2 == 0.0f) return;
                             const float r = sqrtf(r2);
                             const float vw = Ti.wallWeight * a.boundary.volume[b] * kernelW(a.kernel, r);
                             wallTraction += vw * operatorWeight(Ti, (-invh) * xib);
                             wallNormal -= a.boundary.volume[b] * kernelGradW(a.kernel, xib, r);
                             mu = mu > a.boundary.friction[b] ? mu : a.boundary.friction[b];
                         });
        const float n2 = dot(wallNormal, wallNormal);
        const float normal = n2 > 0.0f ? 2.0f * dot(wallNormal, wallTraction) / n2 : 0.0f;
        const Vec3 push = (normal / a.density[i]) * wallNormal;
        acc += push;
        if (normal > 0.0f) acc += wallFriction(push, a.velocity[i], mu, a.dt);
    }
    a.acceleration[i] += (1.0f / a.density[i]) * stressForce + acc;
}

}  // namespace mmsim
