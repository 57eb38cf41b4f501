#include "io/mesh_source.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/MeshToVolume.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "solver/errors.h"

namespace mmsim {

namespace {

[[noreturn]] void notAMesh(const std::string& path, long line, const std::string& what) {
    throw Error(ErrorKind::InvalidScene,
                "'" + path + "'" + (line > 0 ? " line " + std::to_string(line) : std::string()) + ": " + what);
}

/// "12", "12/3", "12//5", "12/3/5" -> 12; negative indices count back from the last vertex.
long parseFaceIndex(const std::string& token, std::size_t vertexCount, const std::string& path, long line) {
    char* end = nullptr;
    const long v = std::strtol(token.c_str(), &end, 10);
    if (end == token.c_str() || (*end != '\0' && *end != '/'))
        notAMesh(path, line, "face index '" + token + "' is not a number: not an OBJ mesh");
    const long index = v > 0 ? v - 1 : long(vertexCount) + v;
    if (v == 0 || index < 0 || index >= long(vertexCount))
        notAMesh(path, line, "face index " + std::to_string(v) + " is outside the " + std::to_string(vertexCount) +
                                 " vertices defined before it");
    return index;
}

long countOpenEdges(const std::vector<std::array<unsigned, 3>>& triangles) {
    std::map<std::pair<unsigned, unsigned>, int> uses;
    for (const auto& t : triangles)
        for (int k = 0; k < 3; ++k) {
            const unsigned a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    return long(std::count_if(uses.begin(), uses.end(), [](const auto& e) { return e.second == 1; }));
}

}  // namespace

TriangleMesh readObjMesh(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorKind::MissingInput, "cannot open '" + path + "': " + std::strerror(errno));
    TriangleMesh mesh;
    std::string text;
    long line = 0;
    while (std::getline(in, text)) {
        ++line;
        if (text.find('\0') != std::string::npos) notAMesh(path, line, "binary data: not a text OBJ mesh");
        std::istringstream ls(text);
        std::string op;
        if (!(ls >> op) || op[0] == '#') continue;
        if (op == "v") {
            std::array<float, 3> p{};
            for (float& c : p)
                if (!(ls >> c) || !std::isfinite(c)) notAMesh(path, line, "a vertex needs three finite numbers");
            mesh.vertices.push_back(p);
        } else if (op == "f") {
            std::vector<unsigned> face;
            for (std::string token; ls >> token;)
                face.push_back(unsigned(parseFaceIndex(token, mesh.vertices.size(), path, line)));
            if (face.size() < 3) notAMesh(path, line, "a face needs at least three vertices");
            for (std::size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.push_back({face[0], face[k], face[k + 1]});
        }
        // vt, vn, g, o, s, usemtl, mtllib, l, p: not needed to fill a volume.
    }
    if (in.bad()) throw Error(ErrorKind::MissingInput, "cannot read '" + path + "': " + std::strerror(errno));
    if (mesh.triangles.empty())
        notAMesh(path, 0, "holds no faces ('f' statements): not an OBJ mesh");
    mesh.openEdges = countOpenEdges(mesh.triangles);
    return mesh;
}

struct MeshVolume::Field {
    openvdb::FloatGrid::Ptr sdf;
};

MeshVolume::MeshVolume(const ShapeConfig& shape)
    : mesh_(readObjMesh(shape.file)), scale_(shape.scale), translate_(shape.translate) {
    if (mesh_.openEdges > 0)
        spdlog::warn("'{}' is not closed: {} edges belong to one face only; inside and outside may be misjudged "
                     "near the openings", shape.file, mesh_.openEdges);
    lower_ = {1e300, 1e300, 1e300};
    upper_ = {-1e300, -1e300, -1e300};
    for (auto& v : mesh_.vertices)
        for (std::size_t k = 0; k < 3; ++k) {
            v[k] = float(scale_ * double(v[k]) + translate_[k]);  // world space from here on
            lower_[k] = std::min(lower_[k], double(v[k]));
            upper_[k] = std::max(upper_[k], double(v[k]));
        }
}

MeshVolume::~MeshVolume() = default;

void MeshVolume::buildDistanceField(double voxel) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(voxel);
    std::vector<openvdb::Vec3s> points;
    points.reserve(mesh_.vertices.size());
    for (const auto& v : mesh_.vertices) points.emplace_back(v[0], v[1], v[2]);
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(mesh_.triangles.size());
    for (const auto& t : mesh_.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    // meshToLevelSet flood-fills the sign, so the field is negative everywhere inside, not only
    // in its narrow band: one trilinear lookup per point tells inside from outside.
    field_ = std::make_unique<Field>();
    field_->sdf = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, triangles, /*halfWidth=*/3.0f);
}

bool MeshVolume::contains(const Vec3d& p) const {
    return openvdb::tools::BoxSampler::sample(field_->sdf->tree(), field_->sdf->worldToIndex(openvdb::Vec3d(p[0], p[1], p[2]))) < 0.0f;
}

}  // namespace mmsim
