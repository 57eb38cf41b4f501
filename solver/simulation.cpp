#include "solver/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "kernels/integrate.h"
#include "kernels/walls.h"
#include "solver/errors.h"
#include "solver/launch.h"

namespace mmsim {

Simulation::Simulation(const SimulationSetup& s)
    : backend_(s.backend), kernel_(makeKernelParams(s.supportRadius, s.kernelShape)), gravity_(s.gravity), limits_(s.timeStep),
      particles_(s.backend), boundary_(s.backend),
      grid_(s.backend, s.domainLower, s.domainUpper, s.supportRadius),
      boundaryGrid_(s.backend, s.domainLower, s.domainUpper, s.supportRadius), restDensity_(s.backend, 0),
      speed_(s.backend, 0), accel_(s.backend, 0), compression_(s.backend, 0), nearWall_(s.backend, 0) {
    maxSignalSpeed_ = s.maxSignalSpeed;
    particleSpacing_ = s.particleSpacing;
    hasKeepBox_ = s.hasKeepBox;
    keepLower_ = s.keepLower;
    keepUpper_ = s.keepUpper;
    std::vector<float> restDensity;
    for (const WcsphMaterial& m : s.materials) {
        maxSignalSpeed_ = std::max(maxSignalSpeed_, m.soundSpeed);
        restDensity.push_back(m.restDensity);
    }
    restDensity_.upload(restDensity);
    for (const SolidMaterial& m : s.solids) shearModulus_.push_back(m.model == SolidModel::None ? 0.0f : m.shearModulus);
    modules_ = makeModules(s);
    for (const ForceRole role : {ForceRole::Writes, ForceRole::Adds, ForceRole::Constrains})
        for (const ActiveModule& m : modules_)
            if (m.spec->forces == role) forceOrder_.push_back(m.module.get());
    if (std::count_if(modules_.begin(), modules_.end(),
                      [](const ActiveModule& m) { return m.spec->forces == ForceRole::Writes; }) != 1)
        throw Error(ErrorKind::SolverFailure, "exactly one module must write the acceleration (ForceRole::Writes)");

    for (const FieldSpec& f : coreFieldSpecs()) particles_.addField(f);
    for (const FieldSpec& f : coreBoundaryFieldSpecs()) boundary_.addField(f);
    for (const ActiveModule& m : modules_) {
        for (const FieldSpec& f : m.particleFields) particles_.addField(f);
        for (const FieldSpec& f : m.spec->boundaryFields) boundary_.addField(f);
    }

    const int n = int(s.position.size());
    particles_.resize(n);
    auto words = [](const auto& v) {
        std::vector<uint32_t> w(v.size() * sizeof(v[0]) / 4);
        std::memcpy(w.data(), v.data(), w.size() * 4);
        return w;
    };
    std::vector<uint32_t> ids(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) ids[std::size_t(i)] = uint32_t(i);
    particles_.uploadWords(field::position, words(s.position));
    particles_.uploadWords(field::velocity, words(s.velocity));
    particles_.uploadWords(field::acceleration, std::vector<uint32_t>(std::size_t(n) * 3, 0u));
    particles_.uploadWords(field::density, words(s.density));
    particles_.uploadWords(field::pressure, std::vector<uint32_t>(std::size_t(n), 0u));
    particles_.uploadWords(field::mass, words(s.mass));
    particles_.uploadWords(field::id, ids);
    particles_.uploadWords(field::material, s.material);

    boundary_.resize(int(s.boundaryPosition.size()));
    boundary_.uploadWords(field::position, words(s.boundaryPosition));
    boundary_.uploadWords(boundary_field::volume, words(s.boundaryVolume));
    initializeModuleFields(s);
}

namespace {
/// Each particle's initial value of a module field: its scene object's key, or the declared
/// constant; as raw words of the field's type.
std::vector<uint32_t> initialWords(const FieldSpec& f, const std::vector<uint32_t>& objectOf,
                                   const std::vector<ParameterValues>& objects) {
    auto word = [&](double v) {
        uint32_t w;
        if (f.type == FieldType::UInt32) return uint32_t(v);
        const float x = float(v);
        std::memcpy(&w, &x, 4);
        return w;
    };
    std::vector<uint32_t> out;
    out.reserve(objectOf.size() * std::size_t(f.components));
    for (uint32_t o : objectOf) {
        const uint32_t w = word(f.initialKey.empty() ? double(f.initialValue) : objects[o].number(f.initialKey));
        out.insert(out.end(), std::size_t(f.components), w);
    }
    return out;
}
}  // namespace

void Simulation::initializeModuleFields(const SimulationSetup& s) {
    for (const ActiveModule& m : modules_) {
        for (const FieldSpec& f : m.particleFields)
            if (!f.scratch) particles_.uploadWords(f.name, initialWords(f, s.sourceOf, s.sourceValues));
        for (const FieldSpec& f : m.spec->boundaryFields)
            if (!f.scratch) boundary_.uploadWords(f.name, initialWords(f, s.boundaryOf, s.boundaryValues));
        if (m.spec->initializeFields) m.spec->initializeFields(s, particles_);
    }
}

std::vector<Simulation::ActiveModule> Simulation::makeModules(const SimulationSetup& s) {
    std::vector<ActiveModule> modules;
    for (const ModuleSpec* spec : s.modules) {
        if (spec->needed && !spec->needed(s)) continue;
        std::vector<FieldSpec> fields;
        for (FieldSpec f : spec->particleFields) {
            if (f.needed && !f.needed(s)) continue;
            if (f.perMaterial) f.components = int(s.materialValues.size());
            fields.push_back(f);
        }
        modules.push_back({spec, spec->create(s), fields});
    }
    return modules;
}

std::size_t Simulation::bytesPerParticle(const ActiveModule& m) {
    std::size_t bytes = m.module->scratchBytesPerParticle();
    for (const FieldSpec& f : m.particleFields) bytes += 4 * std::size_t(f.components);
    return bytes;
}

std::size_t Simulation::estimateBytes(const SimulationSetup& s) {
    std::size_t bytesPerParticleTotal = 0, stateWords = 0, wordsPerBoundary = 0;
    for (const FieldSpec& f : coreFieldSpecs()) {
        bytesPerParticleTotal += 4 * std::size_t(f.components);
        stateWords += std::size_t(f.components);
    }
    for (const FieldSpec& f : coreBoundaryFieldSpecs()) wordsPerBoundary += std::size_t(f.components);
    SimulationSetup cpu = s;
    cpu.backend = Backend::Cpu;  // module constructors may allocate; keep that off the GPU
    for (const ActiveModule& m : makeModules(cpu)) {
        bytesPerParticleTotal += bytesPerParticle(m);
        for (const FieldSpec& f : m.particleFields)
            if (!f.scratch) stateWords += std::size_t(f.components);
        for (const FieldSpec& f : m.spec->boundaryFields) wordsPerBoundary += std::size_t(f.components);
    }
    // + the permute's second buffer of every state field, 2 words of sort keys, 2 of time-step norms.
    const std::size_t particleBytes = s.position.size() * (bytesPerParticleTotal + (stateWords + 4) * 4);
    const std::size_t boundaryBytes = s.boundaryPosition.size() * (wordsPerBoundary + 3 + 2) * 4;
    const double cell = s.supportRadius;
    const double cells = std::ceil((s.domainUpper.x - s.domainLower.x) / cell) *
                         std::ceil((s.domainUpper.y - s.domainLower.y) / cell) *
                         std::ceil((s.domainUpper.z - s.domainLower.z) / cell);
    return particleBytes + boundaryBytes + std::size_t(cells * (2.0 * 8.0 + 1.0));  // + the walls' block flags
}

StepContext Simulation::context(float dt) {
    BoundaryView b{};
    b.count = boundary_.size();
    if (b.count > 0) {
        b.position = boundary_.get<Vec3>(field::position);
        b.volume = boundary_.get<float>(boundary_field::volume);
        b.viscosity = boundary_.get<float>(boundary_field::viscosity);
        b.friction = boundary_.get<float>(boundary_field::friction);
        b.pressure = boundary_.get<float>(boundary_field::pressure);
        b.densityRatio = boundary_.get<float>(boundary_field::densityRatio);
    }
    b.grid = boundaryGrid_.view();
    b.nearWall = nearWall_.size() > 0 ? nearWall_.data() : nullptr;
    return StepContext{backend_, particles_, boundary_, grid_.view(), b, kernel_, gravity_, time_ + dt, dt};
}

void Simulation::computeRatesAndForces(StepContext& ctx) {
    for (auto& m : modules_) m.module->computeKinematics(ctx);
    for (auto& m : modules_) m.module->computeState(ctx);
    for (Module* m : forceOrder_) m->addForces(ctx);
}

void Simulation::initialize() {
    if (boundary_.size() > 0) {
        boundaryGrid_.sortAndBuild(boundary_);
        // The walls are static; their lattice cells are what keepOutOfWalls looks for.
        boundaryGrid_.markCellsTouchedByCubes(boundary_, 0.5f * particleSpacing_, nearWall_);
    }
    grid_.sortAndBuild(particles_);
    StepContext ctx = context(0.0f);
    computeRatesAndForces(ctx);
}

float Simulation::chooseTimeStep() {
    const int n = particles_.size();
    if (speed_.size() < std::size_t(n)) {
        speed_.resize(std::size_t(particles_.capacity()));
        accel_.resize(std::size_t(particles_.capacity()));
        compression_.resize(std::size_t(particles_.capacity()));
    }
    const Vec3* v = particles_.get<Vec3>(field::velocity);
    const Vec3* a = particles_.get<Vec3>(field::acceleration);
    const float* rho = particles_.get<float>(field::density);
    const uint32_t* material = particles_.get<uint32_t>(field::material);
    const float* rho0 = restDensity_.data();
    const MixtureView mix = mixtureIn(particles_);
    float* speed = speed_.data();
    float* accel = accel_.data();
    float* compression = compression_.data();
    parallelFor(backend_, "timestep_norms", n, MM_DEVICE_LAMBDA(int i) {
        // Non-finite values become +inf so that the max reduction cannot drop them.
        const float restDensity = mixedProperty(mix, material, rho0, uint32_t(i), [](float r) { return r; });
        const float s = length(v[i]), g = length(a[i]), e = rho[i] / restDensity - 1.0f;
        speed[i] = isFinite(s) ? s : INFINITY;
        accel[i] = isFinite(g) ? g : INFINITY;
        compression[i] = isFinite(e) ? e : INFINITY;
    });
    const StepContext ctx = context(0.0f);
    std::vector<Module::RateBound> rates;
    for (const auto& m : modules_)
        for (const Module::RateBound& r : m.module->rateBounds(ctx)) rates.push_back(r);
    std::vector<const float*> arrays = {speed, accel, compression};
    for (const Module::RateBound& r : rates) arrays.push_back(r.rate);
    std::vector<float> maxima(arrays.size());
    reduceMaxEach(backend_, arrays.data(), int(arrays.size()), n, maxima.data());
    const float vmax = std::max(0.0f, maxima[0]), amax = std::max(0.0f, maxima[1]), emax = maxima[2];
    if (emax > stats_.maxCompression) stats_.maxCompression = emax;
    auto fail = [&](const std::string& what) {
        throw Error(ErrorKind::SolverFailure, "numerical failure at t = " + formatNumber(time_) + " s: " + what);
    };
    if (!std::isfinite(vmax) || !std::isfinite(amax) || !(emax < INFINITY))
        fail("non-finite " + (!std::isfinite(vmax)   ? describeWorst("velocity", speed_)
                              : !std::isfinite(amax) ? describeWorst("acceleration", accel_)
                                                     : describeWorst("density", compression_)));
    // Weak compressibility holds while |u| << c; a particle at ten times the fastest wave speed
    // of the scene has left the method's range: an explosion, not a flow.
    if (vmax > 10.0f * maxSignalSpeed_ && maxSignalSpeed_ > 0.0f)
        fail("the velocity exploded (above 10 x the fastest wave speed, " + formatNumber(maxSignalSpeed_) +
             " m/s): " + describeWorst("speed", speed_));
    // The sound speeds are chosen for compressions near 1 % (model.md section 1); a particle
    // compressed by half its rest density more (Tait pressure 16 B) has left the method's range
    // as well. Expansion is not checked: spray leaving a free surface thins out by continuity.
    if (emax > kMaxCompression)
        fail("the density exploded (rho / rho0 - 1 above " + formatNumber(kMaxCompression) +
             "): " + describeWorst("rho / rho0 - 1", compression_));
    const float h = 0.5f * kernel_.H;
    float dt = limits_.dtMax;
    const char* bound = "dt_max";
    auto take = [&](float limit, const char* name) {
        if (limit < dt) dt = limit, bound = name;
    };
    take(limits_.cfl * h / (maxSignalSpeed_ + vmax), "cfl");
    if (amax > 0.0f) take(limits_.forceFactor * std::sqrt(h / amax), "force");
    for (const auto& m : modules_) {
        const Module::StepBound b = m.module->maxTimeStep(ctx);
        take(b.dt, b.name);
    }
    for (std::size_t k = 0; k < rates.size(); ++k)
        if (maxima[3 + k] > 0.0f) take(rates[k].numerator / maxima[3 + k], rates[k].name);
    lastStepBound_ = bound;
    if (dt < limits_.dtMin)
        fail("the time step collapsed to " + formatNumber(dt) + " s (floor simulation.dt_min = " +
             formatNumber(limits_.dtMin) + " s); largest speed " + formatNumber(vmax) + " m/s, largest acceleration " +
             formatNumber(amax) + " m/s^2, " + describeWorst("acceleration", accel_));
    return dt;
}

std::string Simulation::describeWorst(const char* quantity, const DeviceArray<float>& norms) const {
    const int n = particles_.size();
    std::vector<float> values(static_cast<std::size_t>(n));
    copyDeviceToHost(backend_, values.data(), norms.data(), values.size() * sizeof(float));
    std::size_t worst = 0;
    for (std::size_t i = 1; i < values.size(); ++i)
        if (!(values[i] <= values[worst])) worst = i;  // inf and NaN win
    const std::vector<float> x = particles_.downloadFloats(field::position);
    const std::vector<float> rho = particles_.downloadFloats(field::density);
    const std::vector<float> p = particles_.downloadFloats(field::pressure);
    const std::vector<uint32_t> ids = particles_.downloadWords(field::id);
    const std::vector<uint32_t> material = particles_.downloadWords(field::material);
    std::ostringstream os;
    os << quantity << " " << values[worst] << " at particle id " << ids[worst] << " (material " << material[worst]
       << ") at (" << x[3 * worst] << ", " << x[3 * worst + 1] << ", " << x[3 * worst + 2] << ") m, density "
       << rho[worst] << " kg/m^3, pressure " << p[worst] << " Pa";
    return os.str();
}

void Simulation::step(float dt) {
    const int n = particles_.size();
    Vec3* v = particles_.get<Vec3>(field::velocity);
    const Vec3* a = particles_.get<Vec3>(field::acceleration);
    Vec3* x = particles_.get<Vec3>(field::position);
    const BoundaryView boundary = context(dt).boundary;
    const float wallSpacing = boundary.count > 0 ? particleSpacing_ : 0.0f;
    parallelFor(backend_, "kick_drift", n, MM_DEVICE_LAMBDA(int i) {
        halfKick(i, v, a, dt);
        drift(i, x, v, dt);
        if (wallSpacing > 0.0f) keepOutOfWalls(i, x, v, boundary, wallSpacing);
    });
    grid_.sortAndBuild(particles_);
    StepContext ctx = context(dt);
    computeRatesAndForces(ctx);
    Vec3* v2 = particles_.get<Vec3>(field::velocity);
    const Vec3* a2 = particles_.get<Vec3>(field::acceleration);
    parallelFor(backend_, "kick", n, MM_DEVICE_LAMBDA(int i) { halfKick(i, v2, a2, dt); });
    for (auto& m : modules_) m.module->endStep(ctx);
    // The diffusion limits are the materials' constants: no device round trip.
    float diffusionStep = std::numeric_limits<float>::infinity();
    for (const auto& m : modules_) diffusionStep = std::min(diffusionStep, m.module->maxDiffusionStep(ctx));
    const int substeps = diffusionStep < dt ? int(std::ceil(dt / diffusionStep)) : 1;
    for (int k = 0; k < substeps; ++k)
        for (auto& m : modules_) m.module->diffuse(ctx, dt / float(substeps));

    time_ += dt;
    stats_.dtMin = stats_.steps == 0 ? dt : std::min(stats_.dtMin, double(dt));
    stats_.dtMax = std::max(stats_.dtMax, double(dt));
    stats_.dtSum += dt;
    ++stats_.steps;
}

bool Simulation::advanceTo(double t, const volatile int* stop) {
    while (time_ < t) {
        const double remaining = t - time_;
        double dt = chooseTimeStep();
        ++stepBounds_[lastStepBound_];
        // Land on t exactly: take the remainder when it fits, and split the last two steps
        // evenly rather than leave a sliver of a step at the end.
        const bool last = remaining <= dt * (1.0 + 1e-6);
        if (last)
            dt = remaining;
        else if (remaining < 2.0 * dt)
            dt = 0.5 * remaining;
        step(float(dt));
        if (last) time_ = t;  // no rounding drift between frames
        if (stop && *stop && time_ < t) return false;
    }
    // Once a frame, not every step: a resume from a mid-frame checkpoint then removes exactly
    // what the uninterrupted run removed.
    removeParticlesOutside();
    return true;
}

void Simulation::removeParticlesOutside() {
    if (!hasKeepBox_) return;
    const int n = particles_.size();
    const int out = grid_.moveOutsideToEnd(particles_, keepLower_, keepUpper_);
    if (out == 0) return;
    const std::vector<float> mass = particles_.downloadFloats(field::mass);
    for (int i = n - out; i < n; ++i) stats_.removedMass += mass[std::size_t(i)];
    stats_.removed += out;
    particles_.resize(n - out);
}

namespace {
std::map<std::string, std::vector<uint32_t>> fieldsOf(const ParticleStore& store) {
    std::map<std::string, std::vector<uint32_t>> out;
    for (const std::string& name : store.stateFieldNames()) out[name] = store.downloadWords(name);
    return out;
}

void restoreFields(ParticleStore& store, int count, const std::map<std::string, std::vector<uint32_t>>& fields,
                   const char* what) {
    if (fields.size() != store.stateFieldNames().size())
        throw Error(ErrorKind::SolverFailure, std::string("the saved state's ") + what + " fields are not this scene's");
    store.resize(count);
    for (const auto& [name, words] : fields) {
        if (!store.has(name) || words.size() != std::size_t(count) * std::size_t(store.spec(name).components))
            throw Error(ErrorKind::SolverFailure, std::string("the saved state's ") + what + " field '" + name +
                                                     "' does not fit this scene");
        store.uploadWords(name, words);
    }
}
}  // namespace

SimulationState Simulation::saveState() const {
    SimulationState s;
    s.time = time_;
    s.stats = stats_;
    s.particleCount = particles_.size();
    s.boundaryCount = boundary_.size();
    s.particles = fieldsOf(particles_);
    s.boundary = fieldsOf(boundary_);
    return s;
}

void Simulation::restoreState(const SimulationState& s) {
    restoreFields(particles_, s.particleCount, s.particles, "particle");
    restoreFields(boundary_, s.boundaryCount, s.boundary, "boundary");
    time_ = s.time;
    stats_ = s.stats;
}

}  // namespace mmsim
