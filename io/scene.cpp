#include "io/scene.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "io/json_reader.h"
#include "modules/registry.h"
#include "solver/errors.h"

namespace mmsim {

namespace {
using json = nlohmann::json;

const std::vector<std::string> kSides = {"-x", "+x", "-y", "+y", "-z", "+z"};

ShapeConfig readShape(ObjectReader& r) {
    ShapeConfig s;
    s.type = r.choice("shape", {"box", "sphere", "cylinder", "mesh"});
    if (s.type == "mesh") {
        s.file = r.string("file");
        s.scale = r.number("scale", 1.0, Range::positive());
        s.translate = r.vec3("translate", Vec3d{0.0, 0.0, 0.0});
    } else if (s.type == "cylinder") {
        s.center = r.vec3("center");
        s.radius = r.number("radius", Range::positive());
        s.height = r.number("height", Range::positive());
    } else if (s.type == "box") {
        s.min = r.vec3("min");
        s.max = r.vec3("max");
        for (int k = 0; k < 3; ++k)
            if (!(s.max[k] > s.min[k]))
                sceneError(r.childPath("max"), "must exceed min on every axis (axis " + std::to_string(k) + ": " +
                                                   std::to_string(s.max[k]) + " <= " + std::to_string(s.min[k]) + ")");
    } else {
        s.center = r.vec3("center");
        s.radius = r.number("radius", Range::positive());
    }
    return s;
}

/// The modules whose keys a scene turns on (solver/module.h KeysOn), in registration order:
/// decided from the raw document, before any key is read, so that the readers below know
/// which keys exist.
std::vector<const ModuleSpec*> modulesOn(const json& document) {
    std::vector<std::string> kinds;
    std::vector<const json*> objects[3];  // materials, sources, boundaries
    auto collect = [&](const char* key, std::vector<const json*>& into) {
        if (!document.is_object() || !document.contains(key)) return;
        for (const json& item : document.at(key))
            if (item.is_object()) into.push_back(&item);
    };
    collect("materials", objects[0]);
    collect("sources", objects[1]);
    collect("boundaries", objects[2]);
    for (const json* m : objects[0])
        if (m->contains("kind") && m->at("kind").is_string()) kinds.push_back(m->at("kind").get<std::string>());
    std::vector<const ModuleSpec*> on;
    for (const ModuleSpec& spec : registeredModules()) {
        bool isOn = spec.keysOn == KeysOn::Always;
        if (spec.keysOn == KeysOn::ForKinds)
            for (const std::string& k : kinds) isOn = isOn || std::count(spec.kinds.begin(), spec.kinds.end(), k) > 0;
        if (spec.keysOn == KeysOn::WhenGiven) {
            const std::vector<ParameterSpec>* keys[3] = {&spec.materialKeys, &spec.sourceKeys, &spec.boundaryKeys};
            for (int where = 0; where < 3; ++where)
                for (const json* o : objects[where])
                    for (const ParameterSpec& p : *keys[where]) isOn = isOn || o->contains(p.key);
        }
        if (isOn) on.push_back(&spec);
    }
    for (const ModuleSpec* spec : on)
        for (const std::string& name : spec->requires)
            if (std::none_of(on.begin(), on.end(), [&](const ModuleSpec* o) { return o->name == name; })) {
                std::string keys;
                for (const ParameterSpec& p : moduleSpec(name).materialKeys) keys += (keys.empty() ? "" : ", ") + p.key;
                sceneError("materials", "the module '" + spec->name + "' (" + spec->summary + ") needs the module '" +
                                            name + "': give its material keys (" + keys + ")");
            }
    return on;
}

/// Reads the keys the modules that are on declare for this kind of object; a fractions key's
/// names are the scene's materials.
void readModuleKeys(ObjectReader& r, const std::vector<const ModuleSpec*>& modules,
                    std::vector<ParameterSpec> ModuleSpec::*keys, const std::string& kind, ParameterValues& values,
                    const std::vector<MaterialConfig>& materials = {}) {
    // Computed defaults last, so that they may depend on any module's keys.
    for (bool computed : {false, true})
        for (const ModuleSpec* m : modules)
            for (const ParameterSpec& p : m->*keys) {
                if (!p.appliesTo(kind) || p.hasComputedDefault() != computed) continue;
                if (p.type != ParameterType::Fractions) {
                    r.read(p, values);
                    continue;
                }
                ParameterSpec named = p;
                for (const MaterialConfig& material : materials) named.choices.push_back(material.name);
                r.read(named, values);
            }
}

MaterialConfig readMaterial(const std::string& name, const json& j, const std::string& path, json& out,
                            const std::vector<const ModuleSpec*>& modules) {
    ObjectReader r(j, path, out);
    MaterialConfig m;
    m.name = name;
    m.kind = r.choice("kind", materialKinds());
    readModuleKeys(r, modules, &ModuleSpec::materialKeys, m.kind, m.values);
    for (const ModuleSpec* spec : modules)
        if (spec->checkMaterial) spec->checkMaterial(m.kind, m.values, path);
    r.finish();
    return m;
}

SimulationConfig readSimulation(const json& j, json& out) {
    ObjectReader r(j, "simulation", out);
    SimulationConfig s;
    s.particleSpacing = r.number("particle_spacing", Range::positive());
    s.fps = r.number("fps", Range::positive());
    s.frames = r.integer("frames", Range::closed(0, 1e7));
    const bool wendland = r.choice("kernel", "cubic_spline", {"cubic_spline", "wendland_c2"}) == "wendland_c2";
    s.kernelShape = wendland ? KernelShape::WendlandC2 : KernelShape::CubicSpline;
    s.supportRatio = r.number("support_ratio", defaultSupportRatio(s.kernelShape), Range::closed(1.5, 5.0));
    s.cfl = r.number("cfl", 0.4, Range{0.0, 1.0, true, false});
    s.forceFactor = r.number("force_factor", 0.25, Range{0.0, 1.0, true, false});
    s.dtMax = r.number("dt_max", 1e-3, Range::positive());
    s.dtMin = r.number("dt_min", 1e-9, Range::positive());
    if (s.dtMin >= s.dtMax) sceneError("simulation.dt_min", "must be smaller than simulation.dt_max");
    s.deltaSph = r.number("delta_sph", 0.1, Range::closed(0.0, 1.0));
    // Beyond 1000 g no scene is meant (a mistyped exponent); the step would collapse with it.
    s.gravity = r.vec3("gravity", Vec3d{0.0, -9.81, 0.0}, Range::closed(-1e4, 1e4));
    if (r.has("domain")) {
        json& d = out["domain"];
        ObjectReader dr(r.child("domain", json::value_t::object), "simulation.domain", d);
        s.hasDomain = true;
        s.domainMin = dr.vec3("min");
        s.domainMax = dr.vec3("max");
        for (int k = 0; k < 3; ++k)
            if (!(s.domainMax[k] > s.domainMin[k])) sceneError("simulation.domain.max", "must exceed min on every axis");
        dr.finish();
    }
    r.finish();
    return s;
}
}  // namespace

/// The output block. Defaults follow the scene: a density grid always, a concentration grid
/// per material where there is more than one, and the grids its modules write by default;
/// nothing the scene does not have can be asked for.
static void readOutput(ObjectReader& r, Scene& scene, const std::vector<const ModuleSpec*>& modules) {
    OutputConfig& o = scene.output;
    o.particles = r.boolean("particles", true);
    o.boundary = r.boolean("boundary", false);
    std::vector<std::string> fields;
    for (const FieldSpec& f : coreFieldSpecs())
        if (f.exported == FieldExport::OnRequest) fields.push_back(f.name);
    std::vector<std::string> grids = {"density", "vel"}, defaults = {"density"};
    if (scene.materials.size() > 1) {
        grids.push_back("concentration");
        defaults.push_back("concentration");
    }
    for (const ModuleSpec* m : modules) {
        for (const FieldSpec& f : m->particleFields)
            if (f.exported == FieldExport::OnRequest) fields.push_back(f.name);
        for (const GridSpec& g : m->grids) {
            grids.push_back(g.name);
            if (g.byDefault) defaults.push_back(g.name);
        }
    }
    o.particleFields = r.stringList("particle_fields", fields);
    o.grids = r.stringList("grids", grids, defaults);
    o.voxelSize = r.number("voxel_size", scene.simulation.particleSpacing, Range::positive());
    o.halfFloat = r.boolean("half_float", false);
    o.upAxis = r.choice("up_axis", "y", {"y", "z"});
    o.xdmf = r.boolean("xdmf", true);
    o.checkpointEvery = r.integer("checkpoint_every", 10, Range::closed(0, 1e9));
}

Scene parseScene(const json& document) {
    Scene scene;
    json& out = scene.resolved;
    out = json::object();
    ObjectReader top(document, "", out);
    scene.name = top.string("name");
    if (!std::regex_match(scene.name, std::regex("[A-Za-z0-9_.-]+")))
        sceneError("name", "= \"" + scene.name + "\" must be letters, digits, '_', '.' or '-' (it names the cache files)");
    scene.simulation = readSimulation(top.child("simulation", json::value_t::object), out["simulation"]);
    const std::vector<const ModuleSpec*> modules = modulesOn(document);
    for (const ModuleSpec* m : modules) scene.modules.push_back(m->name);

    const json& materials = top.child("materials", json::value_t::object);
    if (materials.empty()) sceneError("materials", "must name at least one material");
    for (auto it = materials.begin(); it != materials.end(); ++it)
        scene.materials.push_back(readMaterial(it.key(), it.value(), "materials." + it.key(), out["materials"][it.key()], modules));

    const json& sources = top.child("sources", json::value_t::array);
    out["sources"] = json::array();
    for (std::size_t i = 0; i < sources.size(); ++i) {
        const std::string path = "sources[" + std::to_string(i) + "]";
        json item = json::object();
        ObjectReader r(sources[i], path, item);
        SourceConfig s;
        s.shape = readShape(r);
        s.material = r.string("material");
        auto found = std::find_if(scene.materials.begin(), scene.materials.end(),
                                  [&](const MaterialConfig& m) { return m.name == s.material; });
        if (found == scene.materials.end()) {
            std::string names;
            for (const auto& m : scene.materials) names += (names.empty() ? "\"" : ", \"") + m.name + "\"";
            sceneError(path + ".material", "= \"" + s.material + "\" is not a material of this scene (materials: " + names + ")");
        }
        s.materialIndex = int(found - scene.materials.begin());
        s.velocity = r.vec3("velocity", Vec3d{0.0, 0.0, 0.0});
        s.rotation = r.vec3("rotation", Vec3d{0.0, 0.0, 0.0});
        s.angularVelocity = r.vec3("angular_velocity", Vec3d{0.0, 0.0, 0.0});
        readModuleKeys(r, modules, &ModuleSpec::sourceKeys, "", s.values, scene.materials);
        r.finish();
        scene.sources.push_back(s);
        out["sources"].push_back(item);
    }

    out["boundaries"] = json::array();
    if (top.has("boundaries")) {
        const json& boundaries = top.child("boundaries", json::value_t::array);
        for (std::size_t i = 0; i < boundaries.size(); ++i) {
            const std::string path = "boundaries[" + std::to_string(i) + "]";
            json item = json::object();
            ObjectReader r(boundaries[i], path, item);
            BoundaryConfig b;
            b.shape = readShape(r);
            b.mode = r.choice("mode", "container", {"container", "solid"});
            if (b.mode == "container" && b.shape.type != "box")
                sceneError(path + ".mode", "= \"container\" needs shape \"box\" (this one is \"" + b.shape.type +
                                               "\"); a sphere, cylinder or mesh is an obstacle: mode \"solid\"");
            b.openSides = b.mode == "container" ? r.stringList("open", kSides) : std::vector<std::string>{};
            b.layers = r.integer("layers", 3, Range::closed(1, 10));
            readModuleKeys(r, modules, &ModuleSpec::boundaryKeys, "", b.values);
            r.finish();
            scene.boundaries.push_back(b);
            out["boundaries"].push_back(item);
        }
    } else {
        top.known("boundaries");
    }

    if (top.has("wedges")) {
        // Variations for --wedge; a scene run without one is the base scene.
        const json& wedges = top.child("wedges", json::value_t::array);
        for (std::size_t i = 0; i < wedges.size(); ++i)
            if (!wedges[i].is_object())
                sceneError("wedges[" + std::to_string(i) + "]", "must be an object (a JSON merge patch of the scene)");
    } else {
        top.known("wedges");
    }

    json& outputOut = out["output"];
    {
        static const json kEmpty = json::object();
        const bool given = top.has("output");
        ObjectReader r(given ? top.child("output", json::value_t::object) : kEmpty, "output", outputOut);
        if (!given) top.known("output");
        readOutput(r, scene, modules);
        r.finish();
    }
    top.finish();
    return scene;
}

void applyOverride(json& document, const std::string& assignment) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw Error(ErrorKind::Usage, "--set " + assignment + ": expected path=value, like simulation.fps=30");
    const std::string path = assignment.substr(0, eq);
    const std::string text = assignment.substr(eq + 1);
    json value = json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text;  // bare words are strings: --set name=test

    json* node = &document;
    std::stringstream parts(path);
    std::string part, walked;
    std::vector<std::string> keys;
    while (std::getline(parts, part, '.')) keys.push_back(part);
    for (std::size_t k = 0; k < keys.size(); ++k) {
        const std::string& key = keys[k];
        walked += (walked.empty() ? "" : ".") + key;
        const bool lastKey = k + 1 == keys.size();
        if (node->is_array()) {
            if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos || std::stoul(key) >= node->size())
                throw Error(ErrorKind::Usage, "--set " + path + ": '" + walked + "' is not an element of the array (size " +
                                                 std::to_string(node->size()) + ")");
            node = &(*node)[std::stoul(key)];
        } else {
            if (!node->is_object()) *node = json::object();
            node = &(*node)[key];
        }
        if (lastKey) *node = value;
    }
}

void applyWedge(json& document, int wedge) {
    if (!document.contains("wedges") || !document["wedges"].is_array())
        throw Error(ErrorKind::Usage, "--wedge " + std::to_string(wedge) + ": the scene has no \"wedges\" list");
    const json& wedges = document["wedges"];
    if (wedge < 0 || std::size_t(wedge) >= wedges.size())
        throw Error(ErrorKind::Usage, "--wedge " + std::to_string(wedge) + ": the scene has " +
                                         std::to_string(wedges.size()) + " wedges (0-" +
                                         std::to_string(int(wedges.size()) - 1) + ")");
    const json patch = wedges[std::size_t(wedge)];
    document.erase("wedges");
    document.merge_patch(patch);
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides, int wedge) {
    std::ifstream in(path);
    if (!in) throw Error(ErrorKind::MissingInput, path + ": cannot open the scene file");
    json document;
    try {
        document = json::parse(in, nullptr, true, /*ignore_comments=*/true);
    } catch (const json::exception& e) {
        // Syntax, and numbers no double can hold (1e400): an invalid scene, not a failure.
        throw Error(ErrorKind::InvalidScene, path + ": not valid JSON: " + e.what());
    }
    if (wedge >= 0) applyWedge(document, wedge);
    for (const std::string& o : overrides) applyOverride(document, o);
    Scene scene;
    try {
        scene = parseScene(document);
    } catch (const Error& e) {
        throw Error(e.kind(), path + ": " + e.what());
    }
    // Mesh files named relative to the scene file, so that a scene and its meshes move together.
    const std::filesystem::path sceneDir = std::filesystem::path(path).parent_path();
    auto resolve = [&](ShapeConfig& shape) {
        if (shape.type == "mesh" && std::filesystem::path(shape.file).is_relative())
            shape.file = (sceneDir / shape.file).lexically_normal().string();
    };
    for (SourceConfig& s : scene.sources) resolve(s.shape);
    for (BoundaryConfig& b : scene.boundaries) resolve(b.shape);
    return scene;
}

std::vector<std::string> cachedFieldNames(const Scene& scene) {
    std::vector<std::string> names;
    for (const FieldSpec& f : coreFieldSpecs())
        if (f.exported == FieldExport::Always) names.push_back(f.name);
    for (const std::string& m : scene.modules)
        for (const FieldSpec& f : moduleSpec(m).particleFields)
            if (f.exported == FieldExport::Always) names.push_back(f.name);
    for (const std::string& f : scene.output.particleFields) names.push_back(f);
    return names;
}

}  // namespace mmsim
