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
    throw Error(ExitCode::InvalidScene,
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
    if (!in) throw Error(ExitCode::MissingInput, "cannot open '" + path + "': " + std::strerror(errno));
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
    if (in.bad()) throw Error(ExitCode::MissingInput, "cannot read '" + path + "': " + std::strerror(errno));
    if (mesh.triangles.empty())
        notAMesh(path, 0, "holds no faces ('f' statements): not an OBJ mesh");
    mesh.openEdges = countOpenEdges(mesh.triangles);
    return mesh;
}

std::vector<Vec3> sampleMesh(const ShapeConfig& shape, double dx) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    const TriangleMesh mesh = readObjMesh(shape.file);
    if (mesh.openEdges > 0)
        spdlog::warn("'{}' is not closed: {} edges belong to one face only; inside and outside may be misjudged "
                     "near the openings", shape.file, mesh.openEdges);

    // The distance field at half the particle spacing, so that the inside test at a lattice point
    // interpolates between samples no farther apart than half a particle.
    const double voxel = 0.5 * dx;
    const openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(voxel);
    std::vector<openvdb::Vec3s> points;
    points.reserve(mesh.vertices.size());
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (const auto& v : mesh.vertices) {
        openvdb::Vec3d w;
        for (int k = 0; k < 3; ++k) {
            w[k] = shape.scale * double(v[std::size_t(k)]) + shape.translate[std::size_t(k)];
            lo[k] = std::min(lo[k], w[k]);
            hi[k] = std::max(hi[k], w[k]);
        }
        points.push_back(openvdb::Vec3s(w));  // world space: meshToLevelSet applies xform
    }
    std::vector<openvdb::Vec3I> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    long first[3], last[3];
    double count = 1.0;
    for (int k = 0; k < 3; ++k) {
        first[k] = long(std::ceil(lo[k] / dx - 0.5 - 1e-9));
        last[k] = long(std::floor(hi[k] / dx - 0.5 + 1e-9));
        count *= double(std::max(0L, last[k] - first[k] + 1));
    }
    if (count > 1e9)
        throw Error(ExitCode::InvalidScene, "'" + shape.file + "' scaled by " + std::to_string(shape.scale) +
                                                " would make about " + std::to_string(long(count)) +
                                                " particles at this spacing; at most 1e9 are allowed");
    // meshToLevelSet flood-fills the sign, so the field is negative everywhere inside, not only
    // in the narrow band: one trilinear lookup per lattice point tells inside from outside.
    const openvdb::FloatGrid::Ptr sdf = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
        *xform, points, triangles, /*halfWidth=*/3.0f);
    const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> inside(*sdf);
    std::vector<Vec3> out;
    for (long z = first[2]; z <= last[2]; ++z)
        for (long y = first[1]; y <= last[1]; ++y)
            for (long x = first[0]; x <= last[0]; ++x) {
                const openvdb::Vec3d p((x + 0.5) * dx, (y + 0.5) * dx, (z + 0.5) * dx);
                if (inside.wsSample(p) < 0.0f) out.push_back(Vec3{float(p[0]), float(p[1]), float(p[2])});
            }
    return out;
}

}  // namespace mmsim
