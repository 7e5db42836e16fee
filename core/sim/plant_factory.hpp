#pragma once
// The plant of a parameter set: ideal (eq. 10), model (eq. 5a) or Bullet; its robot is the
// nominal one with plant.mismatch applied.
#include <memory>
#include <string>

#include "core/params/param_set.hpp"
#include "core/sim/plant.hpp"

namespace fivebar {

std::unique_ptr<Plant> makePlant(const ParamSet& p, PlantType type);

}  // namespace fivebar
