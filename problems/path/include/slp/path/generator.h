// slp/path/generator.h — reproducible random paths for tests and benchmarks.
//
// GenerateRandomPath(m, seed) makes an m-segment path with the paper's
// limits (K_v = 40 cm/s, K_a = 20 cm/s^2, K_omega = 45 deg/s, K_alpha =
// 15 deg/s^2) and K = 4:
//   - steps of 5-60 cm in uniformly random directions, with occasional
//     runs of 2-6 nearly collinear steps (direction perturbed by at most
//     about 1 degree), where consecutive velocities nearly agree and the
//     paper's (30) suffers cancellation;
//   - a uniformly random turn axis per segment and a turn angle uniform in
//     0-90 degrees, exactly 0 for about one segment in ten.
// The same (m, seed) gives bit-identical positions, axes and angles on
// every platform: the generator is std::mt19937_64 (fully specified by the
// standard) with its own uniform mapping (std::uniform_real_distribution
// is not), and only +, -, *, / and sqrt (correctly rounded by IEEE 754)
// touch those numbers. The composed orientations use sin/cos from the C
// library and may differ in the last bit between libraries.
// Time and memory are O(m); 1e6 segments take well under a second.
#pragma once

#include <cstdint>

#include "slp/path/path_spec.h"

namespace slp::path {

/// An m-segment random path (m >= 1; throws PathError otherwise). The spec
/// has no initial schedule, angle_unit "deg" (for writing), and
/// orientations composed from Omega^0 = I.
[[nodiscard]] PathSpec GenerateRandomPath(int segments, std::uint64_t seed);

}  // namespace slp::path
