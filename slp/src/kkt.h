// kkt.h (internal) — first-order optimality certificate at a final point.
//
// Residuals of the KKT conditions of
//     min f(x)  s.t.  g_lo <= g(x) <= g_up,  x_lo <= x <= x_up
// with the Lagrangian L = f - y^T g - z^T x (y_i >= 0 on a row at its lower
// bound, <= 0 at its upper bound; z likewise for columns; the sign
// convention of slp/lp_backend.h):
//   stationarity     ||grad f - J^T y - z||_inf / max(1, ||grad f||_inf),
//                    plus any wrong-signed multiplier (dual infeasibility);
//   complementarity  max |y_i| * slack_i and |z_j| * slack_j, scaled the
//                    same way;
//   feasibility      largest row/column violation.
// Multipliers come from the given LP duals when they are valid at x (signs
// right, nonzero only on rows/columns active at x); otherwise from a sparse
// least-squares estimate on the active rows (SuiteSparse SPQR).
#pragma once

#include <span>
#include <vector>

#include "nlp_model.h"
#include "slp/solver.h"

namespace slp::internal {

/// Computed, and stationarity and complementarity both at most tol.
[[nodiscard]] inline bool MeetsTolerance(const KktResiduals& r, double tol) {
  return r.computed() && r.stationarity <= tol && r.complementarity <= tol;
}

struct KktEstimate {
  KktResiduals residuals;
  std::vector<double> y;  ///< Row multipliers, length m.
  std::vector<double> z;  ///< Column multipliers, length n.
};

/// p must have values and derivatives (otherwise the residuals stay NaN,
/// i.e. not computed, and y, z are zero). lp_y (length m) and lp_z (length n)
/// may both be empty when no LP duals are at hand; lp_z alone may be empty,
/// and z is then taken from the residual on the active columns. The duals
/// must be for the objective grad f itself (divide by any objective weight)
/// and for the x columns only (no elastic columns), in the c = A^T y + d
/// convention. |multipliers| below 1e-14 * max(1, ||grad f||_inf) count as
/// zero. active_tolerance is the |slack| (relative to 1 + |bound|) below
/// which a row or column counts active. The least-squares estimate ignores
/// signs: a wrong-signed multiplier shows up in stationarity.
/// Cost: O(n + m + nnz) plus one SPQR factorisation of the
/// (#free columns) x (#active rows) matrix on the least-squares path.
[[nodiscard]] KktEstimate ComputeKkt(const NlpModel& model,
                                     const EvaluatedPoint& p,
                                     std::span<const double> lp_y,
                                     std::span<const double> lp_z,
                                     double active_tolerance);

}  // namespace slp::internal
