#include "slp/path/generator.h"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "slp/path/orientation.h"

namespace slp::path {
namespace {

// Uniform variates from mt19937_64 with a mapping we own, so that every
// standard library produces the same sequence.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}

  /// In [0, 1): the top 53 bits as a binary fraction (exact).
  double Next() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Range(double low, double high) { return low + (high - low) * Next(); }
  /// In {0, ..., count-1}.
  int Below(int count) { return static_cast<int>(Next() * count); }

  /// Uniform on the unit sphere by rejection from the cube: no sin/cos, so
  /// bit-identical everywhere.
  Eigen::Vector3d UnitVector() {
    for (;;) {
      const Eigen::Vector3d v(Range(-1, 1), Range(-1, 1), Range(-1, 1));
      const double r2 = v.x() * v.x() + v.y() * v.y() + v.z() * v.z();
      if (r2 > 1e-6 && r2 <= 1.0) return v / std::sqrt(r2);
    }
  }

 private:
  std::mt19937_64 engine_;
};

constexpr double kDegree = std::numbers::pi / 180.0;

}  // namespace

PathSpec GenerateRandomPath(int segments, std::uint64_t seed) {
  if (segments < 1) {
    throw PathError("GenerateRandomPath: segments must be >= 1, got " +
                    std::to_string(segments));
  }
  constexpr double kMinStep = 5.0, kMaxStep = 60.0;       // cm
  constexpr double kMaxAngle = 90.0;                      // deg
  constexpr double kZeroTurnShare = 0.1;
  constexpr double kRunStartShare = 0.15;
  // |prev + 0.015 u| with |u| = 1 turns by at most asin(0.015) ~ 0.86 deg.
  constexpr double kCollinearWobble = 0.015;

  Uniform random(seed);
  PathSpec spec;
  spec.name = "random path (segments=" + std::to_string(segments) +
              ", seed=" + std::to_string(seed) + ")";
  spec.angle_unit = "deg";
  spec.limits.linear_velocity = 40.0;
  spec.limits.linear_acceleration = 20.0;
  spec.limits.angular_velocity = 45.0 * kDegree;
  spec.limits.angular_acceleration = 15.0 * kDegree;
  spec.blend_ratio = 4.0;

  const std::size_t m = static_cast<std::size_t>(segments);
  spec.positions.reserve(m + 1);
  spec.axes.reserve(m);
  spec.angles.reserve(m);
  spec.positions.push_back(Eigen::Vector3d::Zero());

  Eigen::Vector3d direction = random.UnitVector();
  int run_left = 0;  // Further steps that stay nearly collinear.
  for (std::size_t i = 0; i < m; ++i) {
    if (run_left > 0) {
      direction = (direction + kCollinearWobble * random.UnitVector());
      direction /= std::sqrt(direction.x() * direction.x() +
                             direction.y() * direction.y() +
                             direction.z() * direction.z());
      --run_left;
    } else {
      direction = random.UnitVector();
      if (random.Next() < kRunStartShare) run_left = 1 + random.Below(5);
    }
    const double step = random.Range(kMinStep, kMaxStep);
    spec.positions.push_back(spec.positions.back() + step * direction);

    spec.axes.push_back(random.UnitVector());
    const double angle_deg = random.Next() < kZeroTurnShare
                                 ? 0.0
                                 : random.Range(0.0, kMaxAngle);
    spec.angles.push_back(angle_deg * kDegree);
  }
  spec.orientations = ComposeOrientations(spec.axes, spec.angles);
  return spec;
}

}  // namespace slp::path
