#include "modules/registry.h"

#include <stdexcept>

namespace mmsim {

#define MMSIM_MODULE(specFunction) ModuleSpec specFunction();
#include "modules/modules.def"
#undef MMSIM_MODULE

const std::vector<ModuleSpec>& registeredModules() {
#define MMSIM_MODULE(specFunction) specFunction(),
    static const std::vector<ModuleSpec> modules = {
#include "modules/modules.def"
    };
#undef MMSIM_MODULE
    return modules;
}

const ModuleSpec& moduleSpec(const std::string& name) {
    for (const ModuleSpec& m : registeredModules())
        if (m.name == name) return m;
    throw std::out_of_range("no module named '" + name + "'");
}

std::vector<std::string> materialKinds() {
    std::vector<std::string> kinds;
    for (const ModuleSpec& m : registeredModules()) kinds.insert(kinds.end(), m.kinds.begin(), m.kinds.end());
    return kinds;
}

}  // namespace mmsim
