#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/hdf5_support.h"
#include "io/particle_frame.h"
#include "solver/errors.h"

namespace mmsim {

ParticleFrame captureFrame(const ParticleStore& store, const std::vector<std::string>& fieldNames) {
    ParticleFrame f;
    f.count = store.size();
    for (const std::string& name : fieldNames) f.fields.push_back({store.spec(name), store.downloadWords(name)});
    return f;
}

std::string framePath(const std::string& dir, const std::string& name, int frame, const std::string& extension) {
    char number[16];
    std::snprintf(number, sizeof number, "%04d", frame);
    return (std::filesystem::path(dir) / (name + "." + number + extension)).string();
}

int frameNumberOf(const std::string& fileName, const std::string& name, const std::string& extension) {
    const std::size_t first = name.size() + 1;
    if (fileName.size() < first + 4 + extension.size() || fileName.compare(0, name.size(), name) != 0 ||
        fileName[name.size()] != '.' ||
        fileName.compare(fileName.size() - extension.size(), extension.size(), extension) != 0)
        return -1;
    const std::string digits = fileName.substr(first, fileName.size() - extension.size() - first);
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(digits);
}

namespace {

void fillFrame(hid_t file, const std::string& finalPath, const ParticleFrame& f) {
    writeStringAttribute(file, "scene", f.sceneName, finalPath);
    writeScalarAttribute(file, "frame", H5T_NATIVE_INT, f.frame, finalPath);
    writeScalarAttribute(file, "time", H5T_NATIVE_DOUBLE, f.time, finalPath);
    writeScalarAttribute(file, "particle_count", H5T_NATIVE_INT, f.count, finalPath);
    for (const auto& [name, value] : f.scalars) writeScalarAttribute(file, name.c_str(), H5T_NATIVE_DOUBLE, value, finalPath);
    writeStringAttribute(file, "units", "SI: m, s, kg (time in s; every dataset has its own units attribute)", finalPath);
    writeStringAttribute(file, "creator", "mmsim", finalPath);
    writeStringAttribute(file, "description",
                         "one frame of simulated particles; each dataset has one row per particle, rows in the "
                         "same order in every dataset; 'id' is stable across frames",
                         finalPath);
    if (!f.sceneJson.empty()) writeStringAttribute(file, "scene_json", f.sceneJson, finalPath);

    for (const FrameField& field : f.fields) {
        const int c = field.spec.components;
        const hsize_t dims[2] = {hsize_t(f.count), hsize_t(c)};
        H5Id space(H5Screate_simple(c == 1 ? 1 : 2, dims, nullptr), H5Sclose);
        const hid_t fileType = field.spec.type == FieldType::Float32 ? H5T_IEEE_F32LE : H5T_STD_U32LE;
        const hid_t memType = field.spec.type == FieldType::Float32 ? H5T_NATIVE_FLOAT : H5T_NATIVE_UINT32;
        const H5Id dcpl = untimedCreateProps(H5P_DATASET_CREATE);
        if (f.count > 0) {
            // Chunked and deflated with HDF5's built-in filters only, so any h5dump reads it.
            const hsize_t chunk[2] = {hsize_t(std::min(f.count, 65536)), hsize_t(c)};
            H5Pset_chunk(dcpl, c == 1 ? 1 : 2, chunk);
            H5Pset_shuffle(dcpl);
            H5Pset_deflate(dcpl, 4);
        }
        H5Id ds(H5Dcreate2(file, field.spec.name.c_str(), fileType, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
        check(ds.valid(), finalPath, "create dataset " + field.spec.name);
        if (f.count > 0)
            check(H5Dwrite(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, field.words.data()) >= 0, finalPath,
                  "write dataset " + field.spec.name);
        writeStringAttribute(ds, "units", field.spec.units, finalPath);
        writeStringAttribute(ds, "description", field.spec.description, finalPath);
        if (field.spec.name == field::material || field.spec.perMaterial) {  // columns of a per-material field
            std::string names;
            for (std::size_t i = 0; i < f.materialNames.size(); ++i) names += (i ? "," : "") + f.materialNames[i];
            writeStringAttribute(ds, "material_names", names, finalPath);
        }
    }
}

}  // namespace

void writeParticleFrameHdf5(const std::string& path, const ParticleFrame& frame) {
    writeHdf5Atomically(path, "the particle frame", [&](hid_t file) { fillFrame(file, path, frame); });
}

ParticleFrame readParticleFrameHdf5(const std::string& path, bool withData) {
    H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid()) throw Error(ErrorKind::MissingInput, path + ": cannot open as HDF5");
    ParticleFrame f;
    f.sceneName = readStringAttribute(file, "scene");
    f.sceneJson = readStringAttribute(file, "scene_json");
    {
        H5Id a(H5Aopen(file, "frame", H5P_DEFAULT), H5Aclose);
        H5Aread(a, H5T_NATIVE_INT, &f.frame);
        H5Id t(H5Aopen(file, "time", H5P_DEFAULT), H5Aclose);
        H5Aread(t, H5T_NATIVE_DOUBLE, &f.time);
        H5Id c(H5Aopen(file, "particle_count", H5P_DEFAULT), H5Aclose);
        H5Aread(c, H5T_NATIVE_INT, &f.count);
    }
    // Every other floating-point attribute of the file is one of the frame's scalars.
    H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                [](hid_t loc, const char* name, const H5A_info_t*, void* out) -> herr_t {
                    if (std::string(name) == "time") return 0;
                    H5Id a(H5Aopen(loc, name, H5P_DEFAULT), H5Aclose);
                    H5Id type(H5Aget_type(a), H5Tclose);
                    double value = 0.0;
                    if (H5Tget_class(type) == H5T_FLOAT && H5Aread(a, H5T_NATIVE_DOUBLE, &value) >= 0)
                        static_cast<ParticleFrame*>(out)->scalars.emplace_back(name, value);
                    return 0;
                },
                &f);
    for (const std::string& name : linkNames(file)) {
        H5Id ds(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
        H5Id space(H5Dget_space(ds), H5Sclose);
        hsize_t dims[2] = {0, 1};
        const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
        H5Id type(H5Dget_type(ds), H5Tclose);
        FrameField field;
        field.spec.name = name;
        field.spec.components = rank == 2 ? int(dims[1]) : 1;
        field.spec.type = H5Tget_class(type) == H5T_FLOAT ? FieldType::Float32 : FieldType::UInt32;
        field.spec.units = readStringAttribute(ds, "units");
        field.spec.description = readStringAttribute(ds, "description");
        if (withData) field.words.resize(std::size_t(dims[0]) * field.spec.components);
        if (!field.words.empty())
            H5Dread(ds, field.spec.type == FieldType::Float32 ? H5T_NATIVE_FLOAT : H5T_NATIVE_UINT32, H5S_ALL, H5S_ALL,
                    H5P_DEFAULT, field.words.data());
        if (field.spec.name == field::material || field.spec.perMaterial) {  // columns of a per-material field
            const std::string names = readStringAttribute(ds, "material_names");
            std::size_t start = 0;
            while (start <= names.size() && !names.empty()) {
                const std::size_t comma = names.find(',', start);
                f.materialNames.push_back(names.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
                if (comma == std::string::npos) break;
                start = comma + 1;
            }
        }
        f.fields.push_back(std::move(field));
    }
    return f;
}

}  // namespace mmsim
