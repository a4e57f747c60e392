#include "random_paths.h"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "slp/path/orientation.h"

namespace validate {
namespace {

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Range(double lo, double hi) { return lo + (hi - lo) * Next(); }
  /// 10^Range(lo, hi).
  double LogRange(double lo, double hi) { return std::pow(10.0, Range(lo, hi)); }
  int Between(int lo, int hi) { return lo + static_cast<int>(Next() * (hi - lo + 1)); }
  bool Chance(double p) { return Next() < p; }
  Eigen::Vector3d UnitVector() {
    for (;;) {
      const Eigen::Vector3d v(Range(-1, 1), Range(-1, 1), Range(-1, 1));
      const double r2 = v.squaredNorm();
      if (r2 > 1e-6 && r2 <= 1.0) return v / std::sqrt(r2);
    }
  }
  /// A unit vector, sometimes exactly a coordinate axis.
  Eigen::Vector3d Direction() {
    if (Chance(0.1)) {
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[Between(0, 2)] = Chance(0.5) ? 1.0 : -1.0;
      return e;
    }
    return UnitVector();
  }

 private:
  std::mt19937_64 engine_;
};

constexpr double kPi = std::numbers::pi;

}  // namespace

bool RotationsCommute(const slp::path::PathSpec& spec) {
  const Eigen::Vector3d* first = nullptr;
  for (std::size_t i = 0; i < spec.angles.size(); ++i) {
    if (spec.angles[i] == 0.0) continue;
    if (first == nullptr) {
      first = &spec.axes[i];
      continue;
    }
    if (first->cross(spec.axes[i]).norm() > 1e-15) return false;
  }
  return true;
}

slp::path::PathSpec RandomValidationPath(std::uint64_t seed, std::uint64_t index,
                                         RandomPathInfo* info) {
  Random r(SplitMix(SplitMix(seed) ^ index));
  const int m = r.Between(2, 50);
  slp::path::PathSpec spec;
  spec.name = "validation path (seed=" + std::to_string(seed) + ", index=" + std::to_string(index) +
              ")";
  spec.angle_unit = r.Chance(0.5) ? "deg" : "rad";

  // Limits: each spans several decades; their ratios (time scales K_v/K_a,
  // K_omega/K_alpha) span six.
  spec.limits.linear_velocity = r.LogRange(-2, 3);
  spec.limits.linear_acceleration = spec.limits.linear_velocity * r.LogRange(-3, 3);
  spec.limits.angular_velocity = r.LogRange(-2, 1.5);
  spec.limits.angular_acceleration = spec.limits.angular_velocity * r.LogRange(-3, 3);
  spec.blend_ratio = r.Chance(0.3) ? static_cast<double>(r.Between(2, 10)) : r.Range(2.0, 10.0);

  // Segment lengths: one scale for the path (1e-3..1e3), each segment within
  // a spread of up to six decades around it, clipped to 1e-3..1e3.
  const double scale = r.Range(-3, 3);
  const double spread = r.Chance(0.3) ? 0.0 : r.Range(0, 3);
  const double zero_length_share = r.Chance(0.3) ? r.Range(0, 0.3) : 0.0;
  const double zero_turn_share = r.Chance(0.7) ? r.Range(0, 0.8) : 0.0;
  const double collinear_share = r.Range(0, 0.6);
  const double reversal_share = r.Chance(0.4) ? r.Range(0, 0.3) : 0.0;
  const double near_pi_share = r.Chance(0.3) ? r.Range(0, 0.5) : 0.0;
  const bool one_axis = r.Chance(0.2);  // rotations commute
  const bool pure_translation = r.Chance(0.1);
  const double max_angle = r.Chance(0.5) ? kPi : r.LogRange(-6, std::log10(kPi));
  const Eigen::Vector3d common_axis = r.Direction();

  spec.positions.reserve(m + 1);
  spec.positions.push_back(r.Chance(0.5) ? Eigen::Vector3d::Zero()
                                         : Eigen::Vector3d(r.Range(-1e3, 1e3), r.Range(-1e3, 1e3),
                                                           r.Range(-1e3, 1e3)));
  Eigen::Vector3d direction = r.Direction();
  Eigen::Vector3d axis = r.Direction();
  for (int i = 0; i < m; ++i) {
    // Direction: collinear (exact or within 1e-12..1e-2 rad), reversed, or new.
    if (i > 0 && r.Chance(collinear_share)) {
      if (r.Chance(0.5)) {
        const Eigen::Vector3d wobble = r.LogRange(-12, -2) * r.UnitVector();
        direction = (direction + wobble).normalized();
      }
    } else if (i > 0 && r.Chance(reversal_share)) {
      direction = -direction;
    } else {
      direction = r.Direction();
    }
    double length = std::pow(10.0, std::clamp(scale + r.Range(-spread, spread), -3.0, 3.0));
    if (r.Chance(0.05)) length = r.Chance(0.5) ? 1e-3 : 1e3;

    // Turn.
    double angle = 0.0;
    if (!pure_translation && !r.Chance(zero_turn_share)) {
      if (r.Chance(near_pi_share)) {
        angle = r.Chance(0.2) ? kPi : kPi - r.LogRange(-12, -2);
      } else if (r.Chance(0.1)) {
        angle = r.LogRange(-11, -6);  // tiny, above the zero threshold
      } else {
        angle = r.Range(0.0, max_angle);
      }
    }
    if (one_axis) {
      axis = r.Chance(0.3) ? -common_axis : common_axis;
    } else if (r.Chance(0.2)) {
      // keep the previous axis
    } else if (r.Chance(0.1)) {
      axis = -axis;
    } else {
      axis = r.Direction();
    }
    if (angle > 0.0 && r.Chance(zero_length_share)) length = 0.0;  // pure turn
    if (length == 0.0 && angle == 0.0) length = 1e-3;
    spec.positions.push_back(spec.positions.back() + length * direction);
    spec.axes.push_back(axis);
    spec.angles.push_back(angle);
  }
  spec.orientations = slp::path::ComposeOrientations(spec.axes, spec.angles);
  if (info != nullptr) info->rotations_commute = RotationsCommute(spec);
  return spec;
}

}  // namespace validate
