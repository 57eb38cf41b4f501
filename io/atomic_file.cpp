#include "io/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "solver/errors.h"

namespace mmsim {

std::string temporaryPathFor(const std::string& path) {
    const std::filesystem::path p(path);
    return (p.parent_path() / ("." + p.filename().string() + ".tmp")).string();
}

void writeFileAtomically(const std::string& path, const std::string& what, const std::function<void(std::ostream&)>& fill) {
    namespace fs = std::filesystem;
    const std::string tmp = temporaryPathFor(path);
    std::string why;
    {
        std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
        if (!os) why = std::strerror(errno);
        if (why.empty()) {
            try {
                fill(os);
                os.flush();
            } catch (const std::exception& e) {
                why = e.what();
            }
            os.close();
            if (why.empty() && os.fail()) why = errno ? std::strerror(errno) : "write failed";
        }
    }
    std::error_code ec;
    if (!why.empty()) {
        fs::remove(tmp, ec);
        throw Error(ErrorKind::IoError, path + ": cannot write " + what + ": " + why);
    }
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(ErrorKind::IoError, path + ": cannot move " + what + " into place from its temporary file: " + ec.message());
    }
}

}  // namespace mmsim
