#include "io/hdf5_support.h"

#include <vector>

#include "io/atomic_file.h"

namespace mmsim {

std::vector<std::string> linkNames(hid_t group) {
    H5G_info_t info;
    H5Gget_info(group, &info);
    std::vector<std::string> names;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char name[256];
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
        names.push_back(name);
    }
    return names;
}

void writeHdf5Atomically(const std::string& path, const std::string& what, const std::function<void(hid_t)>& fill) {
    H5E_auto2_t oldFunc;
    void* oldData;
    H5Eget_auto2(H5E_DEFAULT, &oldFunc, &oldData);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our messages, not HDF5's stack dumps
    std::vector<char> image;
    try {
        H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
        H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0);
        const H5Id fcpl = untimedCreateProps(H5P_FILE_CREATE);  // the root group's times
        H5Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, fapl), H5Fclose);
        check(file.valid(), path, "create the file");
        fill(file);
        check(H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0, path, "flush the file");
        const ssize_t size = H5Fget_file_image(file, nullptr, 0);
        check(size > 0, path, "size the file image");
        image.resize(static_cast<std::size_t>(size));
        check(H5Fget_file_image(file, image.data(), image.size()) == size, path, "copy the file image");
        H5Eset_auto2(H5E_DEFAULT, oldFunc, oldData);
    } catch (...) {
        H5Eset_auto2(H5E_DEFAULT, oldFunc, oldData);
        throw;
    }
    writeFileAtomically(path, what, [&](std::ostream& os) { os.write(image.data(), std::streamsize(image.size())); });
}

}  // namespace mmsim
