#pragma once
// Evaluates the particles' SPH fields at a list of points (the voxel centres of the render
// caches, io/vdb_cache.cpp) on the run's backend: the particles of a captured frame are
// uploaded into a store of their own, sorted into a neighbour grid over their bounding box,
// and kernels/field_sample.h runs once per point. The simulation's store is not touched.
#include <cstdint>
#include <vector>

#include "kernels/sph_kernel.h"
#include "solver/particle_store.h"

namespace mmsim {

struct SampledFields {
    std::vector<float> density;                        // rho(x) of all particles, kg/m^3
    std::vector<std::vector<float>> materialDensity;   // rho_k(x), one per requested material
    std::vector<Vec3> velocity;                        // mass-weighted velocity, when asked for
    std::vector<std::vector<float>> averages;          // mass-weighted averages of the scalar fields set
};

class FieldSampler {
public:
    FieldSampler(Backend backend, const KernelParams& kernel);

    /// The particles of one frame as raw 4-byte words (ParticleFrame layout): positions and
    /// velocities 3 words each; `velocity` may be empty when no velocity is sampled. `averaged`:
    /// scalar fields (one word per particle) whose mass-weighted averages sample() returns.
    void setParticles(const std::vector<uint32_t>& position, const std::vector<uint32_t>& mass,
                      const std::vector<uint32_t>& material, const std::vector<uint32_t>& velocity,
                      const std::vector<std::vector<uint32_t>>& averaged = {});

    SampledFields sample(const std::vector<Vec3>& points, const std::vector<int>& materials, bool velocity);

private:
    Backend backend_;
    KernelParams kernel_;
    ParticleStore particles_;
    Vec3 lower_{}, upper_{};
    bool hasVelocity_ = false;
    int averaged_ = 0;  // fields to average set for this frame
};

}  // namespace mmsim
