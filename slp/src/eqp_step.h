// eqp_step.h (internal) — the second-order (EQP) step of the trust-region
// SLP, as in SLQP (Byrd, Gould, Nocedal & Waltz 2003) and Fletcher's Sl1QP.
//
// Given the LP step d_LP of the l1-penalty LP at x_k, with its row duals y:
//  1. Working set W: rows whose linearisation sits on a bound at the LP
//     solution (target: that bound), columns at a variable bound there
//     (fixed at it). Rows whose linearisation is violated at the LP
//     solution enter the objective through the penalty gradient
//     nu * sign * J_i.
//  2. H: finite-difference Hessian of L = w f - y^T g over the free columns
//     (sparse_kkt.h; a nonlinear objective is dense, one colour per free
//     column; skipped above max_colours colours).
//  3. Inertia control: H + sigma I must be positive definite on the null
//     space of J_W; checked by a CHOLMOD Cholesky of
//     H + sigma I + rho J_W^T J_W (rows of J_W scaled to unit norm), with
//     sigma = 0, then 1e-4 ||H|| * 10^k, up to 2 ||H|| (Gershgorin ||H||,
//     always enough).
//  4. EQP: min g_pen^T d + 1/2 d^T (H + sigma I) d  s.t. J_W d = t_W - g_W
//     (CHOLMOD solve when W is empty, else SPQR on the KKT system).
//  5. Cauchy step d_C = beta d_LP, beta = 1, 1/2, ... (Armijo on the
//     penalty model q(d) = w g^T d + 1/2 d^T H_s d + nu sum_i viol(g_i + J_i d)
//     against the LP's linear decrease); trial d_C + alpha (d_EQP - d_C),
//     alpha from the largest value that keeps the box (the trust region and
//     the column bounds) and every linear row, halved while the model
//     reduction q(0) - q(d) is below the Cauchy step's.
// The caller evaluates the trial and accepts it by the ratio of the actual
// penalty reduction to q(0) - q(d). Cost: #colours derivative evaluations,
// one or a few Cholesky factorisations and (W non-empty) one SPQR
// factorisation of the (|F| + |W|)-square KKT matrix; everything else
// O(nnz(J) + nnz(H)) per model evaluation. Nothing dense in n.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "nlp_model.h"

namespace slp::internal {

struct EqpOptions {
  /// Skip the step when the Hessian needs more derivative evaluations
  /// (colours) than this.
  int max_colours = 200;
  /// |linearised row - bound| (relative to 1 + |bound|) for "in W".
  double active_tolerance = 1e-9;
  /// Skip when forming rho J_W^T J_W would take more entries than this.
  long long max_product_entries = 20000000;
};

struct EqpStep {
  std::vector<double> x;  ///< Trial point x_k + d.
  double predicted = 0.0; ///< q(0) - q(d) > 0.
  double alpha = 0.0;     ///< Weight of the EQP step in the combination.
  double beta = 1.0;      ///< Cauchy step scale of the LP step.
  double sigma = 0.0;     ///< Identity shift used.
  int colours = 0;        ///< Derivative evaluations for H.
  int working_rows = 0;   ///< |W|.
  std::string why;        ///< Why no step (when ComputeEqpStep is false).
};

/// x: iterate with values and derivatives. lp_x: the LP solution (x part);
/// row_duals: its duals (c = A^T y + d convention, objective w grad f);
/// box_lo/box_hi: the region the trial must stay in (trust region and
/// column bounds; lp_x inside it). Returns false (and sets step->why) when
/// there is no useful second-order step.
[[nodiscard]] bool ComputeEqpStep(const NlpModel& model, const EvaluatedPoint& x,
                                  std::span<const double> lp_x,
                                  std::span<const double> row_duals,
                                  std::span<const double> box_lo,
                                  std::span<const double> box_hi, double weight, double nu,
                                  const EqpOptions& options, EqpStep* step);

}  // namespace slp::internal
