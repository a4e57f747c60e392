// restoration.h (internal) — Gauss-Newton feasibility restoration.
//
// For MAP and DAPA trial points that violate a few curved rows by a little:
// take the minimum-norm step d with J_V d = -r_V onto the violated rows V
// (r_V = violation, signed toward the violated bound), through a sparse
// factorisation (SuiteSparse), repeat a few times, keep column bounds, and
// report whether the corrected point is feasible.
#pragma once

#include "nlp_model.h"

namespace slp::internal {

struct RestorationOptions {
  int max_steps = 3;          ///< Gauss-Newton steps.
  double max_violation = 1e-2;///< Only try when the trial violates by at most
                              ///< this (relative to 1 + |bound|).
  int max_rows = 1 << 30;     ///< Only try when at most this many rows fail.
  /// Also hold the rows that sit on a bound (within hold_tolerance of it,
  /// relative to 1 + |bound|) to first order (J_i d = 0), so that the step
  /// onto the violated rows does not push tight neighbours out (on a long
  /// path a corner's repair otherwise violated the next corner's row or a
  /// blend cap (19)/(20), and the projection never converged).
  bool hold_active_rows = false;
  double hold_tolerance = 1e-9;
};

/// Tries to move `trial` (values present) onto the feasible set. On success
/// returns true with trial updated (values evaluated, feasible; derivatives
/// NOT evaluated, has_derivatives == false); on failure returns false and
/// leaves trial as it was. Returns false at once when no row is violated
/// (nothing to restore), when more than max_rows rows are, or when a row is
/// violated by more than max_violation * (1 + |bound|). Derivatives present
/// in trial are reused for the first step. Gives up early when an
/// evaluation fails or the l1 row violation does not decrease.
[[nodiscard]] bool RestoreFeasibility(const NlpModel& model,
                                      EvaluatedPoint& trial,
                                      const RestorationOptions& options);

}  // namespace slp::internal
