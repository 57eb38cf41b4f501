// Render grids: the density grid is the SPH sum of the solver's kernel at voxel centres (checked
// against a direct sum), integrates to the particles' mass, the concentration grids add up to
// one, a z-up cache turns the scene's +y onto +z, and the file reads back through OpenVDB.
#include <catch2/catch.hpp>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "io/vdb_cache.h"
#include "kernels/sph_kernel.h"
#include "solver/field_sampler.h"
#include "tests/validation_support.h"

using namespace mmsim;
namespace fs = std::filesystem;

namespace {

uint32_t bits(float v) {
    uint32_t w;
    std::memcpy(&w, &v, 4);
    return w;
}

/// A block of 12 x 8 x 6 particles at spacing dx, two materials split at x = 0.05 m, moving
/// at (1, 2, 3) m/s.
ParticleFrame block(double dx) {
    ParticleFrame f;
    f.sceneName = "block";
    f.frame = 3;
    f.time = 0.1;
    f.materialNames = {"left", "right"};
    FrameField pos{{field::position, FieldType::Float32, 3, "m", ""}, {}};
    FrameField vel{{field::velocity, FieldType::Float32, 3, "m/s", ""}, {}};
    FrameField mass{{field::mass, FieldType::Float32, 1, "kg", ""}, {}};
    FrameField mat{{field::material, FieldType::UInt32, 1, "1", ""}, {}};
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 6; ++k) {
                // Off the voxel lattice by a fraction, as particles are after a few steps.
                const float x[3] = {float((i + 0.3) * dx), float((j + 0.55) * dx + 0.2), float((k + 0.1) * dx)};
                for (float c : x) pos.words.push_back(bits(c));
                for (float c : {1.0f, 2.0f, 3.0f}) vel.words.push_back(bits(c));
                mass.words.push_back(bits(float(1000.0 * dx * dx * dx)));
                mat.words.push_back(x[0] < 0.05f ? 0u : 1u);
            }
    f.count = 12 * 8 * 6;
    f.fields = {pos, vel, mass, mat};
    return f;
}

Vec3 positionOf(const ParticleFrame& f, int i) {
    float x[3];
    std::memcpy(x, &f.fields[0].words[3 * std::size_t(i)], sizeof x);
    return Vec3{x[0], x[1], x[2]};
}

}  // namespace

TEST_CASE("density, concentration and velocity grids of a particle block", "[io][vdb]") {
    const double dx = 0.01;
    const KernelParams kernel = makeKernelParams(2.6 * dx);
    const ParticleFrame frame = block(dx);
    FieldSampler sampler(Backend::Cpu, kernel);
    VdbOptions options;
    options.voxelSize = dx;
    options.concentration = {"left", "right"};
    options.velocity = true;
    const std::shared_ptr<VdbFrame> grids = buildVdbFrame(frame, sampler, kernel.H, options);

    const fs::path dir = fs::temp_directory_path() / "mmsim_vdb_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string path = (dir / "block.0003.vdb").string();
    writeVdbFrame(path, *grids);
    CHECK_FALSE(fs::exists(dir / ".block.0003.vdb.tmp"));

    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    openvdb::FloatGrid::Ptr density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    openvdb::FloatGrid::Ptr left = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("concentration_left"));
    openvdb::FloatGrid::Ptr right = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("concentration_right"));
    openvdb::Vec3SGrid::Ptr vel = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
    REQUIRE(density);
    REQUIRE(left);
    REQUIRE(right);
    REQUIRE(vel);
    CHECK(density->getGridClass() == openvdb::GRID_FOG_VOLUME);
    CHECK(density->voxelSize()[0] == Approx(dx));
    CHECK(density->metaValue<int32_t>("frame") == 3);
    CHECK(density->metaValue<std::string>("units") == "kg/m^3");

    // Every active voxel holds the direct SPH sum at its centre.
    double worst = 0.0, integral = 0.0, worstConcentration = 0.0, worstVelocity = 0.0;
    for (auto it = density->cbeginValueOn(); it; ++it) {
        const openvdb::Vec3d c = density->indexToWorld(it.getCoord());
        double rho = 0.0;
        for (int i = 0; i < frame.count; ++i)
            rho += 1000.0 * dx * dx * dx *
                   kernelW(kernel, length(positionOf(frame, i) - Vec3{float(c.x()), float(c.y()), float(c.z())}));
        worst = std::max(worst, std::fabs(*it - rho));
        integral += *it * dx * dx * dx;
        const double sum = left->tree().getValue(it.getCoord()) + right->tree().getValue(it.getCoord());
        worstConcentration = std::max(worstConcentration, std::fabs(sum - 1.0));
        worstVelocity = std::max(worstVelocity, double((vel->tree().getValue(it.getCoord()) - openvdb::Vec3s(1, 2, 3)).length()));
    }
    const double totalMass = frame.count * 1000.0 * dx * dx * dx;
    const double massError = (integral - totalMass) / totalMass;
    MMSIM_MEASURED("largest difference from the direct sum " << worst << " kg/m^3; integral " << integral
                                                             << " kg of " << totalMass << " kg (" << massError
                                                             << " relative)");
    CHECK(worst < 1e-3 * 1000.0);  // float sums in another order
    // The midpoint rule over voxels of the spacing integrates each kernel to within 0.1 %
    // (measured 0.03 % here); a topology dilated by one voxel instead of the kernel's reach of
    // three loses 1.2 % of the mass.
    CHECK(std::fabs(massError) < 1e-3);
    CHECK(worstConcentration < 1e-5);
    CHECK(worstVelocity < 1e-5);
    // Sparse: no voxel farther than H from every particle; a material's grid only where it is.
    CHECK(density->activeVoxelCount() < (12 + 6) * (8 + 6) * (6 + 6));
    CHECK(left->activeVoxelCount() < density->activeVoxelCount());
    file.close();
}

TEST_CASE("a z-up grid turns the scene's +y onto +z", "[io][vdb]") {
    const double dx = 0.01;
    const KernelParams kernel = makeKernelParams(2.6 * dx);
    FieldSampler sampler(Backend::Cpu, kernel);
    VdbOptions options;
    options.voxelSize = dx;
    options.zUp = true;
    options.velocity = true;
    const std::shared_ptr<VdbFrame> grids = buildVdbFrame(block(dx), sampler, kernel.H, options);
    // Its own folder: ctest runs test cases in parallel, and the block test empties the one it uses.
    const fs::path dir = fs::temp_directory_path() / "mmsim_vdb_test_zup";
    fs::create_directories(dir);
    const std::string path = (dir / "zup.vdb").string();
    writeVdbFrame(path, *grids);
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    openvdb::FloatGrid::Ptr density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    openvdb::Vec3SGrid::Ptr vel = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("vel"));
    // The block sits at sim y in [0.2, 0.28]: in the file that is z, and sim z becomes -y.
    const openvdb::CoordBBox box = density->evalActiveVoxelBoundingBox();
    const openvdb::Vec3d lo = density->indexToWorld(box.min()), hi = density->indexToWorld(box.max());
    const openvdb::Vec3d wmin(std::min(lo.x(), hi.x()), std::min(lo.y(), hi.y()), std::min(lo.z(), hi.z()));
    const openvdb::Vec3d wmax(std::max(lo.x(), hi.x()), std::max(lo.y(), hi.y()), std::max(lo.z(), hi.z()));
    CHECK(wmin.z() > 0.15);
    CHECK(wmax.z() < 0.33);
    CHECK(wmax.y() < 0.03);
    CHECK(wmin.y() < -0.05);
    // Velocity (1, 2, 3) in the scene is (1, -3, 2) in the file.
    const openvdb::Vec3s u = *vel->cbeginValueOn();
    CHECK(u.x() == Approx(1.0));
    CHECK(u.y() == Approx(-3.0));
    CHECK(u.z() == Approx(2.0));
    CHECK(file.getMetadata()->metaValue<std::string>("up_axis") == "z");
    file.close();
}

TEST_CASE("a particle kilometres away neither overflows the sampling grid nor changes the sums", "[io][vdb]") {
    // At H = 2.6 cm a box out to 5 km would hold 1e19 cells of H; the sampler widens its cells.
    const KernelParams kernel = makeKernelParams(0.026);
    auto words = [](const std::vector<float>& v) {
        std::vector<uint32_t> w(v.size());
        std::memcpy(w.data(), v.data(), 4 * v.size());
        return w;
    };
    const std::vector<float> position = {0.0f, 0.0f, 0.0f, 0.01f, 0.0f, 0.0f, 5000.0f, -5000.0f, 5000.0f};
    const std::vector<float> mass = {1.0f, 2.0f, 4.0f};
    FieldSampler sampler(Backend::Cpu, kernel);
    sampler.setParticles(words(position), words(mass), {0, 0, 0}, {});
    const SampledFields s = sampler.sample({Vec3{0.0f, 0.0f, 0.0f}, Vec3{5000.0f, -5000.0f, 5000.0f}}, {}, false);
    CHECK(s.density[0] == Approx(1.0 * kernelW(kernel, 0.0f) + 2.0 * kernelW(kernel, 0.01f)).epsilon(1e-5));
    CHECK(s.density[1] == Approx(4.0 * kernelW(kernel, 0.0f)).epsilon(1e-5));
}
