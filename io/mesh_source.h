#pragma once
// Sources from triangle meshes: a Wavefront OBJ file read into a triangle list, and its inside
// as the negative part of a signed distance field that OpenVDB's mesh-to-level-set builds.
// OpenVDB stays behind this header, in mesh_source.cpp; io/scene_setup.cpp fills the lattice.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "io/scene.h"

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

/// The inside of a "mesh" shape's file, placed at scale * x_file + translate. Reading it gives
/// the bounding box; the distance field is built on request, once the lattice it will fill is
/// known to be of an allowed size. Warns about an open mesh.
class MeshVolume {
public:
    explicit MeshVolume(const ShapeConfig& shape);
    ~MeshVolume();
    Vec3d lower() const { return lower_; }
    Vec3d upper() const { return upper_; }
    /// The signed distance at voxel size `voxel`, before contains().
    void buildDistanceField(double voxel);
    bool contains(const Vec3d& point) const;

private:
    struct Field;
    TriangleMesh mesh_;
    double scale_;
    Vec3d translate_, lower_, upper_;
    std::unique_ptr<Field> field_;
};

}  // namespace mmsim
