// slp/path/path_spec.h — a Cartesian path as the Luh & Lin planner sees it.
//
// A path is m+1 hand poses (corners) joined by m straight segments. Each
// segment i = 1..m turns the hand by an angle theta_i about a unit axis
// rho^i fixed in hand coordinates. Limits bound the linear and angular
// velocity and acceleration of the hand; K is the blend ratio.
//
// Everything in a PathSpec is in internal units: lengths as in the file
// (the paper uses cm), times in seconds, angles in RADIANS (the reader
// converts "deg" files). Segment arrays are indexed 0..m-1 for segments
// 1..m of the paper; corner arrays 0..m.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace slp::path {

/// Thrown for bad path input. what() is one line naming the field.
class PathError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Cartesian limits (angular ones in rad/s and rad/s^2).
struct Limits {
  double linear_velocity = 0.0;       ///< K_v, length/s.
  double linear_acceleration = 0.0;   ///< K_a, length/s^2.
  double angular_velocity = 0.0;      ///< K_omega, rad/s.
  double angular_acceleration = 0.0;  ///< K_alpha, rad/s^2.
};

/// A time schedule: segment times T_1..T_m and blend half-times tau_0..tau_m.
struct Schedule {
  std::vector<double> segment_times;     ///< T, length m.
  std::vector<double> blend_half_times;  ///< tau, length m+1.
};

struct PathSpec {
  std::string name;                         ///< Free text.
  std::string angle_unit = "rad";           ///< Unit the file used.
  Limits limits;                            ///< Internal units.
  double blend_ratio = 4.0;                 ///< K (>= 2).
  std::vector<Eigen::Vector3d> positions;   ///< p^0..p^m.
  std::vector<Eigen::Vector3d> axes;        ///< rho^1..rho^m, unit length
                                            ///< (any unit vector if angle 0).
  std::vector<double> angles;               ///< theta_1..theta_m, rad, >= 0.
  /// Hand orientation at each corner, Omega^0..Omega^m. When the file gives
  /// rotations instead, Omega^0 = identity and Omega^i = Omega^{i-1} R_i.
  std::vector<Eigen::Quaterniond> orientations;
  /// Start schedule from the file, if it had "initial".
  std::optional<Schedule> initial;

  [[nodiscard]] int num_segments() const {
    return static_cast<int>(positions.size()) - 1;
  }
};

}  // namespace slp::path
