#pragma once
// Structure-of-arrays particle store. Each field is an array of 4-byte words (float or uint32,
// 1 or more components per particle), allocated only when a module asks for it, in the memory
// of the run's backend. Capacity is kept apart from size so that emitters can add particles
// without reallocating every step. Reordering (the neighbour sort) gathers every field at once,
// so a module's own fields follow the particles without the module knowing.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "kernels/mixture.h"
#include "kernels/vec3.h"
#include "solver/device_buffer.h"

namespace mmsim {

struct SimulationSetup;

enum class FieldType { Float32, UInt32 };

/// Whether a field goes into the particle frames (HDF5): always, when output.particle_fields
/// names it, or never.
enum class FieldExport { Never, OnRequest, Always };

struct FieldSpec {
    std::string name;
    FieldType type;
    int components;           // 4-byte words per particle (see perMaterial)
    std::string units;        // SI, as written into caches ("m", "m/s", "kg/m^3", "1")
    std::string description;  // one line, written into caches: what the field is now
    FieldExport exported = FieldExport::Never;
    /// Rebuilt within every step from the state: not reordered by the sort, not checkpointed.
    bool scratch = false;
    /// The source key (particle fields) or boundary key (boundary fields) that gives each
    /// particle its initial value; empty: initialValue.
    std::string initialKey{};
    float initialValue = 0.0f;
    /// One component per material of the scene (concentrations), whatever `components` says.
    bool perMaterial = false;
    /// Whether a scene with the module on allocates the field (default: yes); a module whose
    /// field serves one of its options (the hourglass stiffness's rest state) leaves it out
    /// of the scenes without that option.
    std::function<bool(const SimulationSetup&)> needed{};
};

/// Names of the fields every scene has.
namespace field {
inline const char* const position = "position";
inline const char* const velocity = "velocity";
inline const char* const acceleration = "acceleration";
inline const char* const density = "density";
inline const char* const pressure = "pressure";
inline const char* const mass = "mass";
inline const char* const id = "id";
inline const char* const material = "material";
// Fields that couple modules: written by one, read by another (by name, where the scene has it).
inline const char* const solidVelocityGradient = "solid_velocity_gradient";  // Mat3, solid_stress -> wcsph
inline const char* const phase = "phase";  // solid fraction eta, phase_change -> solid_stress, wcsph
// M per particle, concentration -> wcsph, heat, phase_change and the step's compression check (23)
inline const char* const concentration = "concentration";
}  // namespace field

/// Names of the boundary particles' fields the walls' kernels read (kernels/walls.h BoundaryView).
namespace boundary_field {
inline const char* const volume = "volume";
inline const char* const viscosity = "viscosity";
inline const char* const friction = "friction";
inline const char* const pressure = "pressure";
inline const char* const densityRatio = "density_ratio";
}  // namespace boundary_field

/// The core fields; modules add theirs.
std::vector<FieldSpec> coreFieldSpecs();
/// The core fields of boundary particles: position and volume.
std::vector<FieldSpec> coreBoundaryFieldSpecs();

class ParticleStore {
public:
    explicit ParticleStore(Backend backend) : backend_(backend) {}

    Backend backend() const { return backend_; }
    int size() const { return size_; }
    int capacity() const { return capacity_; }

    /// Adds a field (idempotent for an identical spec).
    void addField(const FieldSpec& spec);
    bool has(const std::string& name) const { return fields_.count(name) != 0; }
    /// The fields that make the state (not scratch), in name order: what a checkpoint holds.
    std::vector<std::string> stateFieldNames() const {
        std::vector<std::string> names;
        for (const auto& f : fields_)
            if (!f.second.spec.scratch) names.push_back(f.first);
        return names;
    }
    const FieldSpec& spec(const std::string& name) const;

    /// Sets the particle count, growing capacity (1.5x) if needed; existing values are kept.
    void resize(int count);

    /// Typed view of a field. T must be as wide as the field's components (float, Vec3, ...).
    template <class T>
    T* get(const std::string& name) {
        checkWidth(name, sizeof(T));
        return reinterpret_cast<T*>(fields_.at(name).data.data());
    }
    template <class T>
    const T* get(const std::string& name) const {
        checkWidth(name, sizeof(T));
        return reinterpret_cast<const T*>(fields_.at(name).data.data());
    }

    /// A field of any number of float components as a flat array (components per particle
    /// consecutive): per-material fields, whose width the scene sets.
    float* getFloats(const std::string& name) {
        if (spec(name).type != FieldType::Float32) checkWidth(name, 0);
        return reinterpret_cast<float*>(fields_.at(name).data.data());
    }

    /// The field if this scene has it, else null: how a kernel reads another module's coupling field.
    template <class T>
    T* find(const std::string& name) {
        return has(name) ? get<T>(name) : nullptr;
    }

    /// field[i] = field[permutation[i]] for every state field, i < size().
    void permute(const uint32_t* permutation);

    /// Whole-field transfers of the first size() particles, as raw words.
    void uploadWords(const std::string& name, const std::vector<uint32_t>& words);
    std::vector<uint32_t> downloadWords(const std::string& name) const;
    std::vector<float> downloadFloats(const std::string& name) const;
    void uploadFloats(const std::string& name, const std::vector<float>& values);

private:
    struct Field {
        FieldSpec spec;
        DeviceArray<uint32_t> data;
        DeviceArray<uint32_t> spare;  // the permute's gather target, then swapped with data (state fields)
    };
    void checkWidth(const std::string& name, std::size_t bytes) const;

    Backend backend_;
    int size_ = 0;
    int capacity_ = 0;
    std::map<std::string, Field> fields_;
};

/// The concentrations for kernels that mix material constants (23); empty (every particle
/// pure) where the scene carries none.
inline MixtureView mixtureIn(ParticleStore& p) {
    if (!p.has(field::concentration)) return {};
    return {p.getFloats(field::concentration), p.spec(field::concentration).components};
}

}  // namespace mmsim
