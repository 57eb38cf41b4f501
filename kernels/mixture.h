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

/// sum_m c_m,i property(materials[m]), or property(materials[material[i]]) without concentrations.
template <class Material, class Property>
MM_INLINE float mixedProperty(const MixtureView& mix, const uint32_t* material, const Material* materials, uint32_t i,
                              Property property) {
    if (!mix.concentration) return property(materials[material[i]]);
    const float* c = mix.concentration + i * uint32_t(mix.count);
    float sum = 0.0f;
    for (int m = 0; m < mix.count; ++m) sum += c[m] * property(materials[m]);
    return sum;
}

}  // namespace mmsim
