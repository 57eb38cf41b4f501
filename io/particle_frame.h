#pragma once
// One frame of particle data on the host, as it goes into a cache file.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "solver/particle_store.h"

namespace mmsim {

struct FrameField {
    FieldSpec spec;
    std::vector<uint32_t> words;  // count x components 4-byte words (float or uint32 bits)
};

struct ParticleFrame {
    std::string sceneName;
    int frame = 0;
    double time = 0.0;
    int count = 0;
    std::vector<FrameField> fields;
    std::vector<std::string> materialNames;
    std::string sceneJson;  // the resolved scene, stored so a cache explains itself
    // Scalar attributes of the frame beyond the above, in SI units named by the key
    // ("energy_kinetic": J): written and read back as double attributes.
    std::vector<std::pair<std::string, double>> scalars;
};

/// Copies the named fields of a store to the host.
ParticleFrame captureFrame(const ParticleStore& store, const std::vector<std::string>& fieldNames);

/// Writes OUT/<name>.NNNN.h5 through a temporary name and a rename, so a reader never sees a
/// partial frame. A failure throws IoError naming the file and leaves no partial file behind.
void writeParticleFrameHdf5(const std::string& path, const ParticleFrame& frame);

/// Reads a frame back (tests, `mmsim info`); without data, only the attributes and each
/// field's spec (the XDMF index).
ParticleFrame readParticleFrameHdf5(const std::string& path, bool withData = true);

/// "<dir>/<name>.0042.h5"
std::string framePath(const std::string& dir, const std::string& name, int frame, const std::string& extension);

/// The frame number of a file name "<name>.<four or more digits><extension>" (what framePath
/// makes, checkpoints included: extension ".ckpt.h5"), or -1 for any other name.
int frameNumberOf(const std::string& fileName, const std::string& name, const std::string& extension);

}  // namespace mmsim
