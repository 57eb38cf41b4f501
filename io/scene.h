#pragma once
// The scene: typed structs read from the scene JSON (configs/README.md documents every key).
// Parsing is strict: unknown keys, wrong types and out-of-range values are errors that name
// the key's JSON path, the value and what is allowed.
#include <array>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "kernels/sph_kernel.h"
#include "solver/parameters.h"

namespace mmsim {

using Vec3d = std::array<double, 3>;

struct ShapeConfig {
    std::string type;        // "box" | "sphere" | "cylinder" | "mesh"
    Vec3d min{}, max{};      // box
    Vec3d center{};          // sphere; cylinder: centre of its base
    double radius = 0.0;     // sphere, cylinder
    double height = 0.0;     // cylinder, along +y
    std::string file;        // mesh: OBJ file (relative paths are resolved against the scene file)
    double scale = 1.0;      // mesh: placed at scale * x_file + translate
    Vec3d translate{};       // mesh; also the point it rotates and spins about
};

/// A material: its kind and the values of the keys its modules declare (modules/*.cpp).
struct MaterialConfig {
    std::string name;
    std::string kind;  // one of materialKinds(): "fluid" | "elastic" | "plastic" | "granular"
    ParameterValues values;
};

struct SourceConfig {
    ShapeConfig shape;
    std::string material;
    int materialIndex = 0;
    Vec3d velocity{};
    Vec3d rotation{};         // orientation, degrees about x, then y, then z, around the shape's centre
    Vec3d angularVelocity{};  // rad/s about the shape's centre, added to velocity
    ParameterValues values;   // the modules' source keys (initial_pressure, fixed, temperature, ...)
};

struct BoundaryConfig {
    ShapeConfig shape;
    std::string mode;                    // "container" (walls around the box) | "solid" (filled)
    std::vector<std::string> openSides;  // container sides left open: "+x", "-x", "+y", ...
    int layers = 3;
    ParameterValues values;              // the modules' boundary keys (viscosity, friction, temperature, ...)
};

struct SimulationConfig {
    double particleSpacing = 0.0;  // m
    double fps = 0.0;
    int frames = 0;
    double supportRatio = 0.0;  // kernel support H / particle spacing
    KernelShape kernelShape = KernelShape::CubicSpline;  // simulation.kernel
    double cfl = 0.0, forceFactor = 0.0, dtMax = 0.0, dtMin = 0.0;
    double deltaSph = 0.0;  // delta-SPH density diffusion coefficient
    Vec3d gravity{};
    bool hasDomain = false;
    Vec3d domainMin{}, domainMax{};
};

struct OutputConfig {
    bool particles = true;                    // OUT/<name>.NNNN.h5
    bool boundary = false;                    // OUT/<name>.boundary.h5, once
    std::vector<std::string> particleFields;  // optional HDF5 fields beyond the default set ("stress")
    std::vector<std::string> grids;           // OUT/<name>.NNNN.vdb: "density", "concentration", "vel"
    double voxelSize = 0.0;                   // m
    bool halfFloat = false;                   // grids stored as 16-bit floats
    std::string upAxis = "y";                 // "y" (Houdini, ParaView) or "z" (Blender)
    bool xdmf = true;                         // OUT/<name>.xmf for ParaView
    int checkpointEvery = 10;                 // frames between checkpoints (and one at the end); 0: end only
};

struct Scene {
    std::string name;
    std::vector<std::string> modules;  // names of the modules whose keys the scene turned on
    SimulationConfig simulation;
    std::vector<MaterialConfig> materials;  // sorted by name; a particle's material is an index
    std::vector<SourceConfig> sources;
    std::vector<BoundaryConfig> boundaries;
    OutputConfig output;
    nlohmann::json resolved;  // the scene with every default filled in
};

/// Parses an already loaded JSON document.
Scene parseScene(const nlohmann::json& document);

/// Applies one command-line override "dotted.path=value" (value parsed as JSON, or taken as a
/// string when it is not JSON). Array elements are addressed by index: "sources.0.velocity".
void applyOverride(nlohmann::json& document, const std::string& assignment);

/// Applies entry `wedge` of the document's "wedges" list (JSON merge patches, RFC 7386) and
/// removes the list, so that the result is one plain scene. Usage error when out of range.
void applyWedge(nlohmann::json& document, int wedge);

/// Reads a scene file (exit 66 if missing, 65 if it does not parse), applies a wedge (when
/// wedge >= 0) and then the overrides, and parses it. Error messages start with the file name.
Scene loadScene(const std::string& path, const std::vector<std::string>& overrides, int wedge = -1);

/// The particle fields a scene's frames hold: those every frame has, those its modules always
/// write, and what output.particle_fields adds.
std::vector<std::string> cachedFieldNames(const Scene& scene);

}  // namespace mmsim
