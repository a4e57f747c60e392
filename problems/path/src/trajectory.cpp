// Trajectory reconstruction, limit checking and CSV output for Luh & Lin
// schedules. See slp/path/trajectory.h for the model.
#include "slp/path/trajectory.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace slp::path {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative slack on the blend-overlap test tau_{i-1} + tau_i <= T_i, so that
// a schedule on the boundary (K = 2, tau = T/2 from an optimiser) is not
// rejected for a rounding error. 1e-9: the optimiser's own feasibility
// tolerance on rows (19)/(20); 1e-12 rejected an optimal K = 2 schedule
// whose blends overlapped by 8.7e-12 of T (pathplan-validate, seed
// 20240801, index 5452). Whether the overlap breaks a limit is then the
// limit checker's verdict, not the sampler's.
constexpr double kOverlapSlack = 1e-9;

// Magnus sub-steps over blends. The error of a 4th-order Magnus step is a
// function of two angles only: what the hand turns in the step, |omega| h,
// and how far omega itself moves, |alpha| h^2 <= |omega^{j+1} - omega^j| h
// (h <= 2 tau_j). Both are kept below kMaxStepAngle radians, so the cost
// depends on what a blend turns, not on its length in seconds. See the
// accuracy tests in tests/path/trajectory_test.cpp for the measured error.
constexpr double kMaxStepAngle = 1e-3;
// Upper bound on the sub-steps of all blends together (a few seconds to tens
// of seconds of work); beyond it the constructor throws instead of running
// for hours. Also keeps every step count far inside a long.
constexpr double kMaxSubSteps = 1e9;

// tau_j = 0 is an instantaneous blend: allowed where velocity and angular
// velocity do not change at corner j, to this relative tolerance.
constexpr double kInstantTolerance = 1e-12;

// Gauss-Legendre nodes on [0, 1] for the 4th-order Magnus step.
const double kGauss1 = 0.5 - std::sqrt(3.0) / 6.0;
const double kGauss2 = 0.5 + std::sqrt(3.0) / 6.0;
const double kMagnusCommutator = std::sqrt(3.0) / 12.0;

constexpr std::size_t kMaxSamples = 50'000'000;

std::string Fmt(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

[[noreturn]] void Fail(const std::string& what) {
  throw std::invalid_argument("trajectory: " + what);
}

// Unit quaternion of the rotation vector phi (axis * angle).
Quaterniond ExpMap(const Vector3d& phi) {
  const double a = phi.norm();
  // sin(a/2)/a; the series avoids 0/0 and is exact to rounding for a < 1e-4.
  const double a2 = a * a;
  const double k = a > 1e-4 ? std::sin(0.5 * a) / a
                            : 0.5 - a2 / 48.0 + a2 * a2 / 3840.0;
  return Quaterniond(std::cos(0.5 * a), k * phi.x(), k * phi.y(), k * phi.z());
}

double Ratio(double value, double limit) {
  if (!(limit > 0.0)) return value == 0.0 ? 0.0 : kInf;
  return value / limit;  // 0 for an infinite limit.
}

// Segment angular velocity omega^i = (theta_i / T_i) rho^i, with rho^i
// normalised. Shared by the constructor's validation and CheckLimits' own
// recomputation only through this tiny helper of the paper's formula (12).
Vector3d AngularVelocity(const PathSpec& spec, int segment, double T) {
  if (spec.angles.empty()) return Vector3d::Zero();
  const double theta = spec.angles[segment];
  if (theta == 0.0) return Vector3d::Zero();
  return (theta / T) * spec.axes[segment].normalized();
}

void ValidateSpec(const PathSpec& spec) {
  const int m = spec.num_segments();
  if (m < 1) Fail("path needs at least 2 positions, got " +
                  std::to_string(spec.positions.size()));
  for (int j = 0; j <= m; ++j) {
    if (!spec.positions[j].allFinite())
      Fail("positions[" + std::to_string(j) + "] is not finite");
  }
  const bool no_rotation = spec.angles.empty() && spec.axes.empty();
  if (!no_rotation) {
    if (static_cast<int>(spec.angles.size()) != m ||
        static_cast<int>(spec.axes.size()) != m)
      Fail("angles and axes need " + std::to_string(m) + " entries, got " +
           std::to_string(spec.angles.size()) + " and " +
           std::to_string(spec.axes.size()));
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(spec.angles[i]) || !spec.axes[i].allFinite())
        Fail("angle or axis of segment " + std::to_string(i + 1) +
             " is not finite");
      if (spec.angles[i] != 0.0 && !(spec.axes[i].norm() > 1e-12))
        Fail("segment " + std::to_string(i + 1) +
             " rotates about a zero axis");
    }
  }
  if (!spec.orientations.empty()) {
    if (static_cast<int>(spec.orientations.size()) != m + 1)
      Fail("orientations need " + std::to_string(m + 1) + " entries, got " +
           std::to_string(spec.orientations.size()));
    for (int j = 0; j <= m; ++j) {
      const auto& q = spec.orientations[j];
      if (!q.coeffs().allFinite() || !(q.norm() > 1e-12))
        Fail("orientations[" + std::to_string(j) + "] is not a rotation");
    }
  }
}

void ValidateSchedule(const Schedule& s, int m) {
  if (static_cast<int>(s.segment_times.size()) != m)
    Fail("schedule has " + std::to_string(s.segment_times.size()) +
         " segment times, path has " + std::to_string(m) + " segments");
  if (static_cast<int>(s.blend_half_times.size()) != m + 1)
    Fail("schedule has " + std::to_string(s.blend_half_times.size()) +
         " blend half-times, path needs " + std::to_string(m + 1));
  for (int i = 0; i < m; ++i) {
    const double T = s.segment_times[i];
    if (!std::isfinite(T) || !(T > 0.0))
      Fail("T_" + std::to_string(i + 1) + " = " + Fmt(T) +
           " must be finite and > 0");
  }
  // tau_j = 0 passes here; the constructor accepts it only where nothing
  // changes at corner j (ZeroBlendError).
  for (int j = 0; j <= m; ++j) {
    const double tau = s.blend_half_times[j];
    if (!std::isfinite(tau) || !(tau >= 0.0))
      Fail("tau_" + std::to_string(j) + " = " + Fmt(tau) +
           " must be finite and > 0");
  }
  for (int i = 1; i <= m; ++i) {
    const double sum = s.blend_half_times[i - 1] + s.blend_half_times[i];
    const double T = s.segment_times[i - 1];
    if (sum > T * (1.0 + kOverlapSlack))
      Fail("blends " + std::to_string(i - 1) + " and " + std::to_string(i) +
           " overlap: tau_" + std::to_string(i - 1) + " + tau_" +
           std::to_string(i) + " = " + Fmt(sum) + " > T_" +
           std::to_string(i) + " = " + Fmt(T));
  }
}

// |b - a| <= kInstantTolerance max(|a|, |b|): exactly equal when both are 0.
bool Unchanged(const Vector3d& a, const Vector3d& b) {
  return (b - a).norm() <= kInstantTolerance * std::max(a.norm(), b.norm());
}

// omega keeps one direction over a blend from w0 to w0 + dw: the rotations
// commute and the orientation has a closed form (no sub-steps).
bool KeepsDirection(const Vector3d& w0, const Vector3d& dw) {
  return dw.isZero(0.0) || w0.cross(dw).isZero(0.0);
}

// Magnus sub-steps for `span` seconds of blend j, whose angular velocity
// goes linearly from w0 to w1 over 2 tau_j >= span (see kMaxStepAngle).
double MagnusSteps(const Vector3d& w0, const Vector3d& w1, double span) {
  const double rate = std::max({w0.norm(), w1.norm(), (w1 - w0).norm()});
  return std::max(1.0, std::ceil(rate * span / kMaxStepAngle));
}

}  // namespace

double AngleBetween(const Quaterniond& a, const Quaterniond& b) {
  const Quaterniond d = a.normalized().conjugate() * b.normalized();
  // atan2 form: accurate near 0 and pi, unlike acos(w).
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

Trajectory::Trajectory(const PathSpec& spec, const Schedule& schedule) {
  ValidateSpec(spec);
  m_ = spec.num_segments();
  ValidateSchedule(schedule, m_);
  const int m = m_;

  p_ = spec.positions;
  tau_ = schedule.blend_half_times;
  v_.assign(m + 2, Vector3d::Zero());
  w_.assign(m + 2, Vector3d::Zero());
  for (int i = 1; i <= m; ++i) {
    const double T = schedule.segment_times[i - 1];
    v_[i] = (p_[i] - p_[i - 1]) / T;
    w_[i] = AngularVelocity(spec, i - 1, T);
  }
  for (int j = 0; j <= m; ++j) {
    if (tau_[j] == 0.0) {
      tau_[j] = 0.0;  // Not -0.
      if (!Unchanged(v_[j], v_[j + 1]) || !Unchanged(w_[j], w_[j + 1]))
        Fail("tau_" + std::to_string(j) +
             " = 0 must be finite and > 0 (0 is allowed only where the "
             "velocity and angular velocity do not change at corner " +
             std::to_string(j) + ")");
    }
  }

  corner_time_.resize(m + 1);
  corner_time_[0] = tau_[0];
  for (int j = 1; j <= m; ++j)
    corner_time_[j] = corner_time_[j - 1] + schedule.segment_times[j - 1];
  duration_ = corner_time_[m] + tau_[m];

  breaks_.resize(2 * m + 2);
  for (int j = 0; j <= m; ++j) {
    breaks_[2 * j] = corner_time_[j] - tau_[j];
    if (j < m) breaks_[2 * j + 1] = corner_time_[j] + tau_[j];
  }
  breaks_[0] = 0.0;  // c_0 - tau_0, exactly.
  breaks_[2 * m + 1] = duration_;
  // Within kOverlapSlack a stretch may have a rounding-size negative length;
  // keep the breakpoints monotone (the formulas stay anchored on corners).
  for (std::size_t k = 1; k < breaks_.size(); ++k)
    breaks_[k] = std::max(breaks_[k], breaks_[k - 1]);

  target_.resize(m + 1);
  if (!spec.orientations.empty()) {
    for (int j = 0; j <= m; ++j) target_[j] = spec.orientations[j].normalized();
  } else {
    target_[0] = Quaterniond::Identity();
    for (int i = 1; i <= m; ++i) {
      const double theta = spec.angles.empty() ? 0.0 : spec.angles[i - 1];
      const Quaterniond r =
          theta == 0.0 ? Quaterniond::Identity()
                       : Quaterniond(Eigen::AngleAxisd(
                             theta, spec.axes[i - 1].normalized()));
      target_[i] = (target_[i - 1] * r).normalized();
    }
  }

  // Bound the orientation work before doing it.
  double steps = 0.0;
  for (int j = 0; j <= m; ++j) {
    if (tau_[j] > 0.0 && !KeepsDirection(w_[j], w_[j + 1] - w_[j]))
      steps += MagnusSteps(w_[j], w_[j + 1], 2.0 * tau_[j]);
  }
  if (!(steps <= kMaxSubSteps))
    Fail("the blends turn the hand too far to integrate: " + Fmt(steps) +
         " orientation sub-steps of " + Fmt(kMaxStepAngle) +
         " rad needed, more than " + Fmt(kMaxSubSteps));

  q_start_.resize(2 * m + 2);
  q_start_[0] = target_[0];
  for (int k = 0; k <= 2 * m; ++k)
    q_start_[k + 1] = Rotate(k, breaks_[k], breaks_[k + 1], q_start_[k]);
}

int Trajectory::PieceAt(double t) const {
  const int last = 2 * m_;  // Index of blend m.
  if (t >= duration_) return last;
  // Last piece whose start is <= t; with a zero-length stretch this picks the
  // blend after it, which is what right-continuity wants.
  const auto it = std::upper_bound(breaks_.begin(), breaks_.begin() + last + 1, t);
  return std::max(0, static_cast<int>(it - breaks_.begin()) - 1);
}

Quaterniond Trajectory::Rotate(int k, double t_from, double t,
                               const Quaterniond& q) const {
  const double span = t - t_from;
  if (span <= 0.0) return q;
  if (k % 2 == 1) {
    // Constant omega in hand coordinates: Omega(t) = Omega(t0) exp(omega dt).
    return (q * ExpMap(w_[(k + 1) / 2] * span)).normalized();
  }
  const int j = k / 2;
  const Vector3d& w0 = w_[j];
  const Vector3d dw = w_[j + 1] - w0;
  if (KeepsDirection(w0, dw)) {
    // omega keeps one direction: the rotations commute, so the exact answer
    // is exp of the integral of omega.
    const double blend_start = corner_time_[j] - tau_[j];
    const double s0 = t_from - blend_start;
    const double s1 = t - blend_start;
    const Vector3d integral =
        w0 * span + dw * ((s1 * s1 - s0 * s0) / (4.0 * tau_[j]));
    return (q * ExpMap(integral)).normalized();
  }
  // omega(s) = w0 + alpha s with s measured from the blend start. 4th-order
  // Magnus for Omega' = Omega [omega]_x (right multiplication): one step is
  // Omega <- Omega exp(h/2 (w1 + w2) + sqrt(3)/12 h^2 w1 x w2), w1, w2 at the
  // Gauss nodes. It is exact when omega keeps its direction and keeps Omega
  // a rotation by construction.
  const Vector3d alpha = dw / (2.0 * tau_[j]);
  const double blend_start = corner_time_[j] - tau_[j];
  // At most the count for the whole blend, which the constructor bounded.
  const auto n = static_cast<long>(MagnusSteps(w0, w_[j + 1], span));
  const double h = span / static_cast<double>(n);
  const double s0 = t_from - blend_start;
  Quaterniond out = q;
  for (long i = 0; i < n; ++i) {
    const double sa = s0 + h * static_cast<double>(i);
    const Vector3d w1 = w0 + alpha * (sa + kGauss1 * h);
    const Vector3d w2 = w0 + alpha * (sa + kGauss2 * h);
    const Vector3d phi = (0.5 * h) * (w1 + w2) + (kMagnusCommutator * h * h) * w1.cross(w2);
    out = out * ExpMap(phi);
    // Renormalise now and then: the product of unit quaternions drifts by
    // rounding only, ~1e-16 per step.
    if ((i & 63) == 63) out.normalize();
  }
  return out.normalized();
}

Eigen::Vector3d Trajectory::Position(double t) const {
  if (!std::isfinite(t)) Fail("time " + Fmt(t) + " is not finite");
  if (t <= 0.0) return p_[0];
  if (t >= duration_) return p_[m_];
  const int k = PieceAt(t);
  if (k % 2 == 0) {
    const int j = k / 2;
    const double c = corner_time_[j];
    if (tau_[j] == 0.0) return p_[j] + v_[j + 1] * (t - c);  // Instant blend.
    const double s = t - c + tau_[j];
    return p_[j] + v_[j] * (t - c) + (v_[j + 1] - v_[j]) * (s * s / (4.0 * tau_[j]));
  }
  const int i = (k + 1) / 2;
  return p_[i - 1] + v_[i] * (t - corner_time_[i - 1]);
}

TrajectorySample Trajectory::EvaluateInPiece(int k, double t, double t_from,
                                             const Quaterniond& q_from) const {
  TrajectorySample out;
  out.t = t;
  if (k % 2 == 0) {
    // Blend j, the paper's (9), (14): constant accelerations.
    const int j = k / 2;
    const double c = corner_time_[j];
    const double tau = tau_[j];
    if (tau == 0.0) {
      // Instant blend (only where nothing changes at the corner): the
      // values after it, no acceleration.
      out.position = p_[j] + v_[j + 1] * (t - c);
      out.linear_velocity = v_[j + 1];
      out.angular_velocity = w_[j + 1];
    } else {
      const double s = t - c + tau;
      const Vector3d dv = v_[j + 1] - v_[j];
      const Vector3d dw = w_[j + 1] - w_[j];
      out.position = p_[j] + v_[j] * (t - c) + dv * (s * s / (4.0 * tau));
      out.linear_velocity = v_[j] + dv * (s / (2.0 * tau));
      out.linear_acceleration = dv / (2.0 * tau);
      out.angular_velocity = w_[j] + dw * (s / (2.0 * tau));
      out.angular_acceleration = dw / (2.0 * tau);
    }
  } else {
    // Constant stretch of segment i: on the straight line through p^{i-1}.
    const int i = (k + 1) / 2;
    out.position = p_[i - 1] + v_[i] * (t - corner_time_[i - 1]);
    out.linear_velocity = v_[i];
    out.angular_velocity = w_[i];
  }
  out.orientation = Rotate(k, t_from, t, q_from);
  return out;
}

TrajectorySample Trajectory::Evaluate(double t) const {
  if (!std::isfinite(t)) Fail("time " + Fmt(t) + " is not finite");
  if (t < 0.0 || t > duration_) {
    // At rest before the start and after the end.
    TrajectorySample out;
    out.t = t;
    out.position = t < 0.0 ? p_[0] : p_[m_];
    out.orientation = t < 0.0 ? q_start_.front() : q_start_.back();
    return out;
  }
  if (t == duration_) {
    TrajectorySample out = EvaluateInPiece(2 * m_, t, t, q_start_.back());
    out.position = p_[m_];  // Exactly, not through rounding of the formula.
    return out;
  }
  const int k = PieceAt(t);
  return EvaluateInPiece(k, t, breaks_[k], q_start_[k]);
}

std::vector<TrajectorySample> Trajectory::Sample(double dt) const {
  if (!std::isfinite(dt) || !(dt > 0.0))
    Fail("sample step dt = " + Fmt(dt) + " must be finite and > 0");
  const double grid_count = std::floor(duration_ / dt) + 1.0;
  const auto n_breaks = static_cast<double>(breaks_.size());
  const auto max_samples = static_cast<double>(kMaxSamples);
  if (n_breaks + 1.0 >= max_samples)
    Fail("the path has " + std::to_string(breaks_.size()) +
         " breakpoints, too many to sample (limit " +
         std::to_string(kMaxSamples) + " samples)");
  if (grid_count + n_breaks > max_samples)
    Fail("sample step dt = " + Fmt(dt) + " over ET = " + Fmt(duration_) +
         " s gives " + Fmt(grid_count) + " samples, more than " +
         std::to_string(kMaxSamples) + "; use dt >= " +
         Fmt(duration_ / (max_samples - n_breaks - 1.0)));

  // Merge the grid k dt with the breakpoints; a grid time within eps of a
  // breakpoint would only duplicate it.
  const double eps = 1e-12 * duration_;
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(grid_count) + breaks_.size());
  const auto n_grid = static_cast<long>(grid_count);
  std::size_t b = 0;
  auto take_breaks_up_to = [&](double limit) {
    for (; b < breaks_.size() && breaks_[b] <= limit; ++b) {
      // Equal breakpoints (a zero-length stretch) give one sample.
      if (times.empty() || breaks_[b] > times.back()) times.push_back(breaks_[b]);
    }
  };
  for (long g = 0; g < n_grid; ++g) {
    const double tg = static_cast<double>(g) * dt;
    if (tg > duration_) break;
    take_breaks_up_to(tg + eps);
    // Now every remaining breakpoint is > tg + eps; skip tg only if the last
    // breakpoint taken is within eps of it.
    if (std::abs(tg - times.back()) > eps) times.push_back(tg);
  }
  take_breaks_up_to(kInf);

  std::vector<TrajectorySample> out;
  out.reserve(times.size());
  int k_prev = -1;
  double t_prev = 0.0;
  Quaterniond q_prev = q_start_[0];
  for (const double t : times) {
    TrajectorySample s;
    if (t >= duration_) {
      s = Evaluate(duration_);
    } else {
      const int k = PieceAt(t);
      // Carry the orientation from the previous sample inside a piece;
      // restart from the stored piece start otherwise.
      if (k != k_prev) {
        t_prev = breaks_[k];
        q_prev = q_start_[k];
      }
      s = EvaluateInPiece(k, t, t_prev, q_prev);
      k_prev = k;
      t_prev = t;
      q_prev = s.orientation;
    }
    out.push_back(s);
  }
  return out;
}

bool LimitReport::within(double relative_tolerance) const {
  const double bound = 1.0 + relative_tolerance;
  return max_linear_velocity_ratio <= bound &&
         max_linear_acceleration_ratio <= bound &&
         max_angular_velocity_ratio <= bound &&
         max_angular_acceleration_ratio <= bound;
}

namespace {

// Running maximum that remembers the earliest time it was reached. Values
// within a few ulps count as ties, so the sampled and the analytic route to
// the same maximum do not fight over the time.
struct Peak {
  double value = 0.0;
  double time = 0.0;
  bool any = false;
  void Add(double v, double t) {
    const double tol = 8.0 * std::numeric_limits<double>::epsilon() *
                       std::max(std::abs(v), std::abs(value));
    if (!any || v > value + tol) {
      value = v;
      time = t;
      any = true;
    } else if (v >= value - tol) {
      value = std::max(value, v);
      time = std::min(time, t);
    }
  }
};

// min over s in [0, 2 tau] of |v0 (s - tau) + a s^2 / 2|, evaluated through
// the trajectory (position(t) - corner), by a coarse scan then golden-section
// refinement of every local minimum of the scan.
template <class PositionFn>
double MinDistance(PositionFn position, const Vector3d& corner, double t0,
                   double t1) {
  constexpr int kScan = 256;
  auto dist = [&](double t) { return (position(t) - corner).norm(); };
  std::vector<double> d(kScan + 1);
  const double h = (t1 - t0) / kScan;
  for (int i = 0; i <= kScan; ++i) d[i] = dist(t0 + h * i);
  double best = *std::min_element(d.begin(), d.end());
  for (int i = 0; i <= kScan; ++i) {
    const bool left_ok = i == 0 || d[i] <= d[i - 1];
    const bool right_ok = i == kScan || d[i] <= d[i + 1];
    if (!left_ok || !right_ok) continue;
    double a = t0 + h * std::max(0, i - 1);
    double b = t0 + h * std::min(kScan, i + 1);
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = dist(x1), f2 = dist(x2);
    for (int it = 0; it < 200 && b - a > 1e-15 * (t1 - t0); ++it) {
      if (f1 < f2) {
        b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = dist(x1);
      } else {
        a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = dist(x2);
      }
    }
    best = std::min({best, f1, f2});
  }
  return best;
}

}  // namespace

LimitReport CheckLimits(const PathSpec& spec, const Schedule& schedule,
                        double dt) {
  const Trajectory traj(spec, schedule);  // Validates spec and schedule.
  const int m = spec.num_segments();
  const std::vector<TrajectorySample> samples = traj.Sample(dt);

  Peak vel, acc, ang_vel, ang_acc;
  for (const TrajectorySample& s : samples) {
    vel.Add(s.linear_velocity.norm(), s.t);
    acc.Add(s.linear_acceleration.norm(), s.t);
    ang_vel.Add(s.angular_velocity.norm(), s.t);
    ang_acc.Add(s.angular_acceleration.norm(), s.t);
  }

  // Independent analytic pass straight from the paper's kinematics (8), (9),
  // (12), (14): velocity is affine on every piece so its norm peaks at piece
  // ends; acceleration is constant on every piece.
  const auto& T = schedule.segment_times;
  const auto& tau = schedule.blend_half_times;
  std::vector<Vector3d> v(m + 2, Vector3d::Zero()), w(m + 2, Vector3d::Zero());
  for (int i = 1; i <= m; ++i) {
    v[i] = (spec.positions[i] - spec.positions[i - 1]) / T[i - 1];
    w[i] = AngularVelocity(spec, i - 1, T[i - 1]);
  }
  double c = 0.0;  // Corner time c_j.
  LimitReport report;
  report.corner_deviation.resize(m + 1);
  report.corner_deviation_measured.resize(m + 1);
  report.corner_orientation_deviation.resize(m + 1);
  for (int j = 0; j <= m; ++j) {
    c = j == 0 ? tau[0] : c + T[j - 1];
    const double start = c - tau[j];
    const double end = c + tau[j];
    vel.Add(v[j].norm(), start);
    vel.Add(v[j + 1].norm(), end);
    ang_vel.Add(w[j].norm(), start);
    ang_vel.Add(w[j + 1].norm(), end);
    // tau_j = 0 only where nothing changes (the constructor checked it).
    acc.Add(tau[j] > 0.0 ? (v[j + 1] - v[j]).norm() / (2.0 * tau[j]) : 0.0,
            start);
    ang_acc.Add(tau[j] > 0.0 ? (w[j + 1] - w[j]).norm() / (2.0 * tau[j]) : 0.0,
                start);

    report.corner_deviation[j] = (v[j + 1] - v[j]).norm() * tau[j] / 4.0;
    report.corner_orientation_deviation[j] =
        (w[j + 1] - w[j]).norm() * tau[j] / 4.0;
    report.corner_deviation_measured[j] = MinDistance(
        [&](double t) { return traj.Position(t); }, spec.positions[j],
        std::max(0.0, start), std::min(traj.duration(), end));
  }

  const Limits& L = spec.limits;
  report.max_linear_velocity = vel.value;
  report.max_linear_acceleration = acc.value;
  report.max_angular_velocity = ang_vel.value;
  report.max_angular_acceleration = ang_acc.value;
  report.max_linear_velocity_ratio = Ratio(vel.value, L.linear_velocity);
  report.max_linear_acceleration_ratio = Ratio(acc.value, L.linear_acceleration);
  report.max_angular_velocity_ratio = Ratio(ang_vel.value, L.angular_velocity);
  report.max_angular_acceleration_ratio =
      Ratio(ang_acc.value, L.angular_acceleration);
  report.worst_time = {vel.time, acc.time, ang_vel.time, ang_acc.time};

  // Orientation drift during each constant stretch: compare with the ideal
  // Omega^{i-1} exp(omega^i (t - c_{i-1})).
  report.segment_orientation_error.resize(m);
  for (int i = 1; i <= m; ++i) {
    const double a = traj.corner_time(i - 1) + tau[i - 1];
    const double b = traj.corner_time(i) - tau[i];
    const double t_mid = 0.5 * (a + std::max(a, b));
    const Quaterniond ideal =
        traj.corner_orientation(i - 1) *
        ExpMap(w[i] * (t_mid - traj.corner_time(i - 1)));
    report.segment_orientation_error[i - 1] =
        AngleBetween(traj.Evaluate(t_mid).orientation, ideal);
  }

  const TrajectorySample end = samples.back();
  report.duration = traj.duration();
  report.final_orientation_error_rad =
      AngleBetween(end.orientation, traj.corner_orientation(m));
  report.final_orientation_error_deg =
      report.final_orientation_error_rad * 180.0 / kPi;
  report.final_position_error = (end.position - spec.positions[m]).norm();
  report.num_samples = samples.size();
  return report;
}

AngleUnit AngleUnitOf(const PathSpec& spec) {
  return spec.angle_unit == "deg" ? AngleUnit::kDegrees : AngleUnit::kRadians;
}

void WriteSamplesCsv(std::ostream& out,
                     const std::vector<TrajectorySample>& samples,
                     AngleUnit unit) {
  const double k = unit == AngleUnit::kDegrees ? 180.0 / kPi : 1.0;
  // Format through a private stream so the caller's flags stay untouched.
  std::ostringstream os;
  os << std::setprecision(15);
  os << "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,speed,ax,ay,az,accel,wx,wy,wz,"
        "angular_speed,alpha_x,alpha_y,alpha_z,angular_accel\n";
  auto vec = [&os](const Vector3d& x, double scale) {
    os << ',' << scale * x.x() << ',' << scale * x.y() << ',' << scale * x.z()
       << ',' << scale * x.norm();
  };
  for (const TrajectorySample& s : samples) {
    os << s.t << ',' << s.position.x() << ',' << s.position.y() << ','
       << s.position.z() << ',' << s.orientation.w() << ','
       << s.orientation.x() << ',' << s.orientation.y() << ','
       << s.orientation.z();
    vec(s.linear_velocity, 1.0);
    vec(s.linear_acceleration, 1.0);
    vec(s.angular_velocity, k);
    vec(s.angular_acceleration, k);
    os << '\n';
  }
  out << os.str();
}

}  // namespace slp::path
