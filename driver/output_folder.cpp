#include "driver/output_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/checkpoint.h"
#include "io/particle_frame.h"
#include "solver/errors.h"

namespace mmsim {

OutputLock::OutputLock(const std::string& dir) {
    const std::string path = (std::filesystem::path(dir) / ".mmsim.lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error(ErrorKind::CannotCreateOutput, path + ": cannot create the lock file");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd_);
        throw Error(ErrorKind::CannotCreateOutput,
                    dir + ": another mmsim run is writing into this folder (" + path + " is locked)");
    }
}

OutputLock::~OutputLock() { ::close(fd_); }

void removeStaleTemporaries(const std::string& dir) {
    namespace fs = std::filesystem;
    for (const fs::path& d : {fs::path(dir), fs::path(dir) / "checkpoints"}) {
        std::error_code ec;
        if (!fs::is_directory(d, ec)) continue;
        for (const fs::directory_entry& e : fs::directory_iterator(d)) {
            const std::string f = e.path().filename().string();
            if (f.size() > 5 && f[0] == '.' && f.compare(f.size() - 4, 4, ".tmp") == 0) fs::remove(e.path(), ec);
        }
    }
}

namespace {
/// The scene hash of what the folder already holds: from its run summary, else from a
/// particle frame of this scene's name; empty for a fresh folder.
std::string existingSceneHash(const std::string& dir, const std::string& name) {
    namespace fs = std::filesystem;
    std::ifstream summary(fs::path(dir) / "run.json");
    if (summary) {
        const nlohmann::json j = nlohmann::json::parse(summary, nullptr, false);
        if (j.is_object() && j.contains("scene_hash") && j.value("scene", "") == name) return j["scene_hash"];
    }
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
        const std::string f = e.path().filename().string();
        if (frameNumberOf(f, name, ".h5") >= 0) {
            try {
                return sceneHash(readParticleFrameHdf5(e.path().string(), false).sceneJson);
            } catch (const Error&) {
            }
        }
    }
    return "";
}
}  // namespace

void checkOwnership(const std::string& dir, const std::string& name, const std::string& hash, bool force) {
    const std::string existing = existingSceneHash(dir, name);
    if (existing.empty() || existing == hash || force) return;
    throw Error(ErrorKind::CannotCreateOutput,
                dir + ": holds caches of scene '" + name + "' with other settings (scene hash " + existing +
                    ", this run " + hash + "); pass --force to overwrite them, or choose another folder");
}

}  // namespace mmsim
