// Mesh sources: OBJ reading, and the lattice filled inside the mesh through OpenVDB's
// mesh-to-level-set. Compared with the analytic shapes that fill the same volume.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

#include "io/mesh_source.h"
#include "io/scene_setup.h"
#include "solver/errors.h"

using namespace mmsim;
namespace fs = std::filesystem;

namespace {

fs::path scratchDir() {
    const fs::path dir = fs::temp_directory_path() / "mmsim_mesh_test";
    fs::create_directories(dir);
    return dir;
}

std::string writeFile(const std::string& name, const std::string& text) {
    const fs::path p = scratchDir() / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
}

/// A unit icosphere (radius 1), `levels` times subdivided, as OBJ text.
std::string icosphereObj(int levels) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                            {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    auto normalise = [](std::array<double, 3> p) {
        const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        return std::array<double, 3>{p[0] / n, p[1] / n, p[2] / n};
    };
    for (auto& p : v) p = normalise(p);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto middle = [&](int a, int b) {
            const auto key = std::make_pair(std::min(a, b), std::max(a, b));
            if (auto it = mid.find(key); it != mid.end()) return it->second;
            v.push_back(normalise({v[a][0] + v[b][0], v[a][1] + v[b][1], v[a][2] + v[b][2]}));
            return mid[key] = int(v.size()) - 1;
        };
        std::vector<std::array<int, 3>> next;
        for (const auto& tri : f) {
            const int a = middle(tri[0], tri[1]), b = middle(tri[1], tri[2]), c = middle(tri[2], tri[0]);
            next.insert(next.end(), {{tri[0], a, c}, {tri[1], b, a}, {tri[2], c, b}, {a, b, c}});
        }
        f = next;
    }
    std::ostringstream os;
    os << "# icosphere\no sphere\n";
    for (const auto& p : v) os << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& tri : f) os << "f " << tri[0] + 1 << " " << tri[1] + 1 << " " << tri[2] + 1 << "\n";
    return os.str();
}

/// The cube [0, 1]^3 as six quads in the v/vt/vn form with negative (relative) indices, as
/// exporters write it; `withTop` false leaves the +y face out.
std::string cubeObj(bool withTop) {
    std::string s = "mtllib cube.mtl\nvt 0 0\nvn 0 1 0\n";
    const char* corners[8] = {"0 0 0", "1 0 0", "1 1 0", "0 1 0", "0 0 1", "1 0 1", "1 1 1", "0 1 1"};
    for (const char* c : corners) s += std::string("v ") + c + "\n";
    // 1-based absolute index k is -(9 - k) relative to the last of the 8 vertices.
    const int faces[6][4] = {{1, 4, 3, 2}, {5, 6, 7, 8}, {1, 2, 6, 5}, {4, 8, 7, 3}, {1, 5, 8, 4}, {2, 3, 7, 6}};
    for (int k = 0; k < 6; ++k) {
        if (!withTop && k == 3) continue;
        s += "usemtl m\nf";
        for (int c : faces[k]) s += " " + std::to_string(c - 9) + "/1/1";
        s += "\n";
    }
    return s;
}

using Key = std::tuple<long, long, long>;
std::set<Key> latticeKeys(const std::vector<Vec3>& pts, double dx) {
    std::set<Key> keys;
    for (const Vec3& p : pts)
        keys.insert({std::lround(p.x / dx - 0.5), std::lround(p.y / dx - 0.5), std::lround(p.z / dx - 0.5)});
    return keys;
}

std::string errorOf(const std::string& path, ErrorKind kind) {
    try {
        readObjMesh(path);
    } catch (const Error& e) {
        CHECK(e.kind() == kind);
        return e.what();
    }
    FAIL("the file was read as a mesh: " << path);
    return "";
}

}  // namespace

TEST_CASE("a mesh sphere fills the lattice like the analytic sphere", "[unit][mesh]") {
    // Radius 10 spacings; three subdivisions (1,280 faces) lie within 0.3 % of the radius
    // inside the sphere, so only lattice points in that sliver (about 1 % of the volume) may
    // differ; 2 % is allowed.
    const double dx = 0.005, r = 0.05;
    ShapeConfig mesh;
    mesh.type = "mesh";
    mesh.file = writeFile("sphere.obj", icosphereObj(3));
    mesh.scale = r;
    mesh.translate = {0.2, 0.3, -0.1};
    ShapeConfig sphere;
    sphere.type = "sphere";
    sphere.center = mesh.translate;
    sphere.radius = r;
    const std::set<Key> a = latticeKeys(sampleShape(mesh, dx), dx), b = latticeKeys(sampleShape(sphere, dx), dx);
    std::size_t differ = 0;
    for (const Key& k : a) differ += b.count(k) == 0;
    for (const Key& k : b) differ += a.count(k) == 0;
    INFO("mesh " << a.size() << " points, sphere " << b.size() << ", " << differ << " differ");
    CHECK(b.size() > 4000);
    CHECK(double(differ) < 0.02 * double(b.size()));
    CHECK(shapeCentre(mesh) == mesh.translate);
}

TEST_CASE("a mesh cube of quads fills exactly the lattice points of the box", "[unit][mesh]") {
    const double dx = 0.01;
    ShapeConfig mesh;
    mesh.type = "mesh";
    mesh.file = writeFile("cube.obj", cubeObj(true));
    mesh.scale = 0.1;
    mesh.translate = {0.0012, 0.0031, -0.0207};  // faces between lattice planes: no ties
    ShapeConfig box;
    box.type = "box";
    for (int k = 0; k < 3; ++k) box.min[k] = mesh.translate[k], box.max[k] = mesh.translate[k] + mesh.scale;
    const std::set<Key> a = latticeKeys(sampleShape(mesh, dx), dx), b = latticeKeys(sampleShape(box, dx), dx);
    CHECK(b.size() == 1000);
    CHECK(a == b);
    const TriangleMesh m = readObjMesh(mesh.file);
    CHECK(m.vertices.size() == 8);
    CHECK(m.triangles.size() == 12);
    CHECK(m.openEdges == 0);
    CHECK(readObjMesh(writeFile("open_cube.obj", cubeObj(false))).openEdges == 4);

    // A mistyped scale is refused before any distance field is built.
    mesh.scale = 1e4;
    try {
        sampleShape(mesh, dx);
        FAIL("a 1e15-particle mesh was accepted");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::InvalidScene);
        CHECK_THAT(std::string(e.what()), Catch::Contains("simulation.particle_spacing") && Catch::Contains("at most"));
    }
}

TEST_CASE("files that are not meshes are refused with the file and line named", "[unit][mesh]") {
    CHECK_THAT(errorOf((scratchDir() / "no_such.obj").string(), ErrorKind::MissingInput),
               Catch::Contains("cannot open") && Catch::Contains("no_such.obj"));
    CHECK_THAT(errorOf(writeFile("prose.obj", "This is a README,\nnot a mesh.\n"), ErrorKind::InvalidScene),
               Catch::Contains("prose.obj") && Catch::Contains("no faces"));
    CHECK_THAT(errorOf(writeFile("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"), ErrorKind::InvalidScene),
               Catch::Contains("line 4") && Catch::Contains("face index 4 is outside the 3 vertices"));
    CHECK_THAT(errorOf(writeFile("short.obj", "v 0 0\n"), ErrorKind::InvalidScene),
               Catch::Contains("line 1") && Catch::Contains("three finite numbers"));
    CHECK_THAT(errorOf(writeFile("nan.obj", "v 0 nan 0\n"), ErrorKind::InvalidScene), Catch::Contains("line 1"));
    CHECK_THAT(errorOf(writeFile("word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"), ErrorKind::InvalidScene),
               Catch::Contains("line 4") && Catch::Contains("not a number"));
    CHECK_THAT(errorOf(writeFile("binary.obj", std::string("PK\x03\x04\0\0\x14", 7)), ErrorKind::InvalidScene),
               Catch::Contains("binary data"));
}

TEST_CASE("a scene's mesh file is found beside the scene and its errors name the key", "[unit][mesh][scene]") {
    writeFile("block.obj", cubeObj(true));
    const std::string scene = writeFile("mesh_scene.json", R"({
      "name": "mesh_scene",
      "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 1},
      "materials": {"jelly": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e5, "poisson_ratio": 0.3}},
      "sources": [{"shape": "mesh", "file": "block.obj", "scale": 0.05, "translate": [0.0013, 0.0021, 0.0017],
                   "material": "jelly"}]
    })");
    const Scene s = loadScene(scene, {});
    CHECK(s.sources.at(0).shape.file == (scratchDir() / "block.obj").string());
    CHECK(s.resolved["sources"][0]["file"] == "block.obj");
    CHECK(buildSetup(s, Backend::Cpu).position.size() == 125);

    const Scene missing = loadScene(scene, {"sources.0.file=absent.obj"});
    try {
        buildSetup(missing, Backend::Cpu);
        FAIL("a missing mesh was accepted");
    } catch (const Error& e) {
        CHECK(e.kind() == ErrorKind::MissingInput);
        CHECK_THAT(std::string(e.what()), Catch::StartsWith("sources[0].file: cannot open") && Catch::Contains("absent.obj"));
    }
}

TEST_CASE("the Stanford bunny fills its own volume", "[validation][mesh]") {
    // Debian's glmark2-data (scripts/install_deps.sh) ships the bunny as a closed OBJ mesh. Its
    // volume by the divergence theorem, sum over faces of a . (b x c) / 6, against the lattice
    // points inside it times dx^3: at 25 spacings across, the surface cuts about 10 % of the
    // points' cells, whose errors of either sign largely cancel; 1 % is allowed (measured 0.2 %).
    const std::string bunny = "/usr/share/glmark2/models/bunny.obj";
    INFO("needs " << bunny << " from Debian's glmark2-data (scripts/install_deps.sh)");
    REQUIRE(fs::exists(bunny));
    const TriangleMesh mesh = readObjMesh(bunny);
    CHECK(mesh.openEdges == 0);
    double volume = 0.0;
    for (const auto& t : mesh.triangles) {
        const auto &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]], &c = mesh.vertices[t[2]];
        volume += (double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
                   double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
                   double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0])) / 6.0;
    }
    ShapeConfig shape;
    shape.type = "mesh";
    shape.file = bunny;
    shape.scale = 0.05;  // 0.1 m long
    const double dx = 0.004;
    const double filled = double(sampleShape(shape, dx).size()) * dx * dx * dx;
    const double expected = volume * shape.scale * shape.scale * shape.scale;
    INFO("filled " << filled << " m^3, mesh " << expected << " m^3");
    std::cout << "measured: bunny filled " << filled << " m^3, mesh " << expected << " m^3" << std::endl;
    CHECK(std::fabs(filled / expected - 1.0) < 0.01);
}
