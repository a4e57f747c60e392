// random_paths.h — a wide-range random path generator for the validator.
//
// Unlike slp::path::GenerateRandomPath (paper-like paths for tests and
// benchmarks), this one aims at the corners of the input space: segment
// lengths spread over 1e-3..1e3 (within one path and between paths), exactly
// and nearly collinear runs, reversals (v -> -v), pure turns (zero length),
// zero turns, turns within 1e-12..1e-2 of pi and exactly pi, repeated and
// flipped axes, limits whose ratios span many decades, K in [2, 10].
// Case (seed, index) depends only on those two numbers, so any case can be
// regenerated alone and runs can be split over threads.
#pragma once

#include <cstdint>

#include "slp/path/path_spec.h"

namespace validate {

struct RandomPathInfo {
  /// True when every turn axis is parallel or antiparallel to one axis (or
  /// there is no turn): the rotations commute and the model's orientation
  /// has no drift, so a final orientation error is a failure.
  bool rotations_commute = false;
};

/// Case `index` of run `seed`: 2..50 segments.
[[nodiscard]] slp::path::PathSpec RandomValidationPath(std::uint64_t seed, std::uint64_t index,
                                                       RandomPathInfo* info = nullptr);

/// True when all axes with a nonzero angle are parallel or antiparallel.
[[nodiscard]] bool RotationsCommute(const slp::path::PathSpec& spec);

}  // namespace validate
