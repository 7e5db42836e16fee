// The closed loop hands the model plant's kinematics to the controller when both have the
// same geometry (one direct kinematics less per sample): the run must be bit for bit the one
// where the controller computes them itself.
#include <gtest/gtest.h>

#include "core/control/controller.hpp"
#include "core/control/trajectory.hpp"
#include "core/params/param_set.hpp"
#include "core/sim/plant_factory.hpp"
#include "core/sim/simulator.hpp"

namespace fivebar {
namespace {

TEST(SharedKinematics, TheRunIsIdenticalToTheControllersOwnKinematics) {
  const ParamSet p;  // awca on the paper scenario, model plant
  Simulation sim(p);
  sim.run();
  const Trace& tr = sim.trace();
  ASSERT_GT(tr.size(), 4000u);

  // The same loop by hand, the controller computing its own kinematics.
  auto plant = makePlant(p, PlantType::Model);
  ASSERT_NE(plant->kinematicsFor(Controller(p).model().params()), nullptr)
      << "the geometries are equal";
  Controller ctrl(p);
  const Trajectory traj = Trajectory::fromScenario(p.scenario);
  plant->reset(traj.eval(0).x);
  for (size_t n = 0; n < tr.size(); ++n) {
    const Reference ref = traj.eval(static_cast<double>(n) * p.controller.Ts);
    const PlantOutput& po = plant->output();
    const ControllerOutput co = ctrl.step(ref, po.q, po.qd);
    ASSERT_EQ(tr.rows[n][kX], po.x.x()) << "row " << n;
    ASSERT_EQ(tr.rows[n][kY], po.x.y()) << "row " << n;
    ASSERT_EQ(tr.rows[n][kTau1], co.tau.x()) << "row " << n;
    ASSERT_EQ(tr.rows[n][kTau2], co.tau.y()) << "row " << n;
    ASSERT_EQ(tr.rows[n][kUx], co.u.x()) << "row " << n;
    plant->step({co.v, co.tau}, p.controller.Ts);
  }
}

TEST(SharedKinematics, NotSharedWhenTheGeometryDiffers) {
  ParamSet p;
  auto plant = makePlant(p, PlantType::Model);
  RobotParams other = p.robot;
  other.rod[1] += 1e-3;
  EXPECT_EQ(plant->kinematicsFor(other), nullptr);
  other = p.robot;
  other.masses.front().m *= 2;  // masses do not change the kinematics
  EXPECT_NE(plant->kinematicsFor(other), nullptr);
  EXPECT_EQ(makePlant(p, PlantType::Ideal)->kinematicsFor(p.robot), nullptr);
}

}  // namespace
}  // namespace fivebar
