#include "core/sim/plant_factory.hpp"

#include "core/common/error.hpp"
#include "core/sim/model_plant.hpp"

namespace fivebar {

std::unique_ptr<Plant> makePlant(const ParamSet& p, const std::string& type) {
  PlantSettings s;
  s.T_el = p.plant.T_el;
  s.substeps = p.plant.substeps;
  FiveBar robot(plantRobot(p));
  if (type == "ideal") return std::make_unique<IdealPlant>(std::move(robot), s);
  if (type == "model") return std::make_unique<ModelPlant>(std::move(robot), s);
  throw ParamError("plant.type", "ideal, model or bullet", "\"" + type + "\"");
}

}  // namespace fivebar
