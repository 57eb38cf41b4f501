#pragma once
// The constants the solver's kernels read, derived from a scene's resolved material values:
// each material's equation of state and viscosities (WcsphMaterial) and its stress model
// (SolidMaterial), through the named functions of kernels/wcsph.h and kernels/elastoplastic.h,
// and the initial densities of sources that start at their hydrostatic pressure.
#include "solver/simulation.h"

namespace mmsim {

/// Fills s.materials, s.solids and s.maxSignalSpeed from s.materialKinds and s.materialValues;
/// the particles and boundaries must be in place (the default c0 follows the scene's height
/// and its fastest initial velocity).
void deriveMaterialConstants(SimulationSetup& s, float deltaSph);

/// Sources with initial_pressure "hydrostatic" start at p = rho0 |g| depth below the source's
/// top (half a spacing above its highest particles), with the density the Tait equation gives
/// for it: no acoustic transient from a column released at p = 0.
void startHydrostatic(SimulationSetup& s);

}  // namespace mmsim
