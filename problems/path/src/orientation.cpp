#include "slp/path/orientation.h"

#include <cmath>
#include <sstream>

namespace slp::path {
namespace {

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// A quaternion whose scalar part is this small (after choosing w >= 0) is a
// half-turn to rounding: its axis sign carries no information.
constexpr double kHalfTurnW = 4.0 * kEpsilon;

std::string Format(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

bool UsableHint(const Eigen::Vector3d& hint, Eigen::Vector3d& unit) {
  const double norm = hint.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  unit = hint / norm;
  return true;
}

// The sign of a half-turn axis is free; pick it reproducibly.
void ResolveHalfTurnSign(Eigen::Vector3d& axis, const Eigen::Vector3d* hint) {
  if (hint != nullptr) {
    const double agreement = axis.dot(*hint);
    if (std::abs(agreement) > 1e-12) {
      if (agreement < 0.0) axis = -axis;
      return;
    }
  }
  Eigen::Index largest = 0;
  axis.cwiseAbs().maxCoeff(&largest);
  if (axis[largest] < 0.0) axis = -axis;
}

}  // namespace

Eigen::Quaterniond QuaternionFromMatrix(const Eigen::Matrix3d& nsa,
                                        double tolerance) {
  if (!nsa.allFinite()) throw PathError("matrix has a non-finite entry");
  const double orthonormality_error =
      (nsa.transpose() * nsa - Eigen::Matrix3d::Identity())
          .cwiseAbs()
          .maxCoeff();
  if (orthonormality_error > tolerance) {
    throw PathError("matrix is not orthonormal (max |M^T M - I| = " +
                    Format(orthonormality_error) + ", tolerance " +
                    Format(tolerance) + ")");
  }
  const double det = nsa.determinant();
  if (det < 0.0) {
    throw PathError("matrix is a reflection (det = " + Format(det) +
                    "), not a rotation");
  }
  if (std::abs(det - 1.0) > tolerance) {
    throw PathError("matrix determinant is " + Format(det) + ", not 1");
  }
  Eigen::Quaterniond q(nsa);
  q.normalize();
  return q;
}

Eigen::Matrix3d RotationFromMatrix(const Eigen::Matrix3d& nsa,
                                   double tolerance) {
  return QuaternionFromMatrix(nsa, tolerance).toRotationMatrix();
}

Eigen::Quaterniond QuaternionFromWxyz(double w, double x, double y, double z) {
  Eigen::Quaterniond q(w, x, y, z);
  if (!q.coeffs().allFinite()) {
    throw PathError("quaternion has a non-finite entry");
  }
  const double norm = q.norm();
  // Scale before testing so that tiny but meaningful quaternions survive;
  // only an exactly zero one (or an underflowing one) has no direction.
  if (!(norm > 0.0)) throw PathError("zero quaternion");
  // One of unit length already is kept as given, so that a written
  // orientation reads back bit for bit (path_io.h).
  if (std::abs(norm - 1.0) > kUnitNormTolerance) q.coeffs() /= norm;
  return q;
}

Eigen::Matrix3d RotationFromQuaternion(double w, double x, double y,
                                       double z) {
  return QuaternionFromWxyz(w, x, y, z).toRotationMatrix();
}

Eigen::Matrix3d RotationFromEulerZXZ(double alpha, double beta, double gamma) {
  // Intrinsic Z-X-Z: each rotation is about an axis of the already-rotated
  // frame, so the factors multiply on the right.
  return (Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(gamma, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Quaterniond QuaternionFromAxisAngle(const Eigen::Vector3d& axis,
                                           double angle) {
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  const double norm = axis.norm();
  if (!(norm > 0.0)) throw PathError("zero axis with a nonzero angle");
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis / norm));
}

AxisAngle AxisAngleOf(const Eigen::Quaterniond& q_in,
                      const Eigen::Vector3d& hint) {
  Eigen::Quaterniond q = q_in.normalized();
  // q and -q are the same rotation; w >= 0 gives the angle in [0, pi].
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  Eigen::Vector3d hint_unit;
  const bool has_hint = UsableHint(hint, hint_unit);

  AxisAngle result;
  result.angle = 2.0 * std::atan2(s, q.w());
  if (result.angle < kZeroAngle) {
    result.angle = 0.0;
    result.axis = has_hint ? hint_unit : Eigen::Vector3d::UnitZ();
    return result;
  }
  result.axis = v / s;
  if (q.w() <= kHalfTurnW) {
    ResolveHalfTurnSign(result.axis, has_hint ? &hint_unit : nullptr);
  }
  return result;
}

AxisAngle AxisAngleOf(const Eigen::Matrix3d& rotation,
                      const Eigen::Vector3d& hint) {
  return AxisAngleOf(Eigen::Quaterniond(rotation), hint);
}

AxisAngle RelativeAxisAngle(const Eigen::Quaterniond& from,
                            const Eigen::Quaterniond& to,
                            const Eigen::Vector3d& hint) {
  return AxisAngleOf(from.conjugate() * to, hint);
}

AxisAngle RelativeAxisAngle(const Eigen::Matrix3d& from,
                            const Eigen::Matrix3d& to,
                            const Eigen::Vector3d& hint) {
  return AxisAngleOf(Eigen::Matrix3d(from.transpose() * to), hint);
}

std::vector<Eigen::Quaterniond> ComposeOrientations(
    const std::vector<Eigen::Vector3d>& axes, const std::vector<double>& angles,
    const Eigen::Quaterniond& start) {
  if (axes.size() != angles.size()) {
    throw PathError("axes and angles differ in length");
  }
  std::vector<Eigen::Quaterniond> orientations;
  orientations.reserve(axes.size() + 1);
  orientations.push_back(start.normalized());
  for (std::size_t i = 0; i < axes.size(); ++i) {
    // Renormalise every step so that rounding does not accumulate over 1e6
    // segments.
    orientations.push_back(
        (orientations.back() * QuaternionFromAxisAngle(axes[i], angles[i]))
            .normalized());
  }
  return orientations;
}

void AxesAnglesFromOrientations(
    const std::vector<Eigen::Quaterniond>& orientations,
    std::vector<Eigen::Vector3d>& axes, std::vector<double>& angles) {
  axes.clear();
  angles.clear();
  if (orientations.size() < 2) return;
  axes.reserve(orientations.size() - 1);
  angles.reserve(orientations.size() - 1);
  Eigen::Vector3d hint = Eigen::Vector3d::Zero();
  for (std::size_t i = 1; i < orientations.size(); ++i) {
    const AxisAngle turn =
        RelativeAxisAngle(orientations[i - 1], orientations[i], hint);
    axes.push_back(turn.axis);
    angles.push_back(turn.angle);
    hint = turn.axis;
  }
}

}  // namespace slp::path
