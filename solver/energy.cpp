#include "solver/energy.h"

namespace mmsim {

Energy measureEnergy(const ParticleStore& p, Vec3 gravity, const std::vector<float>& shearModulus) {
    const std::vector<float> x = p.downloadFloats(field::position), v = p.downloadFloats(field::velocity),
                             m = p.downloadFloats(field::mass), rho = p.downloadFloats(field::density);
    // The stress is the solid module's field (six components: xx yy zz xy yz xz); a scene
    // without solids has none.
    const bool solids = p.has("stress");
    const std::vector<float> s = solids ? p.downloadFloats("stress") : std::vector<float>();
    const std::vector<uint32_t> material = p.downloadWords(field::material);
    Energy e;
    for (std::size_t i = 0; i < m.size(); ++i) {
        const double vx = v[3 * i], vy = v[3 * i + 1], vz = v[3 * i + 2];
        e.kinetic += 0.5 * m[i] * (vx * vx + vy * vy + vz * vz);
        e.gravitational -= m[i] * (gravity.x * x[3 * i] + gravity.y * x[3 * i + 1] + gravity.z * x[3 * i + 2]);
        const double G = solids ? shearModulus[material[i]] : 0.0;
        if (G > 0.0) {
            const float* t = &s[6 * i];
            const double ss = t[0] * t[0] + t[1] * t[1] + t[2] * t[2] + 2.0 * (t[3] * t[3] + t[4] * t[4] + t[5] * t[5]);
            e.elastic += m[i] / rho[i] * ss / (4.0 * G);
        }
    }
    return e;
}

}  // namespace mmsim
