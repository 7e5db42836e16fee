#include "core/sim/plant_factory.hpp"

#include "core/common/error.hpp"
#include "core/sim/bullet_plant.hpp"
#include "core/sim/model_plant.hpp"

namespace fivebar {

std::unique_ptr<Plant> makePlant(const ParamSet& p, PlantType type) {
  PlantSettings s;
  s.T_el = p.plant.T_el;
  s.substeps = p.plant.substeps;
  if (type == PlantType::Bullet) {
    // The Bullet plant applies the mismatch itself (masses, payload, friction) to the nominal
    // robot. Ten Gauss-Seidel sweeps (with the early stop) keep the loop closed to ~1e-8 m at
    // 4 kHz at about half the cost of the plant's exact default (see BulletSettings).
    const MismatchParams& m = p.plant.mismatch;
    BulletSettings b;
    b.payload = m.payload;
    b.crank_mass_error = m.crank_mass_scale - 1;
    b.rod_mass_error = m.rod_mass_scale - 1;
    b.rotor_inertia_error = m.rotor_inertia_scale - 1;
    b.motor_viscous = m.viscous_active;
    b.motor_coulomb = m.coulomb_active;
    b.passive_viscous = m.viscous_passive;
    b.passive_coulomb = m.coulomb_passive;
    b.solver_iterations = 10;
    // Bullet integrates by semi-implicit Euler (first order): two Bullet steps per sub-step halve
    // its error against RK4; at 4 kHz that brings the closed-loop lateral error of the linear
    // controller on the paper scenario from 17 um to 9 um (measured), well below the distortion
    // the anti-windup modes are compared by.
    PlantSettings sb = s;
    sb.substeps = 2 * s.substeps;
    return std::make_unique<BulletPlant>(FiveBar(p.robot), sb, b);
  }
  // ideal and model: the mismatch in masses and payload (friction is the Bullet plant's).
  FiveBar robot(plantRobot(p));
  if (type == PlantType::Ideal) return std::make_unique<IdealPlant>(std::move(robot), s);
  return std::make_unique<ModelPlant>(std::move(robot), s);
}

}  // namespace fivebar
