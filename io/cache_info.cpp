#include "io/cache_info.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>

#include "io/particle_frame.h"
#include "io/vdb_cache.h"
#include "solver/errors.h"

namespace mmsim {

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

json describeParticleFrame(const std::string& path) {
    const ParticleFrame f = readParticleFrameHdf5(path);
    json j{{"file", path}, {"kind", "particles"}, {"scene", f.sceneName}, {"frame", f.frame},
           {"time", f.time}, {"particles", f.count}, {"materials", f.materialNames}};
    for (const auto& [name, value] : f.scalars) j["scalars"][name] = value;
    j["fields"] = json::array();
    for (const FrameField& field : f.fields) {
        const int c = field.spec.components;
        std::vector<double> lo(std::size_t(c), 0.0), hi(std::size_t(c), 0.0);
        for (std::size_t i = 0; i < field.words.size(); ++i) {
            double v;
            if (field.spec.type == FieldType::Float32) {
                float x;
                std::memcpy(&x, &field.words[i], sizeof x);
                v = x;
            } else {
                v = field.words[i];
            }
            const std::size_t k = i % std::size_t(c);
            lo[k] = i < std::size_t(c) ? v : std::min(lo[k], v);
            hi[k] = i < std::size_t(c) ? v : std::max(hi[k], v);
        }
        j["fields"].push_back({{"name", field.spec.name}, {"units", field.spec.units}, {"components", c},
                               {"min", lo}, {"max", hi}});
    }
    return j;
}

json describeGridFrame(const std::string& path) {
    const VdbFileInfo info = readVdbInfo(path);
    json j{{"file", path}, {"kind", "grids"}};
    for (const auto& m : info.metadata) j["metadata"][m.first] = m.second;
    j["grids"] = json::array();
    for (const VdbGridInfo& g : info.grids)
        j["grids"].push_back({{"name", g.name}, {"class", g.gridClass}, {"type", g.valueType},
                              {"voxel_size", g.voxelSize}, {"active_voxels", g.activeVoxels},
                              {"min", g.minValue}, {"max", g.maxValue},
                              {"integral", g.sum * g.voxelSize * g.voxelSize * g.voxelSize}});
    return j;
}

json describeFolder(const std::string& dir) {
    const std::regex pattern(R"((.+)\.(\d{4,})\.(h5|vdb))");
    std::map<std::pair<std::string, int>, json> frames;
    for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (!std::regex_match(file, m, pattern)) continue;
        json& entry = frames[{m[1].str(), std::stoi(m[2].str())}];
        entry["scene"] = m[1].str();
        entry["frame"] = std::stoi(m[2].str());
        entry[m[3].str()] = file;
        entry[m[3].str() + "_bytes"] = (long long)e.file_size();
    }
    json j{{"folder", dir}, {"kind", "folder"}, {"frames", json::array()}};
    for (auto& [key, entry] : frames) {
        if (entry.contains("h5")) {
            const ParticleFrame f = readParticleFrameHdf5((fs::path(dir) / entry["h5"].get<std::string>()).string(), false);
            entry["time"] = f.time;
            entry["particles"] = f.count;
        }
        j["frames"].push_back(entry);
    }
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".xmf") j["xdmf"].push_back(e.path().filename().string());
    if (!frames.empty()) {
        const json& last = frames.rbegin()->second;
        if (last.contains("h5")) j["last_particles"] = describeParticleFrame((fs::path(dir) / last["h5"].get<std::string>()).string());
        if (last.contains("vdb")) j["last_grids"] = describeGridFrame((fs::path(dir) / last["vdb"].get<std::string>()).string());
    }
    return j;
}

std::string numbers(const json& values) {
    std::ostringstream os;
    os.precision(4);
    if (values.size() == 1) {
        os << values[0].get<double>();
        return os.str();
    }
    os << "(";
    for (std::size_t i = 0; i < values.size(); ++i) os << (i ? ", " : "") << values[i].get<double>();
    os << ")";
    return os.str();
}

void formatParticles(std::ostringstream& os, const json& j) {
    os << j["file"].get<std::string>() << ": scene '" << j["scene"].get<std::string>() << "', frame "
       << j["frame"].get<int>() << ", t = " << j["time"].get<double>() << " s, " << j["particles"].get<int>()
       << " particles\n";
    if (j.contains("scalars")) {
        os << " ";
        for (auto& [name, value] : j["scalars"].items()) os << " " << name << " = " << value.get<double>();
        os << "\n";
    }
    for (const json& f : j["fields"])
        os << "  " << f["name"].get<std::string>() << " [" << f["units"].get<std::string>() << "]  "
           << numbers(f["min"]) << " .. " << numbers(f["max"]) << "\n";
}

void formatGrids(std::ostringstream& os, const json& j) {
    os << j["file"].get<std::string>() << ":";
    if (j.contains("metadata"))
        for (auto& [k, v] : j["metadata"].items()) os << " " << k << "=" << v.get<std::string>();
    os << "\n";
    for (const json& g : j["grids"])
        os << "  " << g["name"].get<std::string>() << " (" << g["type"].get<std::string>() << ", "
           << g["class"].get<std::string>() << ")  voxel " << g["voxel_size"].get<double>() << " m, "
           << g["active_voxels"].get<long long>() << " active voxels, " << g["min"].get<double>() << " .. "
           << g["max"].get<double>() << ", integral " << g["integral"].get<double>() << "\n";
}

}  // namespace

json describeCache(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return describeFolder(path);
    if (!fs::exists(path, ec)) throw Error(ErrorKind::MissingInput, path + ": no such file or folder");
    const std::string ext = fs::path(path).extension().string();
    if (ext == ".h5") return describeParticleFrame(path);
    if (ext == ".vdb") return describeGridFrame(path);
    throw Error(ErrorKind::Usage, path + ": not a cache (expected a .h5 or .vdb frame or a folder of them)");
}

std::string formatCacheInfo(const json& j) {
    std::ostringstream os;
    const std::string kind = j["kind"];
    if (kind == "particles") formatParticles(os, j);
    if (kind == "grids") formatGrids(os, j);
    if (kind == "folder") {
        os << j["folder"].get<std::string>() << ": " << j["frames"].size() << " frames";
        if (j.contains("xdmf")) os << ", index " << j["xdmf"][0].get<std::string>();
        os << "\n";
        for (const json& f : j["frames"]) {
            os << "  frame " << f["frame"].get<int>();
            if (f.contains("time")) os << "  t = " << f["time"].get<double>() << " s  " << f["particles"].get<int>() << " particles";
            if (f.contains("h5")) os << "  " << f["h5"].get<std::string>() << " (" << f["h5_bytes"].get<long long>() << " B)";
            if (f.contains("vdb")) os << "  " << f["vdb"].get<std::string>() << " (" << f["vdb_bytes"].get<long long>() << " B)";
            os << "\n";
        }
        if (j.contains("last_particles")) formatParticles(os, j["last_particles"]);
        if (j.contains("last_grids")) formatGrids(os, j["last_grids"]);
    }
    return os.str();
}

}  // namespace mmsim
