#include "io/checkpoint.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/hdf5_support.h"
#include "io/particle_frame.h"
#include "solver/errors.h"

namespace mmsim {

namespace {
namespace fs = std::filesystem;

struct Fnv1a {
    uint64_t h = 1469598103934665603ull;
    void add(const void* data, std::size_t bytes) {
        const unsigned char* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
    }
    std::string hex() const {
        char s[17];
        std::snprintf(s, sizeof s, "%016llx", (unsigned long long)h);
        return s;
    }
};

/// Over everything a resume restores, in a fixed order.
std::string checksumOf(const Checkpoint& c) {
    Fnv1a f;
    const SimulationState& s = c.state;
    f.add(&c.frame, sizeof c.frame);
    f.add(&s.time, sizeof s.time);
    f.add(&s.stats.steps, sizeof s.stats.steps);
    f.add(&s.stats.dtMin, sizeof s.stats.dtMin);
    f.add(&s.stats.dtMax, sizeof s.stats.dtMax);
    f.add(&s.stats.dtSum, sizeof s.stats.dtSum);
    f.add(&s.stats.maxCompression, sizeof s.stats.maxCompression);
    f.add(&s.particleCount, sizeof s.particleCount);
    f.add(&s.boundaryCount, sizeof s.boundaryCount);
    if (s.stats.removed > 0) {  // so that a checkpoint from before removal still verifies
        f.add(&s.stats.removed, sizeof s.stats.removed);
        f.add(&s.stats.removedMass, sizeof s.stats.removedMass);
    }
    for (const auto* fields : {&s.particles, &s.boundary})
        for (const auto& [name, words] : *fields) {
            f.add(name.data(), name.size());
            f.add(words.data(), words.size() * sizeof(uint32_t));
        }
    return f.hex();
}

void writeGroup(hid_t file, const char* group, const std::map<std::string, std::vector<uint32_t>>& fields,
                const std::string& path) {
    const H5Id gcpl = untimedCreateProps(H5P_GROUP_CREATE), dcpl = untimedCreateProps(H5P_DATASET_CREATE);
    H5Id g(H5Gcreate2(file, group, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose);
    check(g.valid(), path, std::string("create group ") + group);
    for (const auto& [name, words] : fields) {
        const hsize_t n = words.size();
        H5Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
        H5Id ds(H5Dcreate2(g, name.c_str(), H5T_STD_U32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
        check(ds.valid(), path, "create dataset " + name);
        if (n > 0)
            check(H5Dwrite(ds, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, words.data()) >= 0, path,
                  "write dataset " + name);
    }
}

std::map<std::string, std::vector<uint32_t>> readGroup(hid_t file, const char* group, const std::string& path) {
    std::map<std::string, std::vector<uint32_t>> fields;
    H5Id g(H5Gopen2(file, group, H5P_DEFAULT), H5Gclose);
    if (!g.valid()) throw Error(ErrorKind::MissingInput, path + ": not a checkpoint (no /" + group + ")");
    for (const std::string& name : linkNames(g)) {
        H5Id ds(H5Dopen2(g, name.c_str(), H5P_DEFAULT), H5Dclose);
        H5Id space(H5Dget_space(ds), H5Sclose);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        std::vector<uint32_t> words(n);
        if (n > 0 && H5Dread(ds, H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, words.data()) < 0)
            throw Error(ErrorKind::MissingInput, path + ": unreadable dataset " + group + "/" + name);
        fields[name] = std::move(words);
    }
    return fields;
}

}  // namespace

std::string sceneHash(const std::string& resolvedSceneJson) {
    Fnv1a f;
    f.add(resolvedSceneJson.data(), resolvedSceneJson.size());
    return f.hex();
}

std::string checkpointPath(const std::string& outputDir, const std::string& sceneName, int frame) {
    return framePath((fs::path(outputDir) / "checkpoints").string(), sceneName, frame, ".ckpt.h5");
}

void writeCheckpoint(const std::string& path, const Checkpoint& c) {
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    writeHdf5Atomically(path, "the checkpoint", [&](hid_t file) {
        const SimulationState& s = c.state;
        writeScalarAttribute(file, "frame", H5T_NATIVE_INT, c.frame, path);
        writeScalarAttribute(file, "time", H5T_NATIVE_DOUBLE, s.time, path);
        writeScalarAttribute(file, "steps", H5T_NATIVE_LLONG, s.stats.steps, path);
        writeScalarAttribute(file, "dt_min", H5T_NATIVE_DOUBLE, s.stats.dtMin, path);
        writeScalarAttribute(file, "dt_max", H5T_NATIVE_DOUBLE, s.stats.dtMax, path);
        writeScalarAttribute(file, "dt_sum", H5T_NATIVE_DOUBLE, s.stats.dtSum, path);
        writeScalarAttribute(file, "max_compression", H5T_NATIVE_DOUBLE, s.stats.maxCompression, path);
        writeScalarAttribute(file, "particle_count", H5T_NATIVE_INT, s.particleCount, path);
        writeScalarAttribute(file, "particles_removed", H5T_NATIVE_LLONG, s.stats.removed, path);
        writeScalarAttribute(file, "mass_removed", H5T_NATIVE_DOUBLE, s.stats.removedMass, path);
        writeScalarAttribute(file, "boundary_count", H5T_NATIVE_INT, s.boundaryCount, path);
        writeStringAttribute(file, "scene_hash", c.sceneHash, path);
        writeStringAttribute(file, "version", c.version, path);
        writeStringAttribute(file, "checksum", checksumOf(c), path);
        writeStringAttribute(file, "description",
                             "mmsim solver state: every particle field as raw 32-bit words, in solver order", path);
        writeGroup(file, "particles", s.particles, path);
        writeGroup(file, "boundary", s.boundary, path);
    });
}

Checkpoint readCheckpoint(const std::string& path) {
    H5E_auto2_t oldFunc;
    void* oldData;
    H5Eget_auto2(H5E_DEFAULT, &oldFunc, &oldData);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    struct Restore {
        H5E_auto2_t f;
        void* d;
        ~Restore() { H5Eset_auto2(H5E_DEFAULT, f, d); }
    } restore{oldFunc, oldData};

    H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) throw Error(ErrorKind::MissingInput, path + ": cannot open as HDF5");
    Checkpoint c;
    SimulationState& s = c.state;
    const bool complete = readScalarAttribute(file, "frame", H5T_NATIVE_INT, c.frame) &&
                          readScalarAttribute(file, "time", H5T_NATIVE_DOUBLE, s.time) &&
                          readScalarAttribute(file, "steps", H5T_NATIVE_LLONG, s.stats.steps) &&
                          readScalarAttribute(file, "dt_min", H5T_NATIVE_DOUBLE, s.stats.dtMin) &&
                          readScalarAttribute(file, "dt_max", H5T_NATIVE_DOUBLE, s.stats.dtMax) &&
                          readScalarAttribute(file, "dt_sum", H5T_NATIVE_DOUBLE, s.stats.dtSum) &&
                          readScalarAttribute(file, "max_compression", H5T_NATIVE_DOUBLE, s.stats.maxCompression) &&
                          readScalarAttribute(file, "particle_count", H5T_NATIVE_INT, s.particleCount) &&
                          readScalarAttribute(file, "boundary_count", H5T_NATIVE_INT, s.boundaryCount);
    if (!complete) throw Error(ErrorKind::MissingInput, path + ": not a checkpoint (attributes missing)");
    // Absent from checkpoints written before particles could leave: none had.
    readScalarAttribute(file, "particles_removed", H5T_NATIVE_LLONG, s.stats.removed);
    readScalarAttribute(file, "mass_removed", H5T_NATIVE_DOUBLE, s.stats.removedMass);
    c.sceneHash = readStringAttribute(file, "scene_hash");
    c.version = readStringAttribute(file, "version");
    s.particles = readGroup(file, "particles", path);
    s.boundary = readGroup(file, "boundary", path);
    const std::string stored = readStringAttribute(file, "checksum");
    if (stored != checksumOf(c))
        throw Error(ErrorKind::MissingInput, path + ": checksum mismatch (stored " + stored + ", computed " +
                                                checksumOf(c) + "): the file is corrupt");
    return c;
}

std::vector<std::string> listCheckpoints(const std::string& outputDir, const std::string& sceneName) {
    std::vector<std::pair<int, std::string>> found;
    const fs::path dir = fs::path(outputDir) / "checkpoints";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return {};
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
        const int frame = frameNumberOf(e.path().filename().string(), sceneName, ".ckpt.h5");
        if (frame >= 0) found.emplace_back(frame, e.path().string());
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<std::string> paths;
    for (const auto& f : found) paths.push_back(f.second);
    return paths;
}

}  // namespace mmsim
