#pragma once
// Small HDF5 helpers shared by the particle frames and the checkpoints: an owning identifier,
// attributes, and writing a whole file atomically.
#include <hdf5.h>

#include <functional>
#include <string>
#include <vector>

#include "solver/errors.h"

namespace mmsim {

/// Owns an HDF5 identifier and closes it with the matching call.
class H5Id {
public:
    H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    H5Id(const H5Id&) = delete;
    H5Id(H5Id&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
    H5Id& operator=(const H5Id&) = delete;
    ~H5Id() {
        if (id_ >= 0) close_(id_);
    }
    operator hid_t() const { return id_; }
    bool valid() const { return id_ >= 0; }

private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

inline void check(bool ok, const std::string& path, const std::string& what) {
    if (!ok) throw Error(ErrorKind::IoError, path + ": HDF5 could not " + what);
}

inline void writeStringAttribute(hid_t target, const char* name, const std::string& value, const std::string& path) {
    H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, value.empty() ? 1 : value.size());
    H5Tset_strpad(type, H5T_STR_NULLTERM);
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id attr(H5Acreate2(target, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(attr.valid(), path, std::string("create attribute ") + name);
    check(H5Awrite(attr, type, value.empty() ? "" : value.c_str()) >= 0, path, std::string("write attribute ") + name);
}

template <class T>
void writeScalarAttribute(hid_t target, const char* name, hid_t type, T value, const std::string& path) {
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id attr(H5Acreate2(target, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    check(attr.valid(), path, std::string("create attribute ") + name);
    check(H5Awrite(attr, type, &value) >= 0, path, std::string("write attribute ") + name);
}

inline std::string readStringAttribute(hid_t target, const char* name) {
    if (H5Aexists(target, name) <= 0) return "";
    H5Id attr(H5Aopen(target, name, H5P_DEFAULT), H5Aclose);
    H5Id type(H5Aget_type(attr), H5Tclose);
    std::string s(H5Tget_size(type), '\0');
    H5Id memType(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memType, s.size());
    H5Aread(attr, memType, s.data());
    while (!s.empty() && s.back() == '\0') s.pop_back();
    return s;
}

/// Builds the file in memory (HDF5's core driver, no backing store) with `fill`, then writes the
/// bytes through writeFileAtomically (io/atomic_file.h): HDF5 left to write a file itself on a
/// full disk fails its close and crashes at exit closing it again. HDF5's own error printing is
/// off meanwhile; failures come back as IoError naming `path`.
void writeHdf5Atomically(const std::string& path, const std::string& what, const std::function<void(hid_t)>& fill);

/// Creation properties for a dataset or group (H5P_DATASET_CREATE, H5P_GROUP_CREATE) without
/// HDF5's default modification times, so that the same data gives the same bytes: a resumed
/// run's frames compare byte for byte with an uninterrupted run's, and farm caches deduplicate.
inline H5Id untimedCreateProps(hid_t propertyClass) {
    H5Id props(H5Pcreate(propertyClass), H5Pclose);
    H5Pset_obj_track_times(props, 0);
    return props;
}

/// The names of the links directly under a file or group, in name order.
std::vector<std::string> linkNames(hid_t group);

/// Reads a scalar attribute; false if it is missing.
template <class T>
bool readScalarAttribute(hid_t target, const char* name, hid_t type, T& value) {
    if (H5Aexists(target, name) <= 0) return false;
    H5Id attr(H5Aopen(target, name, H5P_DEFAULT), H5Aclose);
    return H5Aread(attr, type, &value) >= 0;
}

}  // namespace mmsim
