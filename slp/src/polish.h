// polish.h (internal) — Newton's method on the KKT system of the active set.
//
// SLP converges quadratically to a vertex solution but only linearly where
// fewer rows are active than there are free variables (the optimum of the
// paper's own example is such a point). Function values stop resolving the
// remaining error around sqrt(machine epsilon), so the first-order
// residual stalls near 1e-8. PolishKkt takes a converged feasible point,
// fixes its active set (rows within active_tolerance of a bound, columns at
// a bound) and applies Newton's method to
//     grad f(x) - J_A(x)^T y = 0   on the free columns,
//     g_A(x) = b_A                 (the bound each active row sits on),
// with the Hessian of the Lagrangian from finite differences of its
// gradient (columns coloured by the Jacobian's sparsity), solved by a sparse
// QR (SuiteSparse SPQR; rank deficiency allowed). A polished point is kept
// only if it is feasible, no row is more violated than at x (beyond
// rounding; an active row, once Newton's residual is at most 1e-10, by up
// to that residual, which rounding in its value can reach), its objective
// is not worse (beyond rounding), its multipliers have the right signs,
// and its KKT residual is smaller. Wrong-signed
// multipliers, or active rows whose equations contradict each other (a
// weakly active row that is really inactive), make it retry once with
// those rows released. A row violated at x within the feasibility
// tolerance is held at its value instead of being pulled onto its bound.
//
// Cost per Newton step: one derivative evaluation per colour (columns
// sharing no active nonlinear row share a colour; a nonlinear objective is
// taken as dense, one colour per free column), one value and one
// derivative evaluation of the new point, one SPQR factorisation of the
// (|F| + |A|)-square KKT matrix, all else O(nnz). Plus up to two
// ComputeKkt calls. Never throws; x is untouched unless it returns true.
#pragma once

#include <limits>
#include <vector>

#include "kkt.h"
#include "nlp_model.h"

namespace slp::internal {

struct PolishOptions {
  int max_newton_steps = 8;         ///< Newton iterations.
  double active_tolerance = 1e-6;   ///< Slack (relative to 1 + |bound|) for "active".
  double target = 1e-12;            ///< Stop when the scaled KKT residual is below.
  /// Skip the polish when the Hessian would need more than this many
  /// gradient/Jacobian evaluations per Newton step (colours), e.g. a dense
  /// nonlinear objective of a large problem.
  int max_colors = 200;
  /// Allow a start point that violates rows (the trust region's iterates
  /// may, slightly): rows within active_tolerance of a bound, violated or
  /// not, are pulled onto it. Off: x must be feasible and a violated row is
  /// held at its value.
  bool restore_violated_rows = false;
  /// The polished point's objective may not exceed this (when finite)
  /// instead of f(x) (plus rounding): from an infeasible x, feasibility may
  /// cost objective; the caller passes its best feasible objective.
  double objective_limit = std::numeric_limits<double>::infinity();
  /// Rows the caller's last LP held on a bound with a nonzero multiplier
  /// (its estimate of the active set at the solution). They join the active
  /// set even when their slack at x exceeds active_tolerance: an iterate of
  /// a long path is still settling at a few corners, whose determining rows
  /// are off their bounds by 1e-6..1e-4, and without them the Newton system
  /// has free columns that no active row holds (the step leaves through a
  /// bound and the polish fails). Empty: the slack rule alone.
  std::vector<int> lp_active_rows;
  /// When a Newton step is blocked by a column bound (or, after
  /// max_augmentations, by inactive rows), freeze the blocking columns (and
  /// the columns of the blocking rows) at their values in x instead of
  /// fixing them at the bound, hold the active rows through them at their
  /// values, and go on with the rest. On a long path the step is blocked by
  /// a few corners still on their way (their active set is not yet the
  /// solution's), while Newton's method converges on everything else. If
  /// no fully certified point is found, PolishKkt may then return a partial
  /// one (see PolishKkt). A run with frozen columns whose first Newton
  /// step raises the residual, or that ends neither converged nor blocked,
  /// ends the polish (no release retry): on the long paths looked at such
  /// runs did not recover, and the retry that sometimes found a partial
  /// point cost more than it saved. Off: the blocking column is fixed at
  /// its bound.
  bool freeze_blockers = false;
  /// Freeze at most this share of the columns (a partial polish that has
  /// to freeze more is not worth having).
  double max_frozen_share = 0.001;
};

/// x must be feasible (unless options.restore_violated_rows), with values
/// and derivatives; `current` its
/// certificate. Returns true and replaces x and *polished when a better
/// certified point was found; otherwise leaves x untouched.
///
/// With options.freeze_blockers and frozen_columns non-null it may instead
/// return a partial result: *frozen_columns lists the columns frozen at
/// their values in x; on every other column and every active row not
/// through a frozen column the Newton residual is below 1e-10 (the KKT
/// conditions hold there), f is not above f(x) (or options.objective_limit)
/// and no row is more violated than at x (beyond rounding). *polished is then the point's own
/// estimate (not a certificate). *frozen_columns is empty after a full
/// success.
[[nodiscard]] bool PolishKkt(const NlpModel& model, EvaluatedPoint& x,
                             const KktEstimate& current, const PolishOptions& options,
                             KktEstimate* polished, std::vector<int>* frozen_columns = nullptr);

}  // namespace slp::internal
