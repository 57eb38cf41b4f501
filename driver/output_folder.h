#pragma once
// The output folder of a run: its lock, its leftovers, and whose caches it holds.
#include <string>

namespace mmsim {

/// Holds OUT/.mmsim.lock (flock) for the run: a second run into the same folder is refused
/// (exit 73) while the first lives; the kernel drops the lock when a process dies, even by
/// kill -9.
class OutputLock {
public:
    explicit OutputLock(const std::string& dir);
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;
    ~OutputLock();

private:
    int fd_ = -1;
};

/// Removes temporaries (".name.tmp") a killed run left; call with the lock held.
void removeStaleTemporaries(const std::string& dir);

/// Refuses (exit 73) a folder that holds caches of scene `name` with another scene hash (from
/// its run.json, else from one of its particle frames), unless `force`.
void checkOwnership(const std::string& dir, const std::string& name, const std::string& hash, bool force);

}  // namespace mmsim
