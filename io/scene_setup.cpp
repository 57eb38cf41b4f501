#include "io/scene_setup.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "io/json_reader.h"
#include "io/mesh_source.h"
#include "kernels/sph_kernel.h"
#include "modules/registry.h"
#include "solver/material_constants.h"
#include "solver/errors.h"

namespace mmsim {

namespace {
Vec3 toVec3(const Vec3d& v) { return Vec3{float(v[0]), float(v[1]), float(v[2])}; }

constexpr double kDegree = 3.14159265358979323846 / 180.0;

/// R = Rz Ry Rx: rotations about x, then y, then z, by the given degrees.
Mat3 rotationFromDegrees(const Vec3d& deg) {
    const double a = deg[0] * kDegree, b = deg[1] * kDegree, c = deg[2] * kDegree;
    const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c), sc = std::sin(c);
    const double m[3][3] = {{cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa},
                            {sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa},
                            {-sb, cb * sa, cb * ca}};
    Mat3 R;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) R.m[i][j] = float(m[i][j]);
    return R;
}

/// Index range of lattice points (i + 1/2) dx strictly inside [lo, hi] along one axis.
void latticeRange(double lo, double hi, double dx, long& first, long& last) {
    first = long(std::ceil(lo / dx - 0.5 - 1e-9));
    last = long(std::floor(hi / dx - 0.5 + 1e-9));
}
/// Lattice boxes beyond kMaxParticles points are refused before any memory is taken: a
/// mistyped spacing must be a clear scene error, not an allocation failure.
constexpr double kMaxParticles = 1e9;

void checkLatticeSize(const long first[3], const long last[3], double dx) {
    double n = 1.0;
    for (int k = 0; k < 3; ++k) n *= double(std::max(0L, last[k] - first[k] + 1));
    if (n > kMaxParticles) {
        char text[160];
        std::snprintf(text, sizeof text, "= %g m would make about %.3g particles in one shape; at most %.0g are allowed",
                      dx, n, kMaxParticles);
        sceneError("simulation.particle_spacing", text);
    }
}
}  // namespace

Vec3d shapeCentre(const ShapeConfig& shape) {
    if (shape.type == "box")
        return {0.5 * (shape.min[0] + shape.max[0]), 0.5 * (shape.min[1] + shape.max[1]), 0.5 * (shape.min[2] + shape.max[2])};
    if (shape.type == "cylinder") return {shape.center[0], shape.center[1] + 0.5 * shape.height, shape.center[2]};
    if (shape.type == "mesh") return shape.translate;
    return shape.center;
}

std::vector<Vec3> sampleShape(const ShapeConfig& shape, double dx, const std::string& key) {
    Vec3d lo = shape.min, hi = shape.max;
    std::unique_ptr<MeshVolume> mesh;
    if (shape.type == "mesh") {
        try {
            mesh = std::make_unique<MeshVolume>(shape);
        } catch (const Error& e) {
            if (key.empty()) throw;
            throw Error(e.kind(), key + ".file: " + e.what());
        }
        lo = mesh->lower();
        hi = mesh->upper();
    } else if (shape.type != "box") {
        for (int k = 0; k < 3; ++k) {
            lo[k] = shape.center[k] - shape.radius;
            hi[k] = shape.center[k] + shape.radius;
        }
    }
    if (shape.type == "cylinder") lo[1] = shape.center[1], hi[1] = shape.center[1] + shape.height;
    long first[3], last[3];
    for (int k = 0; k < 3; ++k) latticeRange(lo[k], hi[k], dx, first[k], last[k]);
    checkLatticeSize(first, last, dx);
    // At half the spacing the inside test interpolates between distance samples no farther
    // apart than half a particle.
    if (mesh) mesh->buildDistanceField(0.5 * dx);
    std::vector<Vec3> points;
    for (long z = first[2]; z <= last[2]; ++z)
        for (long y = first[1]; y <= last[1]; ++y)
            for (long x = first[0]; x <= last[0]; ++x) {
                const Vec3d p{(x + 0.5) * dx, (y + 0.5) * dx, (z + 0.5) * dx};
                const double dxc = p[0] - shape.center[0], dyc = p[1] - shape.center[1], dzc = p[2] - shape.center[2];
                if (shape.type == "sphere" && dxc * dxc + dyc * dyc + dzc * dzc > shape.radius * shape.radius) continue;
                if (shape.type == "cylinder" && dxc * dxc + dzc * dzc > shape.radius * shape.radius) continue;
                if (mesh && !mesh->contains(p)) continue;
                points.push_back(toVec3(p));
            }
    return points;
}

std::vector<Vec3> sampleBoundary(const BoundaryConfig& b, double dx, const std::string& key) {
    if (b.mode == "solid") return sampleShape(b.shape, dx, key);
    // The container's walls are the lattice layers just outside the box, so that boundary and
    // fluid particles form one continuous lattice at the wall.
    long first[3], last[3];
    for (int k = 0; k < 3; ++k) latticeRange(b.shape.min[k], b.shape.max[k], dx, first[k], last[k]);
    const char* axes = "xyz";
    long lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
        const bool openLow = std::count(b.openSides.begin(), b.openSides.end(), std::string("-") + axes[k]) > 0;
        const bool openHigh = std::count(b.openSides.begin(), b.openSides.end(), std::string("+") + axes[k]) > 0;
        lo[k] = openLow ? first[k] : first[k] - b.layers;
        hi[k] = openHigh ? last[k] : last[k] + b.layers;
    }
    checkLatticeSize(lo, hi, dx);
    std::vector<Vec3> points;
    for (long z = lo[2]; z <= hi[2]; ++z)
        for (long y = lo[1]; y <= hi[1]; ++y)
            for (long x = lo[0]; x <= hi[0]; ++x) {
                const bool inside = x >= first[0] && x <= last[0] && y >= first[1] && y <= last[1] &&
                                    z >= first[2] && z <= last[2];
                if (!inside) points.push_back(Vec3{float((x + 0.5) * dx), float((y + 0.5) * dx), float((z + 0.5) * dx)});
            }
    return points;
}

SimulationSetup buildSetup(const Scene& scene, Backend backend) {
    const SimulationConfig& sim = scene.simulation;
    SimulationSetup s;
    s.backend = backend;
    s.particleSpacing = float(sim.particleSpacing);
    s.supportRadius = float(sim.supportRatio * sim.particleSpacing);
    s.kernelShape = sim.kernelShape;
    s.gravity = toVec3(sim.gravity);
    s.timeStep.cfl = float(sim.cfl);
    s.timeStep.forceFactor = float(sim.forceFactor);
    s.timeStep.dtMax = float(sim.dtMax);
    s.timeStep.dtMin = float(sim.dtMin);

    // Each lattice particle stands for one cell of the lattice: V = dx^3, m = rho0 dx^3.
    const float latticeVolume = float(sim.particleSpacing * sim.particleSpacing * sim.particleSpacing);

    for (const std::string& name : scene.modules) s.modules.push_back(&moduleSpec(name));
    for (const MaterialConfig& m : scene.materials) {
        s.materialKinds.push_back(m.kind);
        s.materialNames.push_back(m.name);
        s.materialValues.push_back(m.values);
    }
    for (const SourceConfig& src : scene.sources) s.sourceValues.push_back(src.values);
    for (const BoundaryConfig& b : scene.boundaries) s.boundaryValues.push_back(b.values);

    for (const SourceConfig& src : scene.sources) {
        const std::string key = "sources[" + std::to_string(&src - scene.sources.data()) + "]";
        std::vector<Vec3> pts = sampleShape(src.shape, sim.particleSpacing, key);
        if (pts.empty())
            sceneError(key,
                       "holds no particle at simulation.particle_spacing = " + std::to_string(sim.particleSpacing) +
                           " m: the shape is smaller than one spacing");
        s.sourceOf.insert(s.sourceOf.end(), pts.size(), uint32_t(&src - scene.sources.data()));
        const float rho0 = float(scene.materials[std::size_t(src.materialIndex)].values.number("density"));
        const bool fixed = src.values.flag("fixed");
        const Vec3 centre = toVec3(shapeCentre(src.shape));
        const Mat3 R = rotationFromDegrees(src.rotation);
        const Vec3 omega = toVec3(src.angularVelocity);
        for (Vec3& p : pts) {
            const Vec3 d = p - centre;
            const Vec3 r{R.m[0][0] * d.x + R.m[0][1] * d.y + R.m[0][2] * d.z,
                         R.m[1][0] * d.x + R.m[1][1] * d.y + R.m[1][2] * d.z,
                         R.m[2][0] * d.x + R.m[2][1] * d.y + R.m[2][2] * d.z};
            p = centre + r;
            // u = u0 + omega x (x - c): a rigid spin about the shape's centre.
            const Vec3 spin{omega.y * r.z - omega.z * r.y, omega.z * r.x - omega.x * r.z, omega.x * r.y - omega.y * r.x};
            s.position.push_back(p);
            s.velocity.push_back(fixed ? Vec3{0, 0, 0} : toVec3(src.velocity) + spin);
            s.mass.push_back(rho0 * latticeVolume);
            s.density.push_back(rho0);
            s.material.push_back(uint32_t(src.materialIndex));
        }
    }
    for (const BoundaryConfig& b : scene.boundaries) {
        const std::size_t index = std::size_t(&b - scene.boundaries.data());
        const std::vector<Vec3> pts = sampleBoundary(b, sim.particleSpacing, "boundaries[" + std::to_string(index) + "]");
        s.boundaryPosition.insert(s.boundaryPosition.end(), pts.begin(), pts.end());
        s.boundaryVolume.insert(s.boundaryVolume.end(), pts.size(), latticeVolume);
        s.boundaryOf.insert(s.boundaryOf.end(), pts.size(), uint32_t(index));
    }

    // Bounds of everything, for the domain and for the speed of sound.
    Vec3 lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
    auto grow = [&](const Vec3& p) {
        lo = Vec3{std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = Vec3{std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    };
    for (const Vec3& p : s.position) grow(p);
    for (const Vec3& p : s.boundaryPosition) grow(p);
    // The keep box: the domain given, or around a scene with walls its bounds widened by half
    // their largest extent (room for a splash to rise and land); a particle that leaves it fell
    // off the scene (Simulation::removeParticlesOutside). Without walls nothing stops a fall, and
    // nothing is removed.
    if (sim.hasDomain) {
        s.hasKeepBox = true;
        s.keepLower = toVec3(sim.domainMin);
        s.keepUpper = toVec3(sim.domainMax);
    } else if (!s.boundaryPosition.empty()) {
        const Vec3 size = hi - lo;
        const float m = std::max(2.0f * s.supportRadius, 0.5f * std::max({size.x, size.y, size.z}));
        s.hasKeepBox = true;
        s.keepLower = lo - Vec3{m, m, m};
        s.keepUpper = hi + Vec3{m, m, m};
    }
    if (sim.hasDomain) {
        s.domainLower = toVec3(sim.domainMin);
        s.domainUpper = toVec3(sim.domainMax);
    } else if (!s.position.empty() || !s.boundaryPosition.empty()) {
        // A margin of two cells; particles that leave the domain are still found (clamped cells).
        const float m = 2.0f * s.supportRadius;
        s.domainLower = lo - Vec3{m, m, m};
        s.domainUpper = hi + Vec3{m, m, m};
    } else {
        s.domainLower = Vec3{0, 0, 0};
        s.domainUpper = Vec3{1, 1, 1};
    }

    deriveMaterialConstants(s, float(sim.deltaSph));
    startHydrostatic(s);
    return s;
}

}  // namespace mmsim
