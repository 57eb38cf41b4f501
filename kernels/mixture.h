#pragma once
// Mixture properties (paper eq. 23, model.md section 5): where a scene carries concentrations,
// a particle's density, viscosity, heat capacity, latent heat, conductivity and transition
// temperature are the averages A_i = sum_m c_m,i A_m of its materials' values, weighed by its
// volume fractions (kernels/cahn_hilliard.h); without concentrations each particle is its own
// material.
#include <cstdint>

#include "kernels/platform.h"

namespace mmsim {

/// The concentrations a kernel mixes its material constants with.
struct MixtureView {
    const float* concentration = nullptr;  // M per particle; null: every particle is pure
    int count = 0;                         // M, the scene's materials
};

/// A scene without concentrations, known when the kernel is compiled: a neighbour loop
/// instantiated with it leaves the mixing out, and with it the registers the mixing holds.
struct PureMaterials {
    static constexpr const float* concentration = nullptr;
    static constexpr int count = 0;
};

/// The view a kernel compiled for mixtures (Mixed) or for pure materials mixes with.
template <bool Mixed>
MM_INLINE auto mixtureOf(const MixtureView& mix) {
    if constexpr (Mixed) return mix;
    else return PureMaterials{};
}

/// sum_m c_m,i property(materials[m]), or property(materials[materialOfI]) without
/// concentrations; for a loop that has read particle i's material already.
template <class View, class Material, class Property>
MM_INLINE float mixedProperty(const View& mix, uint32_t materialOfI, const Material* materials, uint32_t i,
                              Property property) {
    if (!mix.concentration) return property(materials[materialOfI]);
    const float* c = mix.concentration + i * uint32_t(mix.count);
    float sum = 0.0f;
    for (int m = 0; m < mix.count; ++m) sum += c[m] * property(materials[m]);
    return sum;
}

/// The same, reading particle i's material from `material` (a read the mixture leaves unused).
template <class View, class Material, class Property>
MM_INLINE float mixedProperty(const View& mix, const uint32_t* material, const Material* materials, uint32_t i,
                              Property property) {
    return mixedProperty(mix, material[i], materials, i, property);
}

}  // namespace mmsim
