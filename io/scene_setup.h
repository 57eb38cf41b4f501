#pragma once
// Turns a parsed scene into the solver's SimulationSetup: sources filled with particles on the
// scene's lattice, boundaries sampled as layers of boundary particles, masses and boundary
// volumes calibrated so that a particle at rest inside a full lattice has exactly its rest
// density, the speed of sound resolved, the domain sized.
#include "io/scene.h"
#include "solver/simulation.h"

namespace mmsim {

SimulationSetup buildSetup(const Scene& scene, Backend backend);

/// sum_j W(|x_j|) over a cubic lattice of spacing dx, origin included: the number density a
/// full lattice has under this kernel (1 / dx^3 up to the kernel's lattice error).
double latticeKernelSum(double spacing, double supportRadius);

/// Points of the lattice {origin + (i + 1/2) dx} inside a shape.
std::vector<Vec3> sampleShape(const ShapeConfig& shape, double spacing);

/// Boundary particles of one boundary: `layers` lattice layers around a container box (sides in
/// openSides left open) or filling a solid shape.
std::vector<Vec3> sampleBoundary(const BoundaryConfig& boundary, double spacing);

}  // namespace mmsim
