#pragma once
// Particles held still: clamps and supports that belong to a body (the root of a cantilever)
// and so must carry its stress, which boundary particles do not. A held particle starts at
// rest and its acceleration is zeroed after every force evaluation, so the leapfrog kicks and
// drift leave it where it is. On only in scenes with a fixed source.
#include "solver/module.h"

namespace mmsim {

namespace field {
inline const char* const fixed = "fixed";
}

class FixedModule : public Module {
public:
    void addForces(StepContext& ctx) override;
};

}  // namespace mmsim
