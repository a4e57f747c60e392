// slp/path/orientation.h — hand orientations and the rotation between them.
//
// The Luh & Lin model describes the hand orientation at each corner as a
// rotation matrix Omega = [n s a] (normal, slide, approach columns) and the
// turn over segment i as an angle theta_i about a unit axis rho^i fixed in
// hand coordinates: Omega^i = Omega^{i-1} R(rho^i, theta_i). This header
// converts the three ways a path file can state an orientation (matrix,
// quaternion, the paper's Z-X-Z Euler angles) into rotations, and recovers
// (rho, theta) from two consecutive orientations.
//
// Axis-angle recovery goes through a unit quaternion and atan2, which stays
// accurate near theta = 0 (where acos(trace) loses half the digits) and near
// theta = pi (where the antisymmetric part vanishes; Eigen's matrix-to-
// quaternion conversion then reads the axis from the largest diagonal entry,
// i.e. from the symmetric part). The two degenerate cases are resolved
// deterministically:
//   - theta below kZeroAngle: theta = 0 exactly and the axis is the caller's
//     hint (the previous segment's axis), or (0,0,1) without a usable hint;
//   - theta = pi (to rounding): the rotation is the same about rho and -rho,
//     so the sign is chosen to agree with the hint (smallest change of
//     angular velocity at the blend), or, without a usable hint, so that the
//     largest-magnitude component is positive.
//
// Errors (a non-orthonormal matrix, a zero quaternion) are thrown as
// PathError with a message that does not name a file field; the path reader
// prefixes the field.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "slp/path/path_spec.h"

namespace slp::path {

/// Default tolerance on |M^T M - I| (max entry) and |det M - 1|.
inline constexpr double kOrthonormalTolerance = 1e-6;
/// An axis or quaternion whose norm is within this of 1 (4 ulps) is of unit
/// length to rounding: the path reader keeps it as written instead of
/// dividing it by its norm, so that written files read back bit for bit.
inline constexpr double kUnitNormTolerance = 4.0 * std::numeric_limits<double>::epsilon();
/// Rotation angles below this (radians) are treated as exactly zero.
inline constexpr double kZeroAngle = 1e-12;

/// A rotation by `angle` (radians, >= 0) about the unit vector `axis`.
struct AxisAngle {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double angle = 0.0;
};

/// Validates M = [n s a] as a proper rotation (orthonormal within
/// `tolerance`, det +1) and returns the nearest exact rotation as a unit
/// quaternion. Throws PathError describing the defect.
[[nodiscard]] Eigen::Quaterniond QuaternionFromMatrix(
    const Eigen::Matrix3d& nsa, double tolerance = kOrthonormalTolerance);

/// Same validation; returns the re-orthonormalised matrix.
[[nodiscard]] Eigen::Matrix3d RotationFromMatrix(
    const Eigen::Matrix3d& nsa, double tolerance = kOrthonormalTolerance);

/// Quaternion [w, x, y, z], normalised (one of unit length to 4 ulps is
/// returned as given, so that written files read back bit for bit). Throws
/// PathError if it is zero (or not finite).
[[nodiscard]] Eigen::Quaterniond QuaternionFromWxyz(double w, double x,
                                                    double y, double z);
[[nodiscard]] Eigen::Matrix3d RotationFromQuaternion(double w, double x,
                                                     double y, double z);

/// The paper's Euler angles (radians): alpha about z0, then beta about the
/// rotated x axis (n), then gamma about the approach vector a:
/// R = Rz(alpha) Rx(beta) Rz(gamma).
[[nodiscard]] Eigen::Matrix3d RotationFromEulerZXZ(double alpha, double beta,
                                                   double gamma);

/// Rotation by `angle` about `axis` (need not be unit; zero only with a
/// zero angle, which gives the identity).
[[nodiscard]] Eigen::Quaterniond QuaternionFromAxisAngle(
    const Eigen::Vector3d& axis, double angle);

/// Axis and angle (in [0, pi]) of the rotation q, resolved as described in
/// the header comment. `hint` may be zero (no hint).
[[nodiscard]] AxisAngle AxisAngleOf(const Eigen::Quaterniond& q,
                                    const Eigen::Vector3d& hint =
                                        Eigen::Vector3d::Zero());
[[nodiscard]] AxisAngle AxisAngleOf(const Eigen::Matrix3d& rotation,
                                    const Eigen::Vector3d& hint =
                                        Eigen::Vector3d::Zero());

/// Axis and angle of the relative rotation (Omega^{i-1})^T Omega^i, i.e. the
/// paper's (10)-(11): the turn from `from` to `to` in hand coordinates.
[[nodiscard]] AxisAngle RelativeAxisAngle(const Eigen::Quaterniond& from,
                                          const Eigen::Quaterniond& to,
                                          const Eigen::Vector3d& hint =
                                              Eigen::Vector3d::Zero());
[[nodiscard]] AxisAngle RelativeAxisAngle(const Eigen::Matrix3d& from,
                                          const Eigen::Matrix3d& to,
                                          const Eigen::Vector3d& hint =
                                              Eigen::Vector3d::Zero());

/// Omega^0 = `start`, Omega^i = Omega^{i-1} R(axes[i-1], angles[i-1]).
/// Returns m+1 unit quaternions. axes.size() must equal angles.size().
[[nodiscard]] std::vector<Eigen::Quaterniond> ComposeOrientations(
    const std::vector<Eigen::Vector3d>& axes, const std::vector<double>& angles,
    const Eigen::Quaterniond& start = Eigen::Quaterniond::Identity());

/// Axes and angles of consecutive orientations (m+1 in, m out), each
/// segment's hint being the previous segment's axis.
void AxesAnglesFromOrientations(
    const std::vector<Eigen::Quaterniond>& orientations,
    std::vector<Eigen::Vector3d>& axes, std::vector<double>& angles);

}  // namespace slp::path
