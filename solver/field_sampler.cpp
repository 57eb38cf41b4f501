#include "solver/field_sampler.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "kernels/field_sample.h"
#include "solver/launch.h"
#include "solver/neighbour_grid.h"

namespace mmsim {

namespace {
const char* const kPoint = "sample_point";
const char* const kDensity = "sample_density";
const char* const kVelocity = "sample_velocity";
const char* const kAverage = "sample_average";
std::string averagedField(int k) { return "averaged_" + std::to_string(k); }
}  // namespace

FieldSampler::FieldSampler(Backend backend, const KernelParams& kernel)
    : backend_(backend), kernel_(kernel), particles_(backend) {
    for (const FieldSpec& s : coreFieldSpecs())
        if (s.name == field::position || s.name == field::mass || s.name == field::material || s.name == field::velocity)
            particles_.addField(s);
}

void FieldSampler::setParticles(const std::vector<uint32_t>& position, const std::vector<uint32_t>& mass,
                                const std::vector<uint32_t>& material, const std::vector<uint32_t>& velocity,
                                const std::vector<std::vector<uint32_t>>& averaged) {
    const int n = int(mass.size());
    for (std::size_t k = 0; k < averaged.size(); ++k)
        particles_.addField({averagedField(int(k)), FieldType::Float32, 1, "", "field to average"});
    particles_.resize(n);
    for (std::size_t k = 0; k < averaged.size(); ++k) particles_.uploadWords(averagedField(int(k)), averaged[k]);
    averaged_ = int(averaged.size());
    particles_.uploadWords(field::position, position);
    particles_.uploadWords(field::mass, mass);
    particles_.uploadWords(field::material, material);
    hasVelocity_ = !velocity.empty();
    if (hasVelocity_) particles_.uploadWords(field::velocity, velocity);
    // The grid spans the particles' bounding box; a point outside it still finds every particle
    // within H, because cell lookups clamp to the border cells.
    lower_ = Vec3{1e30f, 1e30f, 1e30f};
    upper_ = Vec3{-1e30f, -1e30f, -1e30f};
    for (int i = 0; i < n; ++i) {
        float x[3];
        std::memcpy(x, &position[3 * std::size_t(i)], sizeof x);
        lower_ = Vec3{std::min(lower_.x, x[0]), std::min(lower_.y, x[1]), std::min(lower_.z, x[2])};
        upper_ = Vec3{std::max(upper_.x, x[0]), std::max(upper_.y, x[1]), std::max(upper_.z, x[2])};
    }
    if (n == 0) lower_ = upper_ = Vec3{0.0f, 0.0f, 0.0f};
}

SampledFields FieldSampler::sample(const std::vector<Vec3>& points, const std::vector<int>& materials, bool velocity) {
    SampledFields out;
    const int n = int(points.size());
    const Vec3 margin{kernel_.H, kernel_.H, kernel_.H};
    const Vec3 lower = lower_ - margin, upper = upper_ + margin;
    // Cells of H, or larger where a few particles far out would make them more than 2^24: any
    // cell of at least H finds every neighbour, only scanning more.
    const double cells = double(upper.x - lower.x) * double(upper.y - lower.y) * double(upper.z - lower.z) /
                         (double(kernel_.H) * kernel_.H * kernel_.H);
    const float cell = kernel_.H * float(std::max(1.0, 1.01 * std::cbrt(cells / double(1 << 24))));
    NeighbourGrid grid(backend_, lower, upper, cell);
    grid.sortAndBuild(particles_);

    ParticleStore samples(backend_);
    samples.addField({kPoint, FieldType::Float32, 3, "m", "sample point"});
    samples.addField({kDensity, FieldType::Float32, 1, "kg/m^3", "sampled density"});
    samples.addField({kVelocity, FieldType::Float32, 3, "m/s", "sampled velocity"});
    samples.addField({kAverage, FieldType::Float32, 1, "", "sampled average"});
    samples.resize(n);
    std::vector<float> flat(3 * std::size_t(n));
    std::memcpy(flat.data(), points.data(), flat.size() * sizeof(float));
    samples.uploadFloats(kPoint, flat);

    FieldSampleArgs a{samples.get<Vec3>(kPoint), particles_.get<Vec3>(field::position), particles_.get<float>(field::mass),
                      particles_.get<uint32_t>(field::material), nullptr, grid.view(), kernel_, -1,
                      samples.get<float>(kDensity), samples.get<Vec3>(kVelocity)};
    if (velocity && hasVelocity_) a.velocity = particles_.get<Vec3>(field::velocity);
    parallelFor(backend_, "sample_fields", n, MM_DEVICE_LAMBDA(int k) { sampleFields(k, a); });
    out.density = samples.downloadFloats(kDensity);
    if (a.velocity) {
        const std::vector<float> v = samples.downloadFloats(kVelocity);
        out.velocity.resize(std::size_t(n));
        std::memcpy(out.velocity.data(), v.data(), v.size() * sizeof(float));
    }
    for (int m : materials) {
        FieldSampleArgs one = a;
        one.onlyMaterial = m;
        one.velocity = nullptr;
        parallelFor(backend_, "sample_material_density", n, MM_DEVICE_LAMBDA(int k) { sampleFields(k, one); });
        out.materialDensity.push_back(samples.downloadFloats(kDensity));
    }
    for (int f = 0; f < averaged_; ++f) {
        const FieldAverageArgs avg{a.point, a.position, a.mass, particles_.get<float>(averagedField(f)),
                                   a.grid, kernel_, samples.get<float>(kAverage)};
        parallelFor(backend_, "sample_average", n, MM_DEVICE_LAMBDA(int k) { sampleAverage(k, avg); });
        out.averages.push_back(samples.downloadFloats(kAverage));
    }
    return out;
}

}  // namespace mmsim
