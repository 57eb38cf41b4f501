#pragma once
// Every module mmsim has, as registered in modules/modules.def.
#include <string>
#include <vector>

#include "solver/module.h"

namespace mmsim {

const std::vector<ModuleSpec>& registeredModules();

/// The registered module of that name; throws std::out_of_range for an unknown name.
const ModuleSpec& moduleSpec(const std::string& name);

/// The material kinds the registered modules bring, in registration order.
std::vector<std::string> materialKinds();

}  // namespace mmsim
