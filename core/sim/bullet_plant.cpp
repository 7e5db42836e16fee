#include "core/sim/bullet_plant.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

namespace fivebar {
namespace {

static_assert(sizeof(btScalar) == sizeof(double),
              "the Bullet plant needs Bullet's double-precision build (bullet-float64)");

// Link indices in the multibody: leg i is the chain crank (2i) -> rod (2i + 1).
constexpr int crankLink(int leg) {
  return 2 * leg;
}
constexpr int rodLink(int leg) {
  return 2 * leg + 1;
}

// Bullet's articulated-body algorithm divides by each leaf link's inertia about its joint, so a
// link needs some mass: a link that carries none (possible only with custom point masses) gets
// kMinLinkMass at its middle. The default robot's links all carry mass.
constexpr double kMinLinkMass = 1e-6;  // kg
// The bodies need a full diagonal inertia tensor, but every joint turns about z and every link
// moves in the x-y plane, so the inertias about x and y never enter the dynamics: any positive
// value gives the same motion.
constexpr double kOutOfPlaneInertia = 1e-6;  // kg m^2
// Colliders exist only so that Bullet's island manager keeps the loop-closure constraint: Bullet
// 3.24 files a multibody constraint under the island of its links' colliders and silently drops
// it when they have none. Every link gets one; they collide with nothing (filter mask 0).
constexpr double kColliderRadius = 0.005;  // m
// Bullet clamps every joint rate to m_maxCoordinateVelocity (default 100 rad/s) and every
// constraint impulse to m_maxAppliedImpulse (default 100 N s): both far above what the robot
// reaches, set higher still so that neither can bind.
constexpr double kMaxJointRate = 1e4;  // rad/s
constexpr double kMaxImpulse = 1e9;    // N s

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// Inertial properties of one link, aggregated from point masses on it.
struct LinkInertia {
  double mass = 0;  ///< kg
  double com = 0;   ///< centre of mass: distance from the link's joint along the link (m)
  double izz = 0;   ///< inertia about the centre of mass, about z (kg m^2)
};

/// Point masses (a_j, m_j), a_j the distance from the joint along a link of length `length`, as
/// one rigid body: mass m = sum m_j, centre of mass c = sum m_j a_j / m, inertia about c
/// sum m_j (a_j - c)^2 plus `extra_izz` (the rotor on a crank). The masses lie on the link's
/// axis (eq. 5b), so this is the whole planar inertia.
LinkInertia aggregate(std::vector<std::pair<double, double>> points, double extra_izz,
                      double length) {
  double m = 0;
  for (const auto& [a, mj] : points) m += mj;
  if (m < kMinLinkMass) {
    points.emplace_back(0.5 * length, kMinLinkMass - m);
    m = kMinLinkMass;
  }
  LinkInertia L;
  L.mass = m;
  for (const auto& [a, mj] : points) L.com += mj * a;
  L.com /= m;
  for (const auto& [a, mj] : points) L.izz += mj * (a - L.com) * (a - L.com);
  L.izz += extra_izz;
  return L;
}

/// Friction torque of one joint at rate v: viscous plus tanh-smoothed Coulomb.
double frictionTorque(double v, double viscous, double coulomb, double v_eps) {
  return -viscous * v - coulomb * std::tanh(v / v_eps);
}

void requireNonNegative(double v, const char* field) {
  if (!(std::isfinite(v) && v >= 0)) throw ParamError(field, ">= 0 and finite", fmt(v));
}

void requireRelativeError(double v, const char* field) {
  if (!(std::isfinite(v) && v > -1))
    throw ParamError(field, "> -1 and finite (relative error: real = (1 + error) nominal)", fmt(v));
}

}  // namespace

void BulletSettings::validate() const {
  requireNonNegative(motor_viscous, "bullet.motor_viscous");
  requireNonNegative(motor_coulomb, "bullet.motor_coulomb");
  requireNonNegative(passive_viscous, "bullet.passive_viscous");
  requireNonNegative(passive_coulomb, "bullet.passive_coulomb");
  if (!(std::isfinite(coulomb_velocity) && coulomb_velocity > 0))
    throw ParamError("bullet.coulomb_velocity", "> 0 and finite", fmt(coulomb_velocity));
  requireNonNegative(payload, "bullet.payload");
  requireRelativeError(crank_mass_error, "bullet.crank_mass_error");
  requireRelativeError(rod_mass_error, "bullet.rod_mass_error");
  requireRelativeError(rotor_inertia_error, "bullet.rotor_inertia_error");
  if (solver_iterations < 1)
    throw ParamError("bullet.solver_iterations", ">= 1", std::to_string(solver_iterations));
  requireNonNegative(solver_tolerance, "bullet.solver_tolerance");
  if (!(erp >= 0 && erp <= 1)) throw ParamError("bullet.erp", "in [0, 1]", fmt(erp));
}

// ---- the Bullet world --------------------------------------------------------------------------

/// The Bullet objects. Members are declared in construction order; the destructor takes the
/// objects out of the world before the world, the solver and the collision parts go.
struct BulletPlant::Bodies {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btSphereShape shape{kColliderRadius};
  std::unique_ptr<btMultiBody> mb;
  std::array<std::unique_ptr<btMultiBodyLinkCollider>, 4> colliders;
  std::unique_ptr<btMultiBodyPoint2Point> loop;
  std::array<LinkInertia, 4> links;  // indexed like the multibody's links
  std::array<double, 2> l1{}, l2{};
  // Scratch arrays of btMultiBody::forwardKinematics / updateCollisionObjectWorldTransforms.
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  ~Bodies() {
    if (loop) world.removeMultiBodyConstraint(loop.get());
    for (auto& c : colliders)
      if (c) world.removeCollisionObject(c.get());
    if (mb) world.removeMultiBody(mb.get());
  }

  /// World position of a point at distance `along` from link's joint, on the link's axis.
  Vec2 pointOnLink(int link, double along) const {
    const btVector3 p = mb->localPosToWorld(link, btVector3(along - links[link].com, 0, 0));
    return Vec2(p.x(), p.y());
  }
  Vec2 rodTip(int leg) const { return pointOnLink(rodLink(leg), l2[leg]); }
  double gap() const { return (rodTip(0) - rodTip(1)).norm(); }
  void updateFrames() {
    mb->forwardKinematics(scratch_q, scratch_m);
    mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  }
};

BulletPlant::BulletPlant(FiveBar robot, PlantSettings settings, BulletSettings bullet)
    : robot_(std::move(robot)), set_(settings), bset_(bullet), b_(std::make_unique<Bodies>()) {
  if (!(std::isfinite(set_.T_el) && set_.T_el >= 0))
    throw ParamError("plant.T_el", ">= 0 and finite", fmt(set_.T_el));
  if (set_.substeps < 1) throw ParamError("plant.substeps", ">= 1", std::to_string(set_.substeps));
  bset_.validate();

  const RobotParams& p = robot_.params();
  Bodies& b = *b_;
  b.l1 = p.crank;
  b.l2 = p.rod;

  // The real point masses along each link (eq. 5b): crank p = A_i + s (B_i - A_i), rod
  // p = B_i + s (E - B_i); the tool and the payload ride on the tip of rod 0.
  std::array<std::vector<std::pair<double, double>>, 2> crank_pts, rod_pts;
  for (const PointMass& pm : p.masses) {
    switch (pm.body) {
      case Body::Crank:
        crank_pts[pm.leg].emplace_back(pm.s * p.crank[pm.leg], (1 + bset_.crank_mass_error) * pm.m);
        break;
      case Body::Rod:
        rod_pts[pm.leg].emplace_back(pm.s * p.rod[pm.leg], (1 + bset_.rod_mass_error) * pm.m);
        break;
      case Body::EndEffector:
        rod_pts[0].emplace_back(p.rod[0], pm.m);
        break;
    }
  }
  if (bset_.payload > 0) rod_pts[0].emplace_back(p.rod[0], bset_.payload);
  // The rotor turns with the crank about A_i: adding I_m to the crank's inertia about its centre
  // of mass adds I_m to its inertia about A_i (parallel-axis theorem), as diag(I_m) in eq. (5b).
  const double I_m = (1 + bset_.rotor_inertia_error) * p.I_m;
  for (int i = 0; i < 2; ++i) {
    b.links[crankLink(i)] = aggregate(crank_pts[i], I_m, p.crank[i]);
    b.links[rodLink(i)] = aggregate(rod_pts[i], 0, p.rod[i]);
  }

  // A fixed base at the world origin (its mass and inertia never enter), two branches.
  b.mb = std::make_unique<btMultiBody>(4, 1.0, btVector3(1, 1, 1), /*fixedBase=*/true,
                                       /*canSleep=*/false);
  b.mb->setBasePos(btVector3(0, 0, 0));
  b.mb->setWorldToBaseRot(btQuaternion::getIdentity());
  const btVector3 z(0, 0, 1);
  for (int i = 0; i < 2; ++i) {
    const LinkInertia& c = b.links[crankLink(i)];
    const LinkInertia& r = b.links[rodLink(i)];
    // Link frames sit at the centre of mass with x along the link; at joint angle 0 a link is
    // parallel to its parent, so the crank's joint angle is q_i and the rod's is theta_i - q_i.
    b.mb->setupRevolute(crankLink(i), c.mass,
                        btVector3(kOutOfPlaneInertia, kOutOfPlaneInertia, c.izz), -1,
                        btQuaternion::getIdentity(), z, btVector3(p.A[i].x(), p.A[i].y(), 0),
                        btVector3(c.com, 0, 0), true);
    b.mb->setupRevolute(rodLink(i), r.mass,
                        btVector3(kOutOfPlaneInertia, kOutOfPlaneInertia, r.izz), crankLink(i),
                        btQuaternion::getIdentity(), z, btVector3(p.crank[i] - c.com, 0, 0),
                        btVector3(r.com, 0, 0), true);
  }
  b.mb->finalizeMultiDof();
  b.mb->setLinearDamping(0);  // Bullet's default 0.04 would be a friction we do not model
  b.mb->setAngularDamping(0);
  b.mb->setMaxCoordinateVelocity(kMaxJointRate);
  b.mb->useRK4Integration(false);
  b.mb->setHasSelfCollision(false);
  b.mb->setCanSleep(false);
  b.world.addMultiBody(b.mb.get());

  for (int l = 0; l < 4; ++l) {
    auto& col = b.colliders[l];
    col = std::make_unique<btMultiBodyLinkCollider>(b.mb.get(), l);
    col->setCollisionShape(&b.shape);
    col->setActivationState(DISABLE_DEACTIVATION);
    b.world.addCollisionObject(col.get(), btBroadphaseProxy::DefaultFilter, /*mask=*/0);
    b.mb->getLink(l).m_collider = col.get();
  }

  // The loop closure at E: the tip of rod 0 coincides with the tip of rod 1 (pivots in the link
  // frames, i.e. relative to each rod's centre of mass).
  b.loop =
      std::make_unique<btMultiBodyPoint2Point>(b.mb.get(), rodLink(0), b.mb.get(), rodLink(1),
                                               btVector3(p.rod[0] - b.links[rodLink(0)].com, 0, 0),
                                               btVector3(p.rod[1] - b.links[rodLink(1)].com, 0, 0));
  b.loop->setMaxAppliedImpulse(kMaxImpulse);
  b.world.addMultiBodyConstraint(b.loop.get());

  b.world.setGravity(btVector3(p.gravity.x(), p.gravity.y(), 0));
  btContactSolverInfo& info = b.world.getSolverInfo();
  info.m_numIterations = bset_.solver_iterations;
  // Gauss-Seidel stops early once a sweep changes the impulses by less than the tolerance
  // (Bullet compares the sum of their squares with this threshold).
  info.m_leastSquaresResidualThreshold = bset_.solver_tolerance * bset_.solver_tolerance;
  info.m_erp = bset_.erp;  // multibody constraints take their position correction from m_erp
  info.m_globalCfm = 0;
  info.m_splitImpulse = false;

  // Until reset: at rest above the middle of the motor axes, if the robot reaches that pose.
  Vec2 q0;
  const Vec2 E0 = 0.5 * (p.A[0] + p.A[1]) + Vec2(0.0, 0.5 * (p.crank[0] + p.rod[0]));
  Kinematics k0;
  if (robot_.tryInverse(E0, q0) && robot_.kinematics(q0, k0)) {
    setState(q0, Vec2::Zero(), Vec2::Zero());
  } else {
    out_.ok = false;
    out_.error = "bullet plant: no initial pose, call reset(E) first";
  }
}

BulletPlant::~BulletPlant() = default;

void BulletPlant::reset(const Vec2& E) {
  setState(robot_.inverse(E), Vec2::Zero(), Vec2::Zero());
}

void BulletPlant::setState(const Vec2& q, const Vec2& qd, const Vec2& tau) {
  const Vec2 theta = robot_.passiveAngles(q);  // throws when the rods cannot meet
  Kinematics k;
  if (!robot_.kinematics(q, k))
    throw KinematicsError(KinematicsError::Kind::RodsAligned,
                          "bullet plant: singular configuration, no passive joint rates at q = (" +
                              fmt(q[0]) + ", " + fmt(q[1]) + ") rad");
  Bodies& b = *b_;
  for (int i = 0; i < 2; ++i) {
    const double thetad = (robot_.passiveJacobian(k, i) * qd)(0);
    b.mb->setJointPos(crankLink(i), q[i]);
    b.mb->setJointVel(crankLink(i), qd[i]);
    b.mb->setJointPos(rodLink(i), std::remainder(theta[i] - q[i], 2 * std::numbers::pi));
    b.mb->setJointVel(rodLink(i), thetad - qd[i]);
  }
  b.mb->clearForcesAndTorques();
  b.updateFrames();
  tau_ = tau;
  out_ = PlantOutput{};
  updateOutput(b.gap());
}

Vec2 BulletPlant::passiveAngles() const {
  return Vec2(b_->mb->getJointPos(rodLink(0)), b_->mb->getJointPos(rodLink(1)));
}

Vec2 BulletPlant::passiveRates() const {
  return Vec2(b_->mb->getJointVel(rodLink(0)), b_->mb->getJointVel(rodLink(1)));
}

void BulletPlant::step(const PlantCommand& cmd, double Ts) {
  if (!(std::isfinite(Ts) && Ts > 0)) throw ParamError("Ts", "> 0 and finite", fmt(Ts));
  if (!out_.ok) return;
  Bodies& b = *b_;
  btMultiBody& mb = *b.mb;
  const int n = set_.substeps;
  const double h = Ts / n;
  // Inverter: T_el taud = sat(tau_cmd, tau_max) - tau, the limit at its input (as ModelPlant).
  // Over one Bullet step with the command held it is solved exactly: tau(t) relaxes towards tc
  // with e^(-t/T_el). The body gets the mean torque over the step (the exact impulse), and the
  // state moves to the value at the end of the step.
  const auto& tmax = robot_.params().tau_max;
  const Vec2 tc(std::clamp(cmd.tau[0], -tmax[0], tmax[0]),
                std::clamp(cmd.tau[1], -tmax[1], tmax[1]));
  const double T = set_.T_el;
  const double decay = T > 0 ? std::exp(-h / T) : 0.0;
  const double mean_weight = T > 0 ? T / h * (1 - decay) : 0.0;  // mean of e^(-t/T) over h
  const double v_eps = bset_.coulomb_velocity;
  double max_gap = 0;
  for (int s = 0; s < n; ++s) {
    const Vec2 tau_mean = tc + mean_weight * (tau_ - tc);
    tau_ = tc + decay * (tau_ - tc);
    // Bullet clears the joint torques after each step; clear them here too, so that only what
    // is added below acts (gravity is added by the world inside stepSimulation).
    mb.clearForcesAndTorques();
    for (int i = 0; i < 2; ++i) {
      const double qd = mb.getJointVel(crankLink(i));
      const double pd = mb.getJointVel(rodLink(i));
      mb.addJointTorque(crankLink(i), tau_mean[i] + frictionTorque(qd, bset_.motor_viscous,
                                                                   bset_.motor_coulomb, v_eps));
      mb.addJointTorque(rodLink(i),
                        frictionTorque(pd, bset_.passive_viscous, bset_.passive_coulomb, v_eps));
    }
    // One fixed step of h (maxSubSteps = 0: no interpolation, no accumulator).
    b.world.stepSimulation(h, 0, h);
    const double gap = b.gap();
    max_gap = std::max(max_gap, std::isfinite(gap) ? gap : std::numeric_limits<double>::infinity());
    if (!(max_gap <= kBulletMaxLoopGap)) break;
  }
  updateOutput(max_gap);
}

void BulletPlant::updateOutput(double gap) {
  const Bodies& b = *b_;
  const btMultiBody& mb = *b.mb;
  out_.tau = tau_;
  out_.loop_gap = gap;
  for (int i = 0; i < 2; ++i) {
    out_.q[i] = mb.getJointPos(crankLink(i));
    out_.qd[i] = mb.getJointVel(crankLink(i));
  }
  // The end effector: the tip of rod 0 (where the tool mass sits), its velocity from the link
  // frames and the joint rates: v_E = w_c x (B_0 - A_0) + w_r x (E - B_0), w_c = qd_0, w_r = qd_0
  // plus the elbow's rate (planar cross product w x r = w (-r_y, r_x)).
  const Vec2 A0 = b.pointOnLink(crankLink(0), 0);
  const Vec2 B0 = b.pointOnLink(rodLink(0), 0);
  const Vec2 E = b.rodTip(0);
  const double w_c = mb.getJointVel(crankLink(0));
  const double w_r = w_c + mb.getJointVel(rodLink(0));
  const auto cross = [](double w, const Vec2& r) { return Vec2(-w * r.y(), w * r.x()); };
  out_.x = E;
  out_.xd = cross(w_c, B0 - A0) + cross(w_r, E - B0);
  if (!std::isfinite(out_.q.sum() + out_.qd.sum() + out_.x.sum() + out_.xd.sum())) {
    out_.ok = false;
    out_.error = "bullet plant: the state is no longer finite";
  } else if (!(gap <= kBulletMaxLoopGap)) {
    out_.ok = false;
    out_.error = "bullet plant: the kinematic loop came apart at E: rod tips " + fmt(gap) +
                 " m apart, limit " + fmt(kBulletMaxLoopGap) + " m";
  }
}

}  // namespace fivebar
