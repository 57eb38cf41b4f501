#include "solver/particle_store.h"

#include <algorithm>

#include "solver/errors.h"
#include "solver/launch.h"

namespace mmsim {

std::vector<FieldSpec> coreFieldSpecs() {
    const FieldExport always = FieldExport::Always;
    return {
        {field::position, FieldType::Float32, 3, "m", "particle centre", always},
        {field::velocity, FieldType::Float32, 3, "m/s", "velocity", always},
        {field::acceleration, FieldType::Float32, 3, "m/s^2", "total acceleration of the last force evaluation",
         FieldExport::OnRequest},
        {field::density, FieldType::Float32, 1, "kg/m^3",
         "density integrated from the continuity equation (with delta-SPH diffusion in liquids)", always},
        {field::pressure, FieldType::Float32, 1, "Pa",
         "pressure of the material's equation of state (Tait; in solids the volumetric stress -tr(sigma)/3)", always},
        {field::mass, FieldType::Float32, 1, "kg", "particle mass", always},
        {field::id, FieldType::UInt32, 1, "1", "stable particle identifier, unique within the run", always},
        {field::material, FieldType::UInt32, 1, "1", "index into the material names of the file", always},
    };
}

std::vector<FieldSpec> coreBoundaryFieldSpecs() {
    return {{field::position, FieldType::Float32, 3, "m", "boundary particle centre", FieldExport::Always},
            {boundary_field::volume, FieldType::Float32, 1, "m^3", "boundary particle volume", FieldExport::Always}};
}

void ParticleStore::addField(const FieldSpec& spec) {
    auto it = fields_.find(spec.name);
    if (it != fields_.end()) {
        if (it->second.spec.components != spec.components || it->second.spec.type != spec.type)
            throw Error(ErrorKind::SolverFailure, "field '" + spec.name + "' declared twice with different layouts");
        return;
    }
    Field f{spec, DeviceArray<uint32_t>(backend_, std::size_t(capacity_) * spec.components), DeviceArray<uint32_t>(backend_, 0)};
    fields_.emplace(spec.name, std::move(f));
}

const FieldSpec& ParticleStore::spec(const std::string& name) const {
    auto it = fields_.find(name);
    if (it == fields_.end()) throw Error(ErrorKind::SolverFailure, "no particle field '" + name + "'");
    return it->second.spec;
}

void ParticleStore::checkWidth(const std::string& name, std::size_t bytes) const {
    const FieldSpec& s = spec(name);
    if (bytes != std::size_t(s.components) * 4)
        throw Error(ErrorKind::SolverFailure, "field '" + name + "' viewed with the wrong element width");
}

void ParticleStore::resize(int count) {
    if (count > capacity_) {
        const int newCapacity = std::max(count, capacity_ + capacity_ / 2);
        for (auto& kv : fields_) {
            const std::size_t c = std::size_t(kv.second.spec.components);
            DeviceArray<uint32_t> grown(backend_, std::size_t(newCapacity) * c);
            copyDeviceToDevice(backend_, grown.data(), kv.second.data.data(), std::size_t(size_) * c * 4);
            kv.second.data = std::move(grown);
            kv.second.spare.resize(0);  // the next permute allocates it at the new size
        }
        capacity_ = newCapacity;
    }
    size_ = count;
}

namespace {
/// The fields one permute launch gathers; a scene with more takes further launches.
constexpr int kGatherFields = 16;
struct GatherFields {
    const uint32_t* in[kGatherFields];
    uint32_t* out[kGatherFields];
    int components[kGatherFields];
    int count;
};
}  // namespace

void ParticleStore::permute(const uint32_t* permutation) {
    const int n = size_;
    std::vector<Field*> state;
    for (auto& kv : fields_)
        if (!kv.second.spec.scratch) state.push_back(&kv.second);
    for (std::size_t first = 0; first < state.size(); first += kGatherFields) {
        GatherFields g{};
        g.count = int(std::min<std::size_t>(kGatherFields, state.size() - first));
        for (int k = 0; k < g.count; ++k) {
            Field& f = *state[first + std::size_t(k)];
            if (f.spare.size() < f.data.size()) f.spare.resize(f.data.size());
            g.in[k] = f.data.data();
            g.out[k] = f.spare.data();
            g.components[k] = f.spec.components;
        }
        // One launch for all fields: a launch per field cost more than its gather at 1e5 particles.
        parallelFor(backend_, "permute", n, MM_DEVICE_LAMBDA(int i) {
            const std::size_t from = permutation[i];
            for (int k = 0; k < g.count; ++k) {
                const int c = g.components[k];
                for (int w = 0; w < c; ++w) g.out[k][std::size_t(i) * c + w] = g.in[k][from * c + w];
            }
        });
    }
    for (Field* f : state) f->data.swap(f->spare);
}

void ParticleStore::uploadWords(const std::string& name, const std::vector<uint32_t>& words) {
    const FieldSpec& s = spec(name);
    if (words.size() != std::size_t(size_) * s.components)
        throw Error(ErrorKind::SolverFailure, "upload of '" + name + "' with the wrong length");
    copyHostToDevice(backend_, fields_.at(name).data.data(), words.data(), words.size() * 4);
}

std::vector<uint32_t> ParticleStore::downloadWords(const std::string& name) const {
    const FieldSpec& s = spec(name);
    std::vector<uint32_t> words(std::size_t(size_) * s.components);
    copyDeviceToHost(backend_, words.data(), fields_.at(name).data.data(), words.size() * 4);
    return words;
}

std::vector<float> ParticleStore::downloadFloats(const std::string& name) const {
    const FieldSpec& s = spec(name);
    std::vector<float> values(std::size_t(size_) * s.components);
    copyDeviceToHost(backend_, values.data(), fields_.at(name).data.data(), values.size() * 4);
    return values;
}

void ParticleStore::uploadFloats(const std::string& name, const std::vector<float>& values) {
    const FieldSpec& s = spec(name);
    if (values.size() != std::size_t(size_) * s.components)
        throw Error(ErrorKind::SolverFailure, "upload of '" + name + "' with the wrong length");
    copyHostToDevice(backend_, fields_.at(name).data.data(), values.data(), values.size() * 4);
}

}  // namespace mmsim
