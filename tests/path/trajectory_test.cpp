// Tests of slp/path/trajectory.h: closed-form motion, continuity, orientation
// integration accuracy, limit ratios, corner deviation, CSV output.
#include "slp/path/trajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace slp::path {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Schedule MakeSchedule(std::vector<double> T, std::vector<double> tau) {
  Schedule s;
  s.segment_times = std::move(T);
  s.blend_half_times = std::move(tau);
  return s;
}

// One straight segment of length 100 along x, no rotation.
PathSpec Straight() {
  PathSpec s;
  s.name = "straight";
  s.positions = {Vector3d(0, 0, 0), Vector3d(100, 0, 0)};
  s.limits = {40.0, 20.0, 1.0, 1.0};
  return s;
}

// The paper's example (Section X), angles in radians.
PathSpec PaperExample() {
  PathSpec s;
  s.name = "luh-lin-1981";
  s.angle_unit = "deg";
  s.positions = {Vector3d(0, -40, 30), Vector3d(30, -40, 30),
                 Vector3d(30, -20, 20), Vector3d(40, 5, 4),
                 Vector3d(40, 65, 4),   Vector3d(-15, 30, 15)};
  s.axes = {Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 1, 0),
            Vector3d(0, 1, 0), Vector3d(0.5547, 0.8321, 0)};
  s.angles = {90 * kDeg, 30 * kDeg, 60 * kDeg, 0.0, 54.038 * kDeg};
  s.limits = {40.0, 20.0, 45 * kDeg, 15 * kDeg};
  return s;
}

// Right-angle corner: v1 = (40, 0, 0), v2 = (0, 30, 0) with T = 2, 2;
// rotations pi/2 about x, then pi/3 about y.
PathSpec Corner() {
  PathSpec s;
  s.name = "corner";
  s.positions = {Vector3d(0, 0, 0), Vector3d(80, 0, 0), Vector3d(80, 60, 0)};
  s.axes = {Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  s.angles = {kPi / 2, kPi / 3};
  s.limits = {50.0, 40.0, kPi / 4, kPi / 4};
  return s;
}

// --- Test-local reference kinematics (written from MODEL.md, not from the
// library) for the angular velocity and a long-double RK4 reference of the
// orientation.
Vector3d OmegaRef(const PathSpec& spec, const Schedule& sc, double t) {
  const int m = spec.num_segments();
  std::vector<Vector3d> w(m + 2, Vector3d::Zero());
  if (spec.angles.empty()) return Vector3d::Zero();  // Pure translation.
  for (int i = 1; i <= m; ++i)
    w[i] = spec.angles[i - 1] / sc.segment_times[i - 1] *
           spec.axes[i - 1].normalized();
  double c = sc.blend_half_times[0];
  for (int j = 0; j <= m; ++j) {
    if (j > 0) c += sc.segment_times[j - 1];
    const double tau = sc.blend_half_times[j];
    if (t < c - tau) return w[j];  // Constant stretch of segment j.
    if (t <= c + tau) return w[j] + (w[j + 1] - w[j]) * ((t - c + tau) / (2 * tau));
  }
  return Vector3d::Zero();
}

Quaterniond ReferenceOrientation(const PathSpec& spec, const Schedule& sc,
                                 const std::vector<double>& breaks,
                                 double t_end, Quaterniond q0) {
  using LD = long double;
  LD q[4] = {q0.w(), q0.x(), q0.y(), q0.z()};
  auto deriv = [&](const LD* a, const Vector3d& w, LD* out) {
    // q' = 0.5 q * (0, w)
    out[0] = 0.5L * (-a[1] * w.x() - a[2] * w.y() - a[3] * w.z());
    out[1] = 0.5L * (a[0] * w.x() + a[2] * w.z() - a[3] * w.y());
    out[2] = 0.5L * (a[0] * w.y() - a[1] * w.z() + a[3] * w.x());
    out[3] = 0.5L * (a[0] * w.z() + a[1] * w.y() - a[2] * w.x());
  };
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    const LD a = breaks[k];
    const LD b = std::min<LD>(breaks[k + 1], t_end);
    if (b <= a) continue;
    const LD mid = 0.5L * (a + b);
    // omega is affine on the piece: take it from two points inside, so the
    // piecewise definition at the ends does not matter.
    const Vector3d wa = OmegaRef(spec, sc, static_cast<double>(mid - 0.25L * (b - a)));
    const Vector3d wb = OmegaRef(spec, sc, static_cast<double>(mid + 0.25L * (b - a)));
    auto omega = [&](LD t) {
      const LD u = (t - (mid - 0.25L * (b - a))) / (0.5L * (b - a));
      return Vector3d(wa + (wb - wa) * static_cast<double>(u));
    };
    const long n = std::max(1L, static_cast<long>(std::ceil(static_cast<double>(b - a) / 2e-4)));
    const LD h = (b - a) / n;
    for (long i = 0; i < n; ++i) {
      const LD t = a + h * i;
      LD k1[4], k2[4], k3[4], k4[4], tmp[4];
      deriv(q, omega(t), k1);
      for (int c = 0; c < 4; ++c) tmp[c] = q[c] + 0.5L * h * k1[c];
      deriv(tmp, omega(t + 0.5L * h), k2);
      for (int c = 0; c < 4; ++c) tmp[c] = q[c] + 0.5L * h * k2[c];
      deriv(tmp, omega(t + 0.5L * h), k3);
      for (int c = 0; c < 4; ++c) tmp[c] = q[c] + h * k3[c];
      deriv(tmp, omega(t + h), k4);
      LD norm = 0;
      for (int c = 0; c < 4; ++c) {
        q[c] += h / 6 * (k1[c] + 2 * k2[c] + 2 * k3[c] + k4[c]);
        norm += q[c] * q[c];
      }
      norm = std::sqrt(norm);
      for (int c = 0; c < 4; ++c) q[c] /= norm;
    }
  }
  return Quaterniond(static_cast<double>(q[0]), static_cast<double>(q[1]),
                     static_cast<double>(q[2]), static_cast<double>(q[3]));
}

// Hand-frame angular velocity from orientations at t -+ h/2.
Vector3d NumericOmega(const Trajectory& tr, double t, double h) {
  const Quaterniond a = tr.Evaluate(t - h / 2).orientation;
  const Quaterniond b = tr.Evaluate(t + h / 2).orientation;
  const Quaterniond d = a.conjugate() * b;
  const double sign = d.w() < 0 ? -1.0 : 1.0;
  return sign * 2.0 * d.vec() / h;
}

// ---------------------------------------------------------------------------

TEST(TrajectoryStraight, ClosedFormRestAccelerateCruiseDecelerate) {
  // D = 100, T = 4, tau = 1: v = 25, a = 12.5 over [0, 2] and [4, 6].
  const Trajectory tr(Straight(), MakeSchedule({4.0}, {1.0, 1.0}));
  EXPECT_DOUBLE_EQ(tr.duration(), 6.0);
  EXPECT_DOUBLE_EQ(tr.corner_time(0), 1.0);
  EXPECT_DOUBLE_EQ(tr.corner_time(1), 5.0);
  for (double t = 0.0; t <= 6.0; t += 0.03125) {
    double x, v, a;
    if (t < 2.0) {
      x = 6.25 * t * t; v = 12.5 * t; a = 12.5;
    } else if (t < 4.0) {
      x = 25.0 + 25.0 * (t - 2.0); v = 25.0; a = 0.0;
    } else {
      const double s = t - 4.0;
      x = 75.0 + 25.0 * s - 6.25 * s * s; v = 25.0 - 12.5 * s; a = -12.5;
    }
    const TrajectorySample s = tr.Evaluate(t);
    EXPECT_NEAR(s.position.x(), x, 1e-12) << "t=" << t;
    EXPECT_NEAR(s.linear_velocity.x(), v, 1e-12) << "t=" << t;
    EXPECT_NEAR(s.linear_acceleration.x(), a, 1e-12) << "t=" << t;
    EXPECT_EQ(s.position.y(), 0.0);
    EXPECT_EQ(s.position.z(), 0.0);
    EXPECT_NEAR(AngleBetween(s.orientation, Quaterniond::Identity()), 0.0, 1e-15);
    EXPECT_EQ(s.angular_velocity.norm(), 0.0);
  }
  // At rest on the end points.
  const TrajectorySample start = tr.Evaluate(0.0), end = tr.Evaluate(6.0);
  EXPECT_EQ(start.position, Vector3d(0, 0, 0));
  EXPECT_EQ(start.linear_velocity.norm(), 0.0);
  EXPECT_EQ(end.position, Vector3d(100, 0, 0));
  EXPECT_NEAR(end.linear_velocity.norm(), 0.0, 1e-14);
  // Outside [0, ET]: rest.
  EXPECT_EQ(tr.Evaluate(-1.0).position, Vector3d(0, 0, 0));
  EXPECT_EQ(tr.Evaluate(7.0).position, Vector3d(100, 0, 0));
  EXPECT_EQ(tr.Evaluate(7.0).linear_acceleration.norm(), 0.0);
}

TEST(TrajectoryStraight, BreakpointsAndSampleTimes) {
  const Trajectory tr(Straight(), MakeSchedule({4.0}, {1.0, 1.0}));
  const std::vector<double> expected = {0.0, 2.0, 4.0, 6.0};
  EXPECT_EQ(tr.breakpoints(), expected);
  const auto samples = tr.Sample(0.3);
  ASSERT_FALSE(samples.empty());
  EXPECT_EQ(samples.front().t, 0.0);
  EXPECT_EQ(samples.back().t, 6.0);
  for (std::size_t i = 1; i < samples.size(); ++i)
    EXPECT_GT(samples[i].t, samples[i - 1].t);
  for (double b : expected)
    EXPECT_TRUE(std::any_of(samples.begin(), samples.end(),
                            [b](const TrajectorySample& s) { return s.t == b; }))
        << "breakpoint " << b << " not sampled";
  // 0, 0.3, ..., 5.7 (20 grid points, 0 included) + 2, 4, 6.
  EXPECT_EQ(samples.size(), 23u);
  // Right-continuity: the sample at the start of the last blend decelerates.
  for (const auto& s : samples) {
    if (s.t == 4.0) {
      EXPECT_DOUBLE_EQ(s.linear_acceleration.x(), -12.5);
    }
  }
}

TEST(TrajectoryStraight, ContinuityAtEveryBreakpoint) {
  for (const auto& [spec, sched] :
       {std::pair{Straight(), MakeSchedule({4.0}, {1.0, 1.0})},
        std::pair{PaperExample(),
                  MakeSchedule({3.784, 3.385, 2.924, 3.363, 3.363},
                               {0.940, 0.846, 0.731, 0.731, 0.841, 0.785})},
        // Zero-length constant stretch in segment 1 (tau_0 + tau_1 = T_1).
        std::pair{Corner(), MakeSchedule({2.0, 2.0}, {1.0, 1.0, 0.5})}}) {
    const Trajectory tr(spec, sched);
    const double d = 1e-9;
    for (double b : tr.breakpoints()) {
      if (b <= 0.0 || b >= tr.duration()) continue;
      const auto l = tr.Evaluate(b - d), r = tr.Evaluate(b + d), c = tr.Evaluate(b);
      EXPECT_LT((l.position - r.position).norm(), 1e-7) << spec.name << " t=" << b;
      EXPECT_LT((l.linear_velocity - r.linear_velocity).norm(), 1e-6) << spec.name << " t=" << b;
      EXPECT_LT((l.angular_velocity - r.angular_velocity).norm(), 1e-6) << spec.name << " t=" << b;
      EXPECT_LT(AngleBetween(l.orientation, r.orientation), 1e-7) << spec.name << " t=" << b;
      EXPECT_LT((c.position - l.position).norm(), 1e-7);
    }
    // Velocity and acceleration are the derivatives of the positions,
    // angular velocity that of the orientation, inside every piece.
    const auto& br = tr.breakpoints();
    for (std::size_t k = 0; k + 1 < br.size(); ++k) {
      if (br[k + 1] - br[k] < 1e-3) continue;
      for (double u : {0.2, 0.5, 0.8}) {
        const double t = br[k] + u * (br[k + 1] - br[k]);
        const double h = 1e-4;
        const auto s = tr.Evaluate(t);
        const Vector3d dp = (tr.Evaluate(t + h).position - tr.Evaluate(t - h).position) / (2 * h);
        const Vector3d dv = (tr.Evaluate(t + h).linear_velocity - tr.Evaluate(t - h).linear_velocity) / (2 * h);
        const Vector3d dw = (tr.Evaluate(t + h).angular_velocity - tr.Evaluate(t - h).angular_velocity) / (2 * h);
        EXPECT_LT((dp - s.linear_velocity).norm(), 1e-7) << spec.name << " t=" << t;
        EXPECT_LT((dv - s.linear_acceleration).norm(), 1e-7) << spec.name << " t=" << t;
        EXPECT_LT((dw - s.angular_acceleration).norm(), 1e-7) << spec.name << " t=" << t;
        EXPECT_LT((NumericOmega(tr, t, h) - s.angular_velocity).norm(), 1e-7)
            << spec.name << " t=" << t;
        // And the angular velocity is the paper's.
        EXPECT_LT((s.angular_velocity - OmegaRef(spec, sched, t)).norm(), 1e-13);
      }
    }
  }
}

TEST(TrajectoryRotation, EndOfLongStretchAboutOneAxisIsExact) {
  // Segment 1 turns 90 deg about x over a long segment; the hand has turned
  // about x only until blend 1 starts, so the rotation there is exact:
  // angle = |omega_1| (t - tau_0) (blend 0 contributes |omega_1| tau_0).
  PathSpec spec = PaperExample();
  spec.orientations.clear();
  const Quaterniond q0(Eigen::AngleAxisd(0.3, Vector3d(0, 0, 1)));
  spec.orientations.push_back(q0);
  for (int i = 0; i < 5; ++i)
    spec.orientations.push_back(spec.orientations.back() *
                                Quaterniond(Eigen::AngleAxisd(spec.angles[i], spec.axes[i].normalized())));
  const Schedule sc = MakeSchedule({20, 8, 8, 8, 8}, {1, 1, 1, 1, 1, 1});
  const Trajectory tr(spec, sc);
  const double t = tr.corner_time(1) - 1.0;  // Start of blend 1.
  const double w1 = (kPi / 2) / 20.0;
  const Quaterniond exact = q0 * Quaterniond(Eigen::AngleAxisd(w1 * (t - 1.0), Vector3d::UnitX()));
  EXPECT_LT(AngleBetween(tr.Evaluate(t).orientation, exact), 1e-14);
  EXPECT_LT(AngleBetween(tr.Evaluate(t - 7.0).orientation,
                         q0 * Quaterniond(Eigen::AngleAxisd(w1 * (t - 8.0), Vector3d::UnitX()))),
            1e-14);
  // The full turn of segment 1 would be reached at c_1, which lies inside
  // blend 1; Omega^1 is 90 deg about x from Omega^0.
  EXPECT_NEAR(AngleBetween(exact, tr.corner_orientation(1)), w1 * 1.0, 1e-14);
}

TEST(TrajectoryRotation, SameFixedAxisLandsExactlyOnFinalOrientation) {
  PathSpec spec;
  spec.name = "same-axis";
  spec.positions = {Vector3d(0, 0, 0), Vector3d(10, 0, 0), Vector3d(10, 20, 0),
                    Vector3d(0, 20, 5)};
  const Vector3d axis = Vector3d(1, 2, 2) / 3.0;
  spec.axes = {axis, axis, axis};
  spec.angles = {1.1, 0.4, 2.0};
  spec.limits = {40, 20, 1, 1};
  const Schedule sc = MakeSchedule({3.0, 2.5, 4.0}, {0.7, 0.6, 0.9, 1.1});
  const Trajectory tr(spec, sc);
  const Quaterniond final_exact(Eigen::AngleAxisd(3.5, axis));
  const auto samples = tr.Sample(0.01);
  EXPECT_LT(AngleBetween(samples.back().orientation, final_exact), 2e-15);
  EXPECT_LT(AngleBetween(tr.Evaluate(tr.duration()).orientation, final_exact), 2e-15);
  const LimitReport rep = CheckLimits(spec, sc, 0.01);
  EXPECT_LT(rep.final_orientation_error_rad, 2e-15);
  EXPECT_LT(rep.final_position_error, 1e-14);
  for (double e : rep.segment_orientation_error) EXPECT_LT(e, 2e-15);
  // At any time the hand has turned by the integral of |omega| about axis.
  for (double t : {0.3, 1.0, 2.9, 3.5, 5.0, 8.7}) {
    const auto s = tr.Evaluate(t);
    const Eigen::AngleAxisd aa(s.orientation);
    // (AngleAxis keeps the angle in [0, pi], flipping the axis beyond.)
    EXPECT_LT(aa.axis().cross(axis).norm(), 1e-12) << t;
  }
}

TEST(TrajectoryRotation, DifferentAxesDeviateSlightlyAndMatchReference) {
  // The paper's example: blend 1 turns from x to y, where the rotations do
  // not commute, so the hand misses the final orientation a little.
  const PathSpec spec = PaperExample();
  for (const Schedule& sc :
       {MakeSchedule({8, 8, 8, 8, 8}, {1, 1, 1, 1, 1, 1}),
        MakeSchedule({3.784, 3.385, 2.924, 3.363, 3.363},
                     {0.940, 0.846, 0.731, 0.731, 0.841, 0.785})}) {
    const Trajectory tr(spec, sc);
    const Quaterniond ref = ReferenceOrientation(spec, sc, tr.breakpoints(),
                                                 tr.duration(), Quaterniond::Identity());
    const double err_eval = AngleBetween(tr.Evaluate(tr.duration()).orientation, ref);
    const auto samples = tr.Sample(0.01);
    const double err_sample = AngleBetween(samples.back().orientation, ref);
    // Magnus integration against a long-double RK4 reference.
    EXPECT_LT(err_eval, 1e-12);
    EXPECT_LT(err_sample, 1e-12);
    // Mid-trajectory as well, inside a non-commuting blend.
    const double tm = tr.corner_time(1) + 0.3;
    const Quaterniond ref_mid = ReferenceOrientation(spec, sc, tr.breakpoints(), tm,
                                                     Quaterniond::Identity());
    const double err_mid = AngleBetween(tr.Evaluate(tm).orientation, ref_mid);
    EXPECT_LT(err_mid, 1e-12);
    std::printf("[ orientation ] ET %.3f: |Magnus - RK4 reference| = %.2e (Evaluate), "
                "%.2e (Sample), %.2e (inside blend 1) rad\n",
                tr.duration(), err_eval, err_sample, err_mid);

    const LimitReport rep = CheckLimits(spec, sc, 0.01);
    EXPECT_GT(rep.final_orientation_error_rad, 1e-4);
    EXPECT_LT(rep.final_orientation_error_rad, 0.02);
    EXPECT_NEAR(rep.final_orientation_error_deg,
                rep.final_orientation_error_rad * 180.0 / kPi, 1e-12);
    EXPECT_LT(rep.final_position_error, 1e-12);
    // Only blend 1 mixes axes (x then y); blends 2, 3 stay about y and 4
    // starts from omega = 0, so the drift appears from segment 2 on and then
    // stays the same.
    ASSERT_EQ(rep.segment_orientation_error.size(), 5u);
    EXPECT_LT(rep.segment_orientation_error[0], 1e-14);
    EXPECT_GT(rep.segment_orientation_error[1], 1e-4);
    for (int i = 2; i < 5; ++i)
      EXPECT_NEAR(rep.segment_orientation_error[i], rep.segment_orientation_error[1], 1e-12);
    EXPECT_NEAR(rep.final_orientation_error_rad, rep.segment_orientation_error[4], 1e-12);
    std::printf("[ orientation ] ET %.3f: final orientation misses Omega^m by %.4f deg\n",
                tr.duration(), rep.final_orientation_error_deg);
  }
}

TEST(TrajectoryLimits, ExactlyActiveLimitsGiveRatioOne) {
  // Straight: D = 80, T = 2 -> |v| = 40 = K_v; tau = 1 -> |a| = 20 = K_a;
  // theta = 90 deg about z -> |omega| = pi/4 = K_omega, |alpha| = pi/8 = K_alpha.
  // tau_0 + tau_1 = T: no constant stretch at all.
  PathSpec spec;
  spec.positions = {Vector3d(0, 0, 0), Vector3d(0, 80, 0)};
  spec.axes = {Vector3d(0, 0, 1)};
  spec.angles = {kPi / 2};
  spec.limits = {40.0, 20.0, kPi / 4, kPi / 8};
  const Schedule sc = MakeSchedule({2.0}, {1.0, 1.0});
  const LimitReport rep = CheckLimits(spec, sc, 0.05);
  EXPECT_NEAR(rep.max_linear_velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_linear_acceleration_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_angular_velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_angular_acceleration_ratio, 1.0, 1e-12);
  EXPECT_TRUE(rep.within(1e-12));
  EXPECT_DOUBLE_EQ(rep.worst_time[0], 2.0);  // Top speed at the end of blend 0.
  EXPECT_DOUBLE_EQ(rep.worst_time[1], 0.0);
  EXPECT_DOUBLE_EQ(rep.worst_time[2], 2.0);
  EXPECT_DOUBLE_EQ(rep.worst_time[3], 0.0);
  EXPECT_DOUBLE_EQ(rep.duration, 4.0);
  // Single axis: lands exactly.
  EXPECT_LT(rep.final_orientation_error_rad, 1e-15);
}

TEST(TrajectoryLimits, HandComputedCornerRatios) {
  // v1 = (40,0,0), v2 = (0,30,0). Accelerations: blend 0: 40/(2*0.5) = 40,
  // blend 1: 50/(2*1.25) = 20, blend 2: 30/(2*0.75) = 20.
  // omega1 = pi/4 x, omega2 = pi/6 y: alpha: blend 0 (pi/4)/1,
  // blend 1 pi sqrt(1/16 + 1/36)/2.5, blend 2 (pi/6)/1.5.
  const PathSpec spec = Corner();
  const Schedule sc = MakeSchedule({2.0, 2.0}, {0.5, 1.25, 0.75});
  const LimitReport rep = CheckLimits(spec, sc, 0.01);
  EXPECT_NEAR(rep.max_linear_velocity_ratio, 40.0 / 50.0, 1e-12);
  EXPECT_NEAR(rep.max_linear_acceleration_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_angular_velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_angular_acceleration_ratio, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(rep.max_linear_velocity, 40.0);
  EXPECT_DOUBLE_EQ(rep.max_linear_acceleration, 40.0);
  EXPECT_DOUBLE_EQ(rep.worst_time[0], 1.0);
  EXPECT_DOUBLE_EQ(rep.worst_time[1], 0.0);
  EXPECT_TRUE(rep.within(1e-12));

  // Loosen K_a and K_alpha so that blend 1 is the worst corner.
  PathSpec loose = spec;
  loose.limits.linear_acceleration = 100.0;
  const Schedule sc2 = MakeSchedule({2.0, 2.0}, {1.0, 0.4, 1.0});
  // Blend 1 now: 50/(0.8) = 62.5; blend 0: 20, blend 2: 15.
  const LimitReport rep2 = CheckLimits(loose, sc2, 0.01);
  EXPECT_NEAR(rep2.max_linear_acceleration_ratio, 0.625, 1e-12);
  EXPECT_DOUBLE_EQ(rep2.worst_time[1], 1.0 + 2.0 - 0.4);
  const double alpha1 = kPi * std::sqrt(1.0 / 16 + 1.0 / 36) / 0.8;
  EXPECT_NEAR(rep2.max_angular_acceleration, std::max(alpha1, kPi / 4 / 2.0), 1e-12);
  EXPECT_NEAR(rep2.max_angular_acceleration_ratio,
              std::max(alpha1, kPi / 4 / 2.0) / (kPi / 4), 1e-12);
}

TEST(TrajectoryLimits, AccelerationViolationIsFlagged) {
  // Same corner with tau_1 = 0.5: |a| = 50/(2*0.5) = 50 > K_a = 40.
  const PathSpec spec = Corner();
  const Schedule sc = MakeSchedule({2.0, 2.0}, {0.5, 0.5, 0.75});
  const LimitReport rep = CheckLimits(spec, sc, 0.01);
  EXPECT_NEAR(rep.max_linear_acceleration_ratio, 1.25, 1e-12);
  EXPECT_DOUBLE_EQ(rep.worst_time[1], 0.5 + 2.0 - 0.5);
  EXPECT_FALSE(rep.within(1e-6));
  EXPECT_TRUE(rep.within(0.3));
  // Coarse sampling cannot hide it: the analytic per-piece maxima catch it.
  const LimitReport coarse = CheckLimits(spec, sc, 10.0);
  EXPECT_NEAR(coarse.max_linear_acceleration_ratio, 1.25, 1e-12);
  EXPECT_FALSE(coarse.within(1e-6));
}

TEST(TrajectoryLimits, PaperScheduleChecks) {
  // The paper's initial schedule is feasible; its DAPA-with-reset answer, as
  // printed to 3 decimals, sits on the angular acceleration limit of blend 1
  // (row (38)), which the rounding leaves 8e-5 over.
  const PathSpec spec = PaperExample();
  const LimitReport start = CheckLimits(
      spec, MakeSchedule({8, 8, 8, 8, 8}, {1, 1, 1, 1, 1, 1}), 0.01);
  EXPECT_TRUE(start.within(0.0));
  EXPECT_NEAR(start.max_angular_velocity_ratio, (kPi / 2 / 8) / (45 * kDeg), 1e-12);
  const LimitReport fin = CheckLimits(
      spec,
      MakeSchedule({3.784, 3.385, 2.924, 3.363, 3.363},
                   {0.940, 0.846, 0.731, 0.731, 0.841, 0.785}),
      0.01);
  const double w1 = (kPi / 2) / 3.784, w2 = (kPi / 6) / 3.385;  // x, then y.
  EXPECT_NEAR(fin.max_angular_acceleration_ratio,
              std::hypot(w1, w2) / (2 * 0.846) / (15 * kDeg), 1e-12);
  EXPECT_NEAR(fin.worst_time[3], 0.940 + 3.784 - 0.846, 1e-12);
  EXPECT_TRUE(fin.within(1e-3));
  EXPECT_GT(fin.max_angular_acceleration_ratio, 1.0);
}

TEST(TrajectoryLimits, CornerDeviationFormulaVsMeasured) {
  // Symmetric corner: |v1| = |v2| = 30, tau_1 = 0.8: the closest approach is
  // at c_1 and equals |v2 - v1| tau / 4 = 30 sqrt(2) 0.8 / 4.
  PathSpec sym;
  sym.positions = {Vector3d(0, 0, 0), Vector3d(60, 0, 0), Vector3d(60, 60, 0)};
  sym.limits = {100, 100, 1, 1};
  const LimitReport rs = CheckLimits(sym, MakeSchedule({2, 2}, {0.5, 0.8, 0.5}), 0.01);
  ASSERT_EQ(rs.corner_deviation.size(), 3u);
  EXPECT_NEAR(rs.corner_deviation[1], 30 * std::sqrt(2.0) * 0.8 / 4, 1e-12);
  EXPECT_NEAR(rs.corner_deviation_measured[1], rs.corner_deviation[1], 1e-10);
  // End corners: the formula is the lag behind the nominal motion, while the
  // hand starts and stops on the corner.
  EXPECT_NEAR(rs.corner_deviation[0], 30 * 0.5 / 4, 1e-12);
  EXPECT_EQ(rs.corner_deviation_measured[0], 0.0);
  EXPECT_NEAR(rs.corner_deviation_measured[2], 0.0, 1e-12);

  // Asymmetric corner: measured <= formula, and matches a dense brute force.
  const PathSpec spec = Corner();
  const Schedule sc = MakeSchedule({2.0, 2.0}, {0.5, 1.25, 0.75});
  const LimitReport ra = CheckLimits(spec, sc, 0.01);
  EXPECT_NEAR(ra.corner_deviation[1], 50 * 1.25 / 4, 1e-12);
  EXPECT_LT(ra.corner_deviation_measured[1], ra.corner_deviation[1]);
  const Trajectory tr(spec, sc);
  double brute = 1e300;
  for (int i = 0; i <= 200000; ++i) {
    const double t = tr.corner_time(1) - 1.25 + 2.5 * i / 200000.0;
    brute = std::min(brute, (tr.Position(t) - spec.positions[1]).norm());
  }
  EXPECT_NEAR(ra.corner_deviation_measured[1], brute, 1e-8);
  EXPECT_LE(ra.corner_deviation_measured[1], brute + 1e-14);
  // Orientation analogue: |omega2 - omega1| tau / 4.
  EXPECT_NEAR(ra.corner_orientation_deviation[1],
              kPi * std::sqrt(1.0 / 16 + 1.0 / 36) * 1.25 / 4, 1e-12);
}

TEST(TrajectorySchedule, BadSchedulesThrow) {
  const PathSpec spec = Corner();
  auto expect_throw = [&](const Schedule& sc, const std::string& needle) {
    try {
      const Trajectory tr(spec, sc);
      ADD_FAILURE() << "no throw, expected: " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_throw(MakeSchedule({2.0}, {0.5, 0.5, 0.5}), "segment times");
  expect_throw(MakeSchedule({2.0, 2.0}, {0.5, 0.5}), "blend half-times");
  expect_throw(MakeSchedule({2.0, -1.0}, {0.5, 0.5, 0.5}), "T_2");
  expect_throw(MakeSchedule({0.0, 2.0}, {0.5, 0.5, 0.5}), "T_1");
  expect_throw(MakeSchedule({2.0, std::nan("")}, {0.5, 0.5, 0.5}), "T_2");
  expect_throw(MakeSchedule({2.0, INFINITY}, {0.5, 0.5, 0.5}), "T_2");
  expect_throw(MakeSchedule({2.0, 2.0}, {0.5, 0.0, 0.5}), "tau_1");
  expect_throw(MakeSchedule({2.0, 2.0}, {0.5, 0.5, -0.5}), "tau_2");
  expect_throw(MakeSchedule({2.0, 2.0}, {0.5, std::nan(""), 0.5}), "tau_1");
  expect_throw(MakeSchedule({2.0, 2.0}, {1.5, 0.6, 0.5}), "overlap");
  expect_throw(MakeSchedule({2.0, 2.0}, {0.5, 1.0, 1.0 + 1e-6}), "overlap");
  // Exactly touching blends are fine.
  EXPECT_NO_THROW(Trajectory(spec, MakeSchedule({2.0, 2.0}, {1.0, 1.0, 1.0})));
  EXPECT_THROW((void)CheckLimits(spec, MakeSchedule({2.0}, {1.0}), 0.1),
               std::invalid_argument);

  PathSpec one_point;
  one_point.positions = {Vector3d::Zero()};
  EXPECT_THROW(Trajectory(one_point, Schedule{}), std::invalid_argument);
  PathSpec bad_axes = spec;
  bad_axes.axes.pop_back();
  EXPECT_THROW(Trajectory(bad_axes, MakeSchedule({2, 2}, {1, 1, 1})), std::invalid_argument);
  PathSpec zero_axis = spec;
  zero_axis.axes[0] = Vector3d::Zero();
  EXPECT_THROW(Trajectory(zero_axis, MakeSchedule({2, 2}, {1, 1, 1})), std::invalid_argument);

  const Trajectory tr(spec, MakeSchedule({2, 2}, {1, 1, 1}));
  EXPECT_THROW((void)tr.Sample(0.0), std::invalid_argument);
  EXPECT_THROW((void)tr.Sample(-1.0), std::invalid_argument);
  EXPECT_THROW((void)tr.Sample(std::nan("")), std::invalid_argument);
  EXPECT_THROW((void)tr.Sample(1e-12), std::invalid_argument);  // Too many.
  EXPECT_THROW((void)tr.Evaluate(std::nan("")), std::invalid_argument);
}

// The same schedule slowed down by `scale`: the hand goes through the same
// orientations, each at scale times the time.
Schedule Scaled(const Schedule& sc, double scale) {
  Schedule out = sc;
  for (double& T : out.segment_times) T *= scale;
  for (double& tau : out.blend_half_times) tau *= scale;
  return out;
}

TEST(TrajectoryRotation, CostAndAccuracyDoNotDependOnTheTimeScale) {
  // Issue 4 of docs/reliability.md: blends were integrated in steps of at
  // most 2 ms, so ET = 3.3e8 s took hours. The orientation path does not
  // depend on the time scale; neither may the work or the answer.
  const PathSpec spec = PaperExample();
  const Schedule base = MakeSchedule({3.784, 3.385, 2.924, 3.363, 3.363},
                                     {0.940, 0.846, 0.731, 0.731, 0.841, 0.785});
  const Trajectory ref(spec, base);
  const Quaterniond rk4 = ReferenceOrientation(spec, base, ref.breakpoints(),
                                               ref.duration(), Quaterniond::Identity());
  for (const double scale : {1e-6, 1e-3, 1e3, 1e8, 1e12}) {
    const Schedule sc = Scaled(base, scale);
    const auto t0 = std::chrono::steady_clock::now();
    const Trajectory tr(spec, sc);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 1.0) << "scale " << scale;  // Old code at 1e8: hours.
    EXPECT_LT(AngleBetween(tr.Evaluate(tr.duration()).orientation, rk4), 1e-12)
        << "scale " << scale;
    // Inside the non-commuting blend 1, at the same relative time.
    const double tm = ref.corner_time(1) + 0.3;
    EXPECT_LT(AngleBetween(tr.Evaluate(tm * scale).orientation,
                           ref.Evaluate(tm).orientation),
              1e-12)
        << "scale " << scale;
    // Sampling at a step proportional to ET is as cheap, and CheckLimits
    // (which samples, too) gives the same orientation figures.
    const auto samples = tr.Sample(tr.duration() / 400);
    EXPECT_LT(AngleBetween(samples.back().orientation, rk4), 1e-12) << "scale " << scale;
    const LimitReport rep = CheckLimits(spec, sc, tr.duration() / 400);
    const LimitReport rep1 = CheckLimits(spec, base, ref.duration() / 400);
    EXPECT_NEAR(rep.final_orientation_error_rad, rep1.final_orientation_error_rad, 1e-12);
    EXPECT_NEAR(rep.max_angular_velocity * scale, rep1.max_angular_velocity, 1e-12);
  }
}

TEST(TrajectorySampling, TooManySamplesIsAClearErrorWithTheSmallestStep) {
  const PathSpec spec = PaperExample();
  const Trajectory tr(spec, Scaled(MakeSchedule({8, 8, 8, 8, 8}, {1, 1, 1, 1, 1, 1}), 1e8));
  try {
    (void)tr.Sample(0.01);  // 4.2e11 samples.
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("more than 50000000"), std::string::npos) << what;
    EXPECT_NE(what.find("use dt >= "), std::string::npos) << what;
    // The step it suggests does fit.
    const double dt = std::stod(what.substr(what.find("use dt >= ") + 10));
    EXPECT_NO_THROW((void)CheckLimits(spec, Scaled(MakeSchedule({8, 8, 8, 8, 8},
                                                                {1, 1, 1, 1, 1, 1}), 1e8),
                                      dt * 100));
    EXPECT_GT(dt, tr.duration() / 5e7 * 0.999);
    EXPECT_LT(dt, tr.duration() / 5e7 * 1.001);
  }
}

TEST(TrajectorySchedule, AbsurdRotationsThrowInsteadOfRunningForHours) {
  // 1e7 rad in one segment, then a different axis: ~1e10 sub-steps.
  PathSpec spec = Corner();
  spec.angles = {1e7, 1e7};
  try {
    const Trajectory tr(spec, MakeSchedule({2, 2}, {1, 1, 1}));
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sub-steps"), std::string::npos) << e.what();
  }
  // About one axis the rotations commute: exact, no sub-steps, accepted.
  spec.axes = {Vector3d::UnitZ(), Vector3d::UnitZ()};
  EXPECT_NO_THROW(Trajectory(spec, MakeSchedule({2, 2}, {1, 1, 1})));
}

// Straight line along x through p^1 = (50, 0, 0), T = 1.25, 1.25: the same
// velocity (40, 0, 0) on both segments; both rotate about z at 0.4 rad/s.
PathSpec Collinear() {
  PathSpec s;
  s.name = "collinear";
  s.positions = {Vector3d(0, 0, 0), Vector3d(50, 0, 0), Vector3d(100, 0, 0)};
  s.axes = {Vector3d::UnitZ(), Vector3d::UnitZ()};
  s.angles = {0.5, 0.5};
  s.limits = {40.0, 20.0, 1.0, 1.0};
  return s;
}

TEST(TrajectorySchedule, ZeroBlendWhereNothingChangesIsAnInstant) {
  // Issue 5 of docs/reliability.md: tau_1 = 0 needs no acceleration here.
  const PathSpec spec = Collinear();
  const Schedule sc = MakeSchedule({1.25, 1.25}, {1.0, 0.0, 1.0});
  const Trajectory tr(spec, sc);
  EXPECT_EQ(tr.corner_time(1), 2.25);
  for (const double t : {2.25 - 1e-9, 2.25, 2.25 + 1e-9}) {
    const TrajectorySample s = tr.Evaluate(t);
    EXPECT_NEAR(s.position.x(), 50.0 + 40.0 * (t - 2.25), 1e-12) << t;
    EXPECT_EQ(s.linear_velocity, Vector3d(40, 0, 0)) << t;
    EXPECT_EQ(s.linear_acceleration, Vector3d::Zero()) << t;
    EXPECT_NEAR((s.angular_velocity - Vector3d(0, 0, 0.4)).norm(), 0.0, 1e-15) << t;
    EXPECT_EQ(s.angular_acceleration, Vector3d::Zero()) << t;
    EXPECT_NEAR(tr.Position(t).x(), s.position.x(), 1e-12) << t;
  }
  for (const TrajectorySample& s : tr.Sample(0.01)) {
    EXPECT_TRUE(s.position.allFinite() && s.linear_velocity.allFinite() &&
                s.linear_acceleration.allFinite() && s.orientation.coeffs().allFinite())
        << s.t;
  }
  const LimitReport rep = CheckLimits(spec, sc, 0.01);
  EXPECT_NEAR(rep.max_linear_velocity_ratio, 1.0, 1e-12);
  EXPECT_NEAR(rep.max_linear_acceleration_ratio, 1.0, 1e-12);  // Blends 0, 2.
  EXPECT_NEAR(rep.max_angular_acceleration, 0.4 / 2.0, 1e-12);
  EXPECT_EQ(rep.corner_deviation[1], 0.0);
  EXPECT_NEAR(rep.corner_deviation_measured[1], 0.0, 1e-12);
  EXPECT_LT(rep.final_orientation_error_rad, 1e-14);  // One axis: exact.
  EXPECT_LT(rep.final_position_error, 1e-12);
  EXPECT_TRUE(rep.within(1e-12));

  // Equal to 1e-12 relative is equal.
  PathSpec nearly = spec;
  nearly.positions[2].x() = 100.0 + 50.0 * 1e-13;
  EXPECT_NO_THROW(Trajectory(nearly, sc));

  // A zero-length last segment: v^m = v^{m+1} = 0, so tau_m = 0 too.
  PathSpec stop = spec;
  stop.positions[2] = stop.positions[1];
  stop.angles[1] = 0.0;
  const Schedule sc_stop = MakeSchedule({2.5, 1.0}, {1.0, 1.0, 0.0});
  const Trajectory tr_stop(stop, sc_stop);
  EXPECT_EQ(tr_stop.duration(), 4.5);
  const TrajectorySample end = tr_stop.Evaluate(tr_stop.duration());
  EXPECT_EQ(end.position, stop.positions[2]);
  EXPECT_EQ(end.linear_velocity, Vector3d::Zero());
  EXPECT_EQ(end.linear_acceleration, Vector3d::Zero());
  // 0 -> 20 and 20 -> 0 over 2 s each.
  EXPECT_NEAR(CheckLimits(stop, sc_stop, 0.01).max_linear_acceleration_ratio, 0.5, 1e-12);
}

TEST(TrajectorySchedule, ZeroBlendWhereSomethingChangesStillThrows) {
  auto expect_tau_throw = [](const PathSpec& spec, const Schedule& sc, const std::string& needle) {
    try {
      const Trajectory tr(spec, sc);
      ADD_FAILURE() << "no throw, expected: " << needle;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(needle + " = 0 must be finite and > 0"), std::string::npos) << what;
      EXPECT_NE(what.find("do not change at corner"), std::string::npos) << what;
    }
  };
  const PathSpec spec = Collinear();
  // Speed changes (T differ): 40 -> 25.
  expect_tau_throw(spec, MakeSchedule({1.25, 2.0}, {1.0, 0.0, 1.0}), "tau_1");
  // Same velocity, angular velocity changes.
  PathSpec turn = spec;
  turn.angles[1] = 0.6;
  expect_tau_throw(turn, MakeSchedule({1.25, 1.25}, {1.0, 0.0, 1.0}), "tau_1");
  PathSpec axis = spec;
  axis.axes[1] = Vector3d::UnitY();
  expect_tau_throw(axis, MakeSchedule({1.25, 1.25}, {1.0, 0.0, 1.0}), "tau_1");
  // 1e-9 relative is a change.
  PathSpec slightly = spec;
  slightly.positions[2].x() = 100.0 + 50.0 * 1e-9;
  expect_tau_throw(slightly, MakeSchedule({1.25, 1.25}, {1.0, 0.0, 1.0}), "tau_1");
  // The end corners start from / stop at rest.
  expect_tau_throw(spec, MakeSchedule({1.25, 1.25}, {0.0, 0.5, 0.5}), "tau_0");
  expect_tau_throw(spec, MakeSchedule({1.25, 1.25}, {0.5, 0.5, 0.0}), "tau_2");
}

TEST(TrajectorySampling, ManySegmentsEvaluateMatchesSample) {
  // A long zigzag: Evaluate (binary search, fresh integration) and Sample
  // (marching) agree everywhere.
  PathSpec spec;
  const int m = 400;
  for (int j = 0; j <= m; ++j)
    spec.positions.emplace_back(10.0 * j, (j % 2) * 7.0, 0.1 * j);
  for (int i = 0; i < m; ++i) {
    spec.axes.push_back(i % 3 == 0 ? Vector3d::UnitX() : i % 3 == 1 ? Vector3d::UnitY() : Vector3d(1, 1, 1).normalized());
    spec.angles.push_back(0.2 + 0.001 * i);
  }
  spec.limits = {40, 20, 1, 1};
  Schedule sc;
  for (int i = 0; i < m; ++i) sc.segment_times.push_back(1.0 + 0.25 * (i % 4));
  for (int j = 0; j <= m; ++j) sc.blend_half_times.push_back(0.25);
  const Trajectory tr(spec, sc);
  const auto samples = tr.Sample(0.37);
  ASSERT_GT(samples.size(), 1000u);
  for (std::size_t i = 0; i < samples.size(); i += 13) {
    const auto e = tr.Evaluate(samples[i].t);
    EXPECT_EQ(e.position, samples[i].position);
    EXPECT_EQ(e.linear_velocity, samples[i].linear_velocity);
    EXPECT_LT(AngleBetween(e.orientation, samples[i].orientation), 1e-12);
  }
  EXPECT_EQ(samples.back().t, tr.duration());
}

TEST(TrajectoryCsv, HeaderRowsAndUnits) {
  const PathSpec spec = Corner();
  const Trajectory tr(spec, MakeSchedule({2.0, 2.0}, {0.5, 1.25, 0.75}));
  const auto samples = tr.Sample(0.1);
  for (AngleUnit unit : {AngleUnit::kRadians, AngleUnit::kDegrees}) {
    std::ostringstream out;
    WriteSamplesCsv(out, samples, unit);
    std::istringstream in(out.str());
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line,
              "t,x,y,z,qw,qx,qy,qz,vx,vy,vz,speed,ax,ay,az,accel,wx,wy,wz,"
              "angular_speed,alpha_x,alpha_y,alpha_z,angular_accel");
    std::size_t rows = 0;
    while (std::getline(in, line)) {
      std::vector<double> f;
      std::stringstream ls(line);
      std::string cell;
      while (std::getline(ls, cell, ',')) f.push_back(std::stod(cell));
      ASSERT_EQ(f.size(), 24u) << line;
      const auto& s = samples[rows];
      EXPECT_NEAR(f[0], s.t, 1e-12);
      EXPECT_NEAR(f[11], s.linear_velocity.norm(), 1e-12);
      const double k = unit == AngleUnit::kDegrees ? 180.0 / kPi : 1.0;
      EXPECT_NEAR(f[19], k * s.angular_velocity.norm(), 1e-12);
      EXPECT_NEAR(f[23], k * s.angular_acceleration.norm(), 1e-12);
      ++rows;
    }
    EXPECT_EQ(rows, samples.size());
  }
  PathSpec deg = spec;
  deg.angle_unit = "deg";
  EXPECT_EQ(AngleUnitOf(deg), AngleUnit::kDegrees);
  EXPECT_EQ(AngleUnitOf(spec), AngleUnit::kRadians);
}

}  // namespace
}  // namespace slp::path
