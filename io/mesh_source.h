#pragma once
// Sources from triangle meshes: a Wavefront OBJ file read into a triangle list, turned into a
// signed distance field by OpenVDB's mesh-to-level-set, and the scene's lattice filled where
// the distance is negative (inside). OpenVDB stays behind this header, in mesh_source.cpp.
#include <array>
#include <string>
#include <vector>

#include "io/scene.h"
#include "kernels/vec3.h"

namespace mmsim {

struct TriangleMesh {
    std::vector<std::array<float, 3>> vertices;
    std::vector<std::array<unsigned, 3>> triangles;  // polygons split into fans
    long openEdges = 0;  // edges used by one face only: 0 for a closed (watertight) mesh
};

/// Reads vertices ("v x y z") and faces ("f a b c ...", with v/vt/vn forms and negative,
/// relative indices) of an OBJ file; other statements are skipped. A missing or unreadable file
/// is MissingInput; anything that is not an OBJ mesh (binary data, a malformed or out-of-range
/// statement, no faces) is InvalidScene naming the file and line.
TriangleMesh readObjMesh(const std::string& path);

/// Lattice points {(i + 1/2) dx} inside the mesh of a "mesh" shape, placed at
/// scale * x_mesh + translate. Throws as readObjMesh does, and InvalidScene for a lattice
/// beyond the particle limit.
std::vector<Vec3> sampleMesh(const ShapeConfig& shape, double dx);

}  // namespace mmsim
