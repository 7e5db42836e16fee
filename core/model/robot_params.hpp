#pragma once
// Geometry and discrete point masses of the FIVEBAR robot (paper section II-B, Fig. 2).
// Defaults: ../shared/design/defaults.md (a carbon-fibre five-bar of the paper's class).
// SI units throughout: m, kg, kg m^2, N m, m/s^2.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace fivebar {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// The body a point mass rides on. Leg i (0 or 1) has a crank (motor A_i to elbow B_i) and a
/// rod (elbow B_i to the end effector E).
enum class Body { Crank, Rod, EndEffector };

/// One discrete point mass m at fraction s along its link (eq. 5b):
/// crank: p = A_i + s (B_i - A_i);  rod: p = B_i + s (E - B_i);  end effector: p = E.
struct PointMass {
  std::string name;
  Body body = Body::EndEffector;
  int leg = 0;     ///< 0 or 1 (ignored for the end effector)
  double s = 1.0;  ///< fraction along the link, in [0, 1]
  double m = 0.0;  ///< kg
};

struct RobotParams {
  std::array<Vec2, 2> A{Vec2(-0.10, 0.0), Vec2(0.10, 0.0)};  ///< motor axes A_1, A_2 (m)
  std::array<double, 2> crank{0.25, 0.25};                   ///< proximal links l_1 (m)
  std::array<double, 2> rod{0.35, 0.35};                     ///< distal links l_2 (m)
  /// Working mode of each leg: q_i = phi_i + sigma_i alpha_i (see inverse kinematics).
  /// +1 for leg 0 and -1 for leg 1 put both elbows outward.
  std::array<int, 2> working_mode{+1, -1};
  /// Assembly mode: +1 puts E on the left of B_0 -> B_1 (above the base for outward elbows).
  int assembly_mode = +1;
  std::vector<PointMass> masses = defaultMasses();
  double I_m = 5e-4;                      ///< rotor inertia of each motor (kg m^2)
  std::array<double, 2> tau_max{20, 20};  ///< torque limit of each motor (N m)
  Vec2 gravity{0.0, 0.0};                 ///< gravitational acceleration (m/s^2), in the plane
  /// Singularity margins: |sin| of the crank-rod angle (leg stretched or folded, type 1) and of
  /// the rod-rod angle (rods aligned, type 2) below which a pose is refused.
  double min_leg_sin = 0.05;
  double min_rod_sin = 0.05;

  static std::vector<PointMass> defaultMasses() {
    return {
        {"elbow0", Body::Crank, 0, 1.0, 0.20},     {"elbow1", Body::Crank, 1, 1.0, 0.20},
        {"rod0_B", Body::Rod, 0, 0.0, 0.075},      {"rod0_E", Body::Rod, 0, 1.0, 0.075},
        {"rod1_B", Body::Rod, 1, 0.0, 0.075},      {"rod1_E", Body::Rod, 1, 1.0, 0.075},
        {"tool", Body::EndEffector, 0, 1.0, 0.20},
    };
  }
};

}  // namespace fivebar
