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
    Field f{spec, DeviceArray<uint32_t>(backend_, std::size_t(capacity_) * spec.components)};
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
        }
        capacity_ = newCapacity;
    }
    size_ = count;
}

void ParticleStore::permute(const uint32_t* permutation) {
    const int n = size_;
    for (auto& kv : fields_) {
        if (kv.second.spec.scratch) continue;
        const int c = kv.second.spec.components;
        const std::size_t words = std::size_t(capacity_) * std::size_t(c);
        if (scratch_.size() < words) scratch_.resize(words);
        const uint32_t* in = kv.second.data.data();
        uint32_t* out = scratch_.data();
        parallelFor(backend_, "permute", n * c, MM_DEVICE_LAMBDA(int w) {
            const int i = w / c, k = w - i * c;
            out[w] = in[std::size_t(permutation[i]) * c + k];
        });
        // The field takes the gathered buffer; its old one becomes the next gather target (buffers
        // may then be larger than a field needs, never smaller).
        DeviceArray<uint32_t> gathered(std::move(scratch_));
        scratch_ = std::move(kv.second.data);
        kv.second.data = std::move(gathered);
    }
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
