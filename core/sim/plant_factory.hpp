#pragma once
#include <memory>
#include <string>

#include "core/io/param_set.hpp"
#include "core/sim/plant.hpp"

namespace fivebar {
std::unique_ptr<Plant> makePlant(const ParamSet& p, const std::string& type);
}
