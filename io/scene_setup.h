#pragma once
// Turns a parsed scene into the solver's SimulationSetup: sources filled with particles on the
// scene's lattice (each particle one lattice cell: mass rho0 dx^3), boundaries sampled as
// layers of boundary particles, the speed of sound resolved, the domain sized.
#include "io/scene.h"
#include "solver/simulation.h"

namespace mmsim {

SimulationSetup buildSetup(const Scene& scene, Backend backend);

/// The centre a shape rotates about.
Vec3d shapeCentre(const ShapeConfig& shape);

/// Points of the lattice {origin + (i + 1/2) dx} inside a shape. A mesh file's errors are
/// prefixed with "<key>.file: " when a key (the shape's scene path) is given.
std::vector<Vec3> sampleShape(const ShapeConfig& shape, double spacing, const std::string& key = "");

/// Boundary particles of one boundary: `layers` lattice layers around a container box (sides in
/// openSides left open; parseScene allows only boxes as containers) or filling a solid shape.
std::vector<Vec3> sampleBoundary(const BoundaryConfig& boundary, double spacing, const std::string& key = "");

}  // namespace mmsim
