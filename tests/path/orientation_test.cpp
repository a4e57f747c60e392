// Orientation geometry: the three input forms and robust axis-angle.
#include "slp/path/orientation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace slp::path {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

// Z-X-Z written out by hand (not through Eigen's AngleAxis).
Eigen::Matrix3d HandEulerZXZ(double a, double b, double g) {
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b),
               sb = std::sin(b), cg = std::cos(g), sg = std::sin(g);
  Eigen::Matrix3d r;
  r << ca * cg - sa * cb * sg, -ca * sg - sa * cb * cg, sa * sb,  //
      sa * cg + ca * cb * sg, -sa * sg + ca * cb * cg, -ca * sb,   //
      sb * sg, sb * cg, cb;
  return r;
}

Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

TEST(Orientation, EulerZXZMatchesHandBuiltMatrix) {
  for (const auto& [a, b, g] :
       {std::tuple{0.3, -1.1, 2.4}, std::tuple{0.0, 0.0, 0.0},
        std::tuple{kPi / 2, kPi / 2, 0.0}, std::tuple{-2.9, 3.0, 1e-9}}) {
    const Eigen::Matrix3d r = RotationFromEulerZXZ(a, b, g);
    EXPECT_LT((r - HandEulerZXZ(a, b, g)).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((r - Rz(a) * Rx(b) * Rz(g)).cwiseAbs().maxCoeff(), 1e-15);
  }
  // beta turns about the rotated x axis: alpha = 90 deg takes x0 to y0, so
  // beta = 90 deg then tips the approach vector a from z0 to +x0.
  const Eigen::Matrix3d r = RotationFromEulerZXZ(kPi / 2, kPi / 2, 0.0);
  EXPECT_LT((r.col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((r.col(0) - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(Orientation, QuaternionIsNormalisedAndZeroRejected) {
  const Eigen::Matrix3d r = RotationFromQuaternion(2.0, 0.0, 0.0, 0.0);
  EXPECT_LT((r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  const double h = std::sqrt(0.5);
  const Eigen::Matrix3d rx = RotationFromQuaternion(3 * h, 3 * h, 0, 0);
  EXPECT_LT((rx - Rx(kPi / 2)).cwiseAbs().maxCoeff(), 1e-15);
  try {
    (void)QuaternionFromWxyz(0, 0, 0, 0);
    FAIL() << "zero quaternion accepted";
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "zero quaternion");
  }
  EXPECT_THROW((void)QuaternionFromWxyz(NAN, 0, 0, 1), PathError);
}

TEST(Orientation, MatrixValidation) {
  EXPECT_NO_THROW((void)RotationFromMatrix(Rz(0.7) * Rx(-0.2)));
  Eigen::Matrix3d noisy = Rz(0.7);
  noisy(0, 1) += 3e-7;  // within the 1e-6 tolerance
  const Eigen::Matrix3d cleaned = RotationFromMatrix(noisy);
  EXPECT_LT((cleaned.transpose() * cleaned - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
  Eigen::Matrix3d skewed = Rz(0.7);
  skewed(0, 1) += 1e-4;
  EXPECT_THROW((void)RotationFromMatrix(skewed), PathError);
  EXPECT_THROW((void)RotationFromMatrix(2.0 * Eigen::Matrix3d::Identity()),
               PathError);
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  try {
    (void)RotationFromMatrix(reflection);
    FAIL() << "reflection accepted";
  } catch (const PathError& e) {
    EXPECT_NE(std::string(e.what()).find("reflection"), std::string::npos);
  }
}

TEST(Orientation, HandComputedAxisAngles) {
  // 90 deg about x, in each input form.
  const Eigen::Matrix3d rx90 = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1,
                                0)
                                   .finished();
  const double h = std::sqrt(0.5);
  for (const Eigen::Matrix3d& r :
       {Eigen::Matrix3d(rx90), RotationFromQuaternion(h, h, 0, 0),
        RotationFromEulerZXZ(0, kPi / 2, 0), RotationFromMatrix(rx90)}) {
    EXPECT_LT((r - rx90).cwiseAbs().maxCoeff(), 1e-15);
  }
  {
    const AxisAngle t = RelativeAxisAngle(Eigen::Matrix3d::Identity(), rx90);
    EXPECT_NEAR(t.angle, kPi / 2, 1e-15);
    EXPECT_LT((t.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  }
  {
    const AxisAngle t =
        RelativeAxisAngle(Eigen::Quaterniond::Identity(),
                          QuaternionFromWxyz(h, h, 0, 0));
    EXPECT_NEAR(t.angle, kPi / 2, 1e-15);
    EXPECT_LT((t.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  }
  {
    // Euler (0, 90, 0) is Rx(90); Euler (90, 0, 0) and (0, 0, 90) are both
    // 90 deg about z, so the turn between them is zero.
    const AxisAngle t = RelativeAxisAngle(Eigen::Matrix3d::Identity(),
                                          RotationFromEulerZXZ(0, kPi / 2, 0));
    EXPECT_NEAR(t.angle, kPi / 2, 1e-15);
    EXPECT_LT((t.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
    const AxisAngle none =
        RelativeAxisAngle(RotationFromEulerZXZ(kPi / 2, 0, 0),
                          RotationFromEulerZXZ(0, 0, kPi / 2),
                          Eigen::Vector3d(0, 2, 0));
    EXPECT_EQ(none.angle, 0.0);
    EXPECT_EQ(none.axis, Eigen::Vector3d::UnitY());  // the (normalised) hint
  }
  {
    // Turn about the HAND axis: from Omega0 = Rz(90), 90 deg about hand x
    // (which is world y) gives Omega1 = Rz(90) Rx(90).
    const Eigen::Matrix3d omega0 = Rz(kPi / 2);
    const Eigen::Matrix3d omega1 = omega0 * Rx(kPi / 2);
    const AxisAngle t = RelativeAxisAngle(omega0, omega1);
    EXPECT_NEAR(t.angle, kPi / 2, 1e-15);
    EXPECT_LT((t.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  }
  {
    // Half turns: pi about x and about (0,1,1)/sqrt2.
    const AxisAngle tx = AxisAngleOf(
        Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()));
    EXPECT_NEAR(tx.angle, kPi, 1e-15);
    EXPECT_LT((tx.axis - Eigen::Vector3d::UnitX()).norm(), 1e-15);
    const Eigen::Matrix3d r =
        (Eigen::Matrix3d() << -1, 0, 0, 0, 0, 1, 0, 1, 0).finished();
    const AxisAngle t = AxisAngleOf(r);
    EXPECT_NEAR(t.angle, kPi, 1e-15);
    EXPECT_LT((t.axis - Eigen::Vector3d(0, h, h)).norm(), 1e-15);
  }
  {
    // No turn and no hint: (0,0,1).
    const AxisAngle t = AxisAngleOf(Eigen::Matrix3d::Identity());
    EXPECT_EQ(t.angle, 0.0);
    EXPECT_EQ(t.axis, Eigen::Vector3d::UnitZ());
  }
}

TEST(Orientation, HalfTurnSignIsDeterministic) {
  const Eigen::Vector3d a = Eigen::Vector3d(-1, 2, -3).normalized();
  const Eigen::Matrix3d r = 2.0 * a * a.transpose() -
                            Eigen::Matrix3d::Identity();  // pi about +-a
  const AxisAngle with_plus = AxisAngleOf(r, a);
  const AxisAngle with_minus = AxisAngleOf(r, -a);
  const AxisAngle without = AxisAngleOf(r);
  EXPECT_NEAR(with_plus.angle, kPi, 1e-15);
  EXPECT_LT((with_plus.axis - a).norm(), 1e-15);
  EXPECT_LT((with_minus.axis + a).norm(), 1e-15);
  // Largest component (|-3|) made positive.
  EXPECT_LT((without.axis + a).norm(), 1e-15);
  // The same from the quaternion form, whatever its overall sign.
  const Eigen::Quaterniond q(0.0, a.x(), a.y(), a.z());
  const Eigen::Quaterniond minus_q(0.0, -a.x(), -a.y(), -a.z());
  EXPECT_LT((AxisAngleOf(q, a).axis - a).norm(), 1e-15);
  EXPECT_LT((AxisAngleOf(minus_q, a).axis - a).norm(), 1e-15);
  EXPECT_LT((AxisAngleOf(q).axis - AxisAngleOf(minus_q).axis).norm(), 1e-15);
}

// The relative turn is recovered accurately from every orientation form at
// and near the singular angles 0 and pi, starting from a general Omega^0.
TEST(Orientation, RelativeAxisAngleNearSingularAngles) {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);  // test data only
  const double angles[] = {0.0,        1e-11,     1e-8,  1e-4, 0.5,
                           kPi / 2,    3.0,       kPi - 1e-4,
                           kPi - 1e-8, kPi - 1e-12};
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d axis =
        Eigen::Vector3d(u(engine), u(engine), u(engine)).normalized();
    const Eigen::Matrix3d omega0 =
        RotationFromEulerZXZ(3 * u(engine), 3 * u(engine), 3 * u(engine));
    const Eigen::Quaterniond q0(omega0);
    for (double angle : angles) {
      const Eigen::Quaterniond turn(Eigen::AngleAxisd(angle, axis));
      const Eigen::Quaterniond q1 = q0 * turn;
      const Eigen::Matrix3d omega1 = omega0 * AxisRotation(axis, angle);
      // Quaternions carry the turn to full relative precision; matrices to
      // about 1e-16 absolute in each entry, so the axis of a tiny turn is
      // good to ~1e-16/angle.
      const struct {
        AxisAngle got;
        double angle_tolerance;
        double axis_tolerance;
        const char* form;
      } cases[] = {
          {RelativeAxisAngle(q0, q1, axis), 4e-16 + 1e-12 * angle,
           angle > 0 ? 4e-16 / angle + 1e-14 : 0, "quaternion"},
          {RelativeAxisAngle(omega0, omega1, axis), 2e-15,
           angle > 0 ? 4e-15 / angle + 1e-14 : 0, "matrix"},
          {RelativeAxisAngle(Eigen::Matrix3d(q0.toRotationMatrix()),
                             Eigen::Matrix3d(q1.toRotationMatrix()), axis),
           2e-15, angle > 0 ? 4e-15 / angle + 1e-14 : 0, "quaternion->matrix"},
      };
      for (const auto& c : cases) {
        SCOPED_TRACE(std::string(c.form) + " angle " + std::to_string(angle));
        if (angle < kZeroAngle) {
          EXPECT_EQ(c.got.angle, 0.0);
          EXPECT_LT((c.got.axis - axis).norm(), 1e-15);  // the hint
          continue;
        }
        EXPECT_NEAR(c.got.angle, angle, c.angle_tolerance);
        EXPECT_NEAR(c.got.axis.norm(), 1.0, 1e-15);
        // Near pi the axis must keep its sign (the turn is not pi yet).
        EXPECT_LT((c.got.axis - axis).norm(), c.axis_tolerance);
      }
    }
  }
}

TEST(Orientation, ComposeIsAboutHandAxesAndInvertible) {
  const std::vector<Eigen::Vector3d> axes = {
      Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
      Eigen::Vector3d(1, 1, 0).normalized(), Eigen::Vector3d::UnitZ()};
  const std::vector<double> angles = {kPi / 2, kPi / 2, 2.0, 0.0};
  const auto orientations = ComposeOrientations(axes, angles);
  ASSERT_EQ(orientations.size(), 5u);
  EXPECT_LT((orientations[2].toRotationMatrix() -
             Rx(kPi / 2) * AxisRotation(Eigen::Vector3d::UnitY(), kPi / 2))
                .cwiseAbs()
                .maxCoeff(),
            1e-15);
  std::vector<Eigen::Vector3d> got_axes;
  std::vector<double> got_angles;
  AxesAnglesFromOrientations(orientations, got_axes, got_angles);
  ASSERT_EQ(got_axes.size(), 4u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(got_angles[i], angles[i], 1e-15);
    EXPECT_LT((got_axes[i] - axes[i]).norm(), 1e-15);
  }
  // The zero turn keeps the previous axis.
  EXPECT_EQ(got_angles[3], 0.0);
  EXPECT_LT((got_axes[3] - axes[2]).norm(), 1e-15);
}

}  // namespace
}  // namespace slp::path
