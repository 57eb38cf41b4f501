#pragma once
// OpenVDB render caches: OUT/<name>.NNNN.vdb with float fog-volume grids of the SPH fields
// (density, concentration_<material>, vel, and the modules' grids such as temperature) on a sparse grid around the particles. Built in two
// halves so that the file work can leave the step loop: buildVdbFrame samples the fields on the
// run's backend (FieldSampler) and fills the grids; writeVdbFrame compresses and writes them
// (the writer thread). OpenVDB stays inside vdb_cache.cpp: this header is safe for nvcc.
#include <memory>
#include <string>
#include <vector>

#include "io/particle_frame.h"
#include "solver/field_sampler.h"

namespace mmsim {

struct VdbOptions {
    double voxelSize = 0.0;                 // m
    bool density = true;
    std::vector<std::string> concentration; // material names: one grid each
    bool velocity = false;                  // "vel", Vec3
    struct Averaged {
        std::string grid, field, units;      // a module's grid: the mass-weighted average of a field
    };
    std::vector<Averaged> averaged;
    bool halfFloat = false;                 // stored as 16-bit floats
    bool zUp = false;                       // rotate the scene's +y onto +z (Blender)
};

struct VdbFrame;  // the grids of one frame, ready to write

/// Samples the frame's particles (position, mass, material, velocity fields) on `sampler`'s
/// backend and builds the grids: active voxels are those within the kernel support H of a
/// particle, minus any where every field is zero.
std::shared_ptr<VdbFrame> buildVdbFrame(const ParticleFrame& frame, FieldSampler& sampler, float supportRadius,
                                        const VdbOptions& options);

/// Writes through a temporary name and a rename; a failed write (disk full, quota, permission)
/// throws IoError naming the file and leaves nothing behind.
void writeVdbFrame(const std::string& path, const VdbFrame& frame);

/// What `mmsim info` shows of a .vdb file: per grid name, class, value type, voxel size, active
/// voxel count, value range, and the file's metadata.
struct VdbGridInfo {
    std::string name, gridClass, valueType;
    double voxelSize = 0.0;
    long long activeVoxels = 0;
    double minValue = 0.0, maxValue = 0.0;  // of the value, or of its length for vectors
    double sum = 0.0;                       // of the active values (density: mass / voxel volume)
};
struct VdbFileInfo {
    std::vector<VdbGridInfo> grids;
    std::vector<std::pair<std::string, std::string>> metadata;
};
VdbFileInfo readVdbInfo(const std::string& path);

}  // namespace mmsim
