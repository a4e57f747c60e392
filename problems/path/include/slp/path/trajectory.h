// slp/path/trajectory.h — the hand motion a Luh & Lin schedule produces.
//
// Given a PathSpec and a Schedule (segment times T_1..T_m, blend half-times
// tau_0..tau_m), Trajectory reconstructs the motion of the paper: constant
// linear and angular velocity in the middle of each segment, constant linear
// and angular acceleration over each blend of 2 tau_j seconds centred on the
// nominal corner time c_j = tau_0 + T_1 + ... + T_j, rest before t = 0 and
// after ET = tau_0 + sum T + tau_m. Use it to sample a schedule for output
// (CSV, plots) and, through CheckLimits, to verify an optimiser's answer
// against the limits from the kinematics alone: nothing here uses the NLP's
// constraint code, so a bug there cannot hide itself.
//
// Orientation: the angular velocity is given in HAND coordinates, so the
// orientation obeys dOmega/dt = Omega [omega]_x. Where omega is constant the
// rotation is exact; over a blend omega turns linearly between two axes, the
// rotations do not commute and there is no closed form, so the blend is
// integrated with a 4th-order Magnus scheme on sub-steps that each turn the
// hand, and omega, by at most 1e-3 rad (so the cost depends on the angles a
// blend turns, not on its length in seconds; unit quaternions; measured
// against a long-double RK4 reference on the paper's example: see
// tests/path/trajectory_test.cpp). The paper's model assumes the hand still
// lands on the final orientation; the report says how far it actually lands.
//
// Units are the PathSpec's internal ones (angles in radians); only the CSV
// writer converts angles, on request.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <iosfwd>
#include <vector>

#include "slp/path/path_spec.h"

namespace slp::path {

/// The hand state at one instant. Angular quantities are in hand coordinates.
struct TrajectorySample {
  double t = 0.0;                                ///< Time, s.
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();      ///< rad/s.
  Eigen::Vector3d angular_acceleration = Eigen::Vector3d::Zero();  ///< rad/s^2.
};

/// Piecewise motion of a schedule. Immutable after construction; Evaluate is
/// const and thread-safe.
///
/// Accelerations jump at breakpoints; Evaluate is right-continuous there
/// (the value of the piece that starts at t), except at t = ET, which belongs
/// to the last blend. Outside [0, ET] the hand rests at p^0 / p^m.
class Trajectory {
 public:
  /// Throws std::invalid_argument (one line naming the problem) when the
  /// schedule does not fit the spec: wrong sizes, non-finite or non-positive
  /// times, or overlapping blends (tau_{i-1} + tau_i > T_i). A zero-length
  /// constant stretch (equality) is allowed, and so is tau_j = 0 where the
  /// velocity and the angular velocity do not change at corner j (equal to
  /// 1e-12 relative): an instantaneous blend without acceleration. Also
  /// throws when the blends turn so far that integrating the orientation
  /// would take more than 1e9 sub-steps.
  Trajectory(const PathSpec& spec, const Schedule& schedule);

  [[nodiscard]] int num_segments() const { return m_; }
  /// ET = tau_0 + sum T_i + tau_m.
  [[nodiscard]] double duration() const { return duration_; }
  /// Nominal corner time c_j, j = 0..m.
  [[nodiscard]] double corner_time(int j) const { return corner_time_.at(j); }
  /// Piece start times: blend 0 start (0), blend 0 end, blend 1 start, ...,
  /// blend m start, then ET. 2m+2 entries, non-decreasing (two are equal
  /// where a segment has no constant stretch).
  [[nodiscard]] const std::vector<double>& breakpoints() const {
    return breaks_;
  }
  /// Segment velocity v^i, i = 0..m+1 (v^0 = v^{m+1} = 0).
  [[nodiscard]] const Eigen::Vector3d& segment_velocity(int i) const {
    return v_.at(i);
  }
  /// Segment angular velocity omega^i in hand coordinates, i = 0..m+1.
  [[nodiscard]] const Eigen::Vector3d& segment_angular_velocity(int i) const {
    return w_.at(i);
  }
  /// Target hand orientation Omega^j at corner j (spec.orientations, or the
  /// composition of the segment rotations from identity when absent).
  [[nodiscard]] const Eigen::Quaterniond& corner_orientation(int j) const {
    return target_.at(j);
  }

  /// The state at time t. O(log m) to find the piece; inside a blend the
  /// orientation costs a bounded number of Magnus sub-steps. Throws
  /// std::invalid_argument for non-finite t.
  [[nodiscard]] TrajectorySample Evaluate(double t) const;
  /// Position only (no orientation integration): cheap, O(log m).
  [[nodiscard]] Eigen::Vector3d Position(double t) const;

  /// Samples at t = 0, dt, 2 dt, ..., plus every breakpoint exactly and ET,
  /// in increasing time (times closer than 1e-12 ET to a breakpoint are
  /// dropped in favour of the breakpoint). Orientation is carried forward
  /// from sample to sample, so the cost is O(samples + blend sub-steps).
  /// Throws std::invalid_argument for dt <= 0, non-finite dt, or more than
  /// 50 million samples (the message gives the smallest dt that fits).
  [[nodiscard]] std::vector<TrajectorySample> Sample(double dt) const;

 private:
  // Piece k: even k = 2j is blend j, odd k = 2i-1 is the constant stretch of
  // segment i. breaks_[k] is its start time.
  [[nodiscard]] int PieceAt(double t) const;
  // State at time t in piece k, with the orientation obtained from the known
  // orientation q_from at time t_from (same piece, t_from <= t).
  [[nodiscard]] TrajectorySample EvaluateInPiece(
      int k, double t, double t_from, const Eigen::Quaterniond& q_from) const;
  [[nodiscard]] Eigen::Quaterniond Rotate(int k, double t_from, double t,
                                          const Eigen::Quaterniond& q) const;

  int m_ = 0;
  double duration_ = 0.0;
  std::vector<Eigen::Vector3d> p_;        // p^0..p^m.
  std::vector<Eigen::Vector3d> v_;        // v^0..v^{m+1}.
  std::vector<Eigen::Vector3d> w_;        // omega^0..omega^{m+1}.
  std::vector<double> tau_;               // tau_0..tau_m.
  std::vector<double> corner_time_;       // c_0..c_m.
  std::vector<double> breaks_;            // 2m+1 piece start times + ET.
  std::vector<Eigen::Quaterniond> q_start_;  // Orientation at each piece start
                                             // (2m+1 pieces) and at ET.
  std::vector<Eigen::Quaterniond> target_;   // Omega^0..Omega^m.
};

/// Angle (rad, in [0, pi]) of the rotation taking a to b.
[[nodiscard]] double AngleBetween(const Eigen::Quaterniond& a,
                                  const Eigen::Quaterniond& b);

/// The schedule's motion measured against the spec's limits.
struct LimitReport {
  /// Largest |v|/K_v, |a|/K_a, |omega|/K_omega, |alpha|/K_alpha over the
  /// motion. A limit <= 0 counts as "must be zero": ratio 0 if the quantity
  /// is zero, +inf otherwise. An infinite limit gives ratio 0.
  double max_linear_velocity_ratio = 0.0;
  double max_linear_acceleration_ratio = 0.0;
  double max_angular_velocity_ratio = 0.0;
  double max_angular_acceleration_ratio = 0.0;
  /// Earliest time at which each of the four ratios above is attained, in
  /// the same order.
  std::array<double, 4> worst_time{};
  /// The largest values themselves (internal units, rad for angles).
  double max_linear_velocity = 0.0;
  double max_linear_acceleration = 0.0;
  double max_angular_velocity = 0.0;
  double max_angular_acceleration = 0.0;

  /// Paper formula |v^{j+1} - v^j| tau_j / 4, j = 0..m. At the end corners
  /// (j = 0, m) it is the lag behind the nominal constant-velocity motion;
  /// the hand itself starts / stops exactly on the corner there.
  std::vector<double> corner_deviation;
  /// Measured min over blend j of |p(t) - p^j|. Equals the formula for a
  /// symmetric corner (|v^j| = |v^{j+1}|), is below it otherwise, and is 0
  /// at the end corners.
  std::vector<double> corner_deviation_measured;
  /// Same formula for orientation: |omega^{j+1} - omega^j| tau_j / 4, rad.
  std::vector<double> corner_orientation_deviation;
  /// Per segment i = 1..m: angle between the hand orientation during the
  /// constant stretch of segment i and the ideal Omega^{i-1} exp(omega^i
  /// (t - c_{i-1})) — the drift the blends before it accumulated (constant
  /// over the stretch; measured at its middle).
  std::vector<double> segment_orientation_error;

  double duration = 0.0;                  ///< ET, s.
  double final_orientation_error_rad = 0.0;  ///< angle(Omega(ET), Omega^m).
  double final_orientation_error_deg = 0.0;
  double final_position_error = 0.0;      ///< |p(ET) - p^m|.
  std::size_t num_samples = 0;            ///< Samples checked.

  /// True when every ratio is <= 1 + relative_tolerance.
  [[nodiscard]] bool within(double relative_tolerance) const;
};

/// Checks the motion of `schedule` against spec.limits. Samples every dt and
/// at every breakpoint, and adds the exact per-piece maxima computed from the
/// kinematics (velocity is extreme at piece ends, acceleration is constant
/// on each piece), so nothing between samples is missed. Throws
/// std::invalid_argument like Trajectory and Trajectory::Sample.
[[nodiscard]] LimitReport CheckLimits(const PathSpec& spec,
                                      const Schedule& schedule, double dt);

/// Unit for angular columns of the CSV and plots.
enum class AngleUnit { kRadians, kDegrees };

/// kDegrees when spec.angle_unit is "deg" (as the file had it), else radians.
[[nodiscard]] AngleUnit AngleUnitOf(const PathSpec& spec);

/// Writes one header line
///   t,x,y,z,qw,qx,qy,qz,vx,vy,vz,speed,ax,ay,az,accel,wx,wy,wz,
///   angular_speed,alpha_x,alpha_y,alpha_z,angular_accel
/// and one row per sample. Angular velocity and acceleration in `unit`
/// (per s, per s^2); the quaternion is unitless.
void WriteSamplesCsv(std::ostream& out,
                     const std::vector<TrajectorySample>& samples,
                     AngleUnit unit);

}  // namespace slp::path
