// lp_subproblem.h (internal) — the LP every SLP iteration solves.
//
// Columns 0..n-1 are the variables x themselves (not steps), so a step box
// is just column bounds. Rows are the problem's rows, linearised:
//
//     g_lo - c_i <= J_i x (+ e_i^+ - e_i^-) <= g_up - c_i,
//     c_i = g_i(x_k) - J_i(x_k) x_k.
//
// Linear rows are built once, exactly, and never touched again; only the
// nonlinear rows' coefficients and bounds change between iterations, by
// position in the CSC value array (no structure change, so the backend's
// basis stays valid for a warm start). With elastic columns (trust region,
// phase 1) each finite side of a nonlinear row gets a column e >= 0 whose
// cost is the penalty parameter.
#pragma once

#include <span>
#include <vector>

#include "nlp_model.h"
#include "slp/lp_backend.h"

namespace slp::internal {

/// Where each window LP of LinearizedLp::WindowBasis starts.
enum class WindowStart {
  kSlack,         ///< its slack basis
  kCrash,         ///< CrashStatuses at the point, restricted to the window
  kCurrentBasis,  ///< the backend's current basis, restricted to the window
};

/// What LinearizedLp::WindowBasis did.
struct WindowBasisStats {
  int windows = 0;          ///< Window LPs solved.
  long long pivots = 0;     ///< Their simplex iterations, summed.
  double seconds = 0.0;     ///< Wall time of the whole guess.
};

class LinearizedLp {
 public:
  LinearizedLp(const NlpModel& model, LpBackend& backend, bool elastic);

  /// Builds and loads the LP at p (values and derivatives present).
  [[nodiscard]] bool Load(const EvaluatedPoint& p);
  /// Updates nonlinear-row coefficients and bounds to the linearisation at p.
  [[nodiscard]] bool Relinearize(const EvaluatedPoint& p);
  /// The same with another Jacobian (values in structure order): the row
  /// constants g(p) - J p from p's values, the coefficients from `jacobian`
  /// (the second-order correction keeps J(x_k); passing it here spares a
  /// copy of the point, 11 MB at 1e5 path segments, alive through the LP).
  [[nodiscard]] bool Relinearize(const EvaluatedPoint& p, std::span<const double> jacobian);
  /// Sets the objective: weight * gradient on x, penalty on elastic columns.
  [[nodiscard]] bool SetObjective(std::span<const double> gradient,
                                  double weight, double penalty);
  /// Sets column bounds on x (elastic columns stay [0, inf)).
  [[nodiscard]] bool SetBox(std::span<const double> lower,
                            std::span<const double> upper);
  /// Gives the backend a starting basis guessed from p's active set (see
  /// TrustRegionOptions::crash_first_lp): the n rows nearest to a finite
  /// bound (relative slack) nonbasic at that bound, every x column basic,
  /// elastic columns at 0. Returns false, leaving the backend as it was, if
  /// fewer than n rows have a finite bound or the backend takes no guess.
  [[nodiscard]] bool CrashBasis(const EvaluatedPoint& p);
  /// CrashBasis's guess, without giving it to the backend.
  [[nodiscard]] bool CrashStatuses(const EvaluatedPoint& p, std::vector<BasisStatus>& cols,
                                   std::vector<BasisStatus>& rows) const;
  /// Gives the backend a starting basis assembled from small LPs, each
  /// the loaded LP restricted to a window of columns (the rest held at
  /// p.x, elastic columns of rows outside at 0): the columns in
  /// breadth-first order of the row graph (a chain's order, for a path),
  /// cut into windows of `window_columns`, each solved with `margin`
  /// columns of its neighbours on both sides; a window's own columns and
  /// the rows whose first column (in that order) is its own take their
  /// status from its solution. A cold LP of a long chain costs per pivot
  /// in proportion to its size, so that small LPs reach nearly the whole
  /// optimal basis for a fraction of the cost; the full LP then repairs the
  /// seams. The objective is weight * gradient on x and penalty on the
  /// elastic columns, the Jacobian p.jacobian, the box the last SetBox.
  /// Returns false (the backend as it was) with fewer than two windows,
  /// when the backend cannot spawn one for the windows, or when a window
  /// LP fails. `start` says where each window LP starts (a start that is
  /// not available, no crash guess or no basis yet, falls back to the slack
  /// basis). The windows' time and pivots count in seconds() and
  /// total_iterations().
  [[nodiscard]] bool WindowBasis(const EvaluatedPoint& p, std::span<const double> gradient,
                                 double weight, double penalty, int window_columns, int margin,
                                 WindowStart start, WindowBasisStats* stats = nullptr);
  /// Solves and accumulates timing and iteration counts.
  [[nodiscard]] LpStatus Solve(const LpSolveOptions& options);

  /// x part of the last solution.
  [[nodiscard]] std::span<const double> x() const;
  /// x() clipped to this LP's box (SetBox), then to the model's column
  /// bounds: CLP meets bounds only to its primal tolerance, in scaled space
  /// (a T_i below T_min by 1e-8 relative was accepted; a MAP step 3.2e-6
  /// beyond a step bound of 1e-19). Every point built from an LP solution
  /// starts from this.
  [[nodiscard]] std::vector<double> Point() const;
  /// Sum of elastic values (the linearised l1 infeasibility) of the last
  /// solution; 0 without elastic columns.
  [[nodiscard]] double ElasticSum() const;
  [[nodiscard]] std::span<const double> row_duals() const { return backend_.row_duals(); }
  [[nodiscard]] std::span<const double> reduced_costs() const {
    return backend_.reduced_costs().first(model_.n());
  }
  /// Lets the backend free what it keeps for cheap re-solves (before the
  /// restoration or the polish, which need memory of their own and are
  /// followed by a relinearisation, after which the backend rebuilds anyway).
  void ReleaseWorkspace() { backend_.ReleaseWorkspace(); }
  [[nodiscard]] double seconds() const { return seconds_; }
  [[nodiscard]] int solves() const { return solves_; }
  [[nodiscard]] int last_iterations() const { return last_iterations_; }
  [[nodiscard]] int total_iterations() const { return total_iterations_; }
  [[nodiscard]] const std::string& last_error() const { return backend_.last_error(); }
  [[nodiscard]] int num_columns() const { return num_cols_; }

 private:
  void ComputeRowBounds(const EvaluatedPoint& p, std::span<const double> jacobian, bool linear_rows);

  const NlpModel& model_;
  LpBackend& backend_;
  bool elastic_;
  int num_cols_ = 0;
  std::vector<int> nonlinear_entries_;  // pattern entries of nonlinear rows
  std::vector<int> nonlinear_positions_;
  std::vector<double> row_lower_, row_upper_;
  std::vector<double> box_lower_, box_upper_;  // x part of the column bounds
  std::vector<int> elastic_row_;        // per elastic column: its row
  std::vector<double> elastic_sign_;    // per elastic column: +1 (lower side) or -1
  double seconds_ = 0.0;
  int solves_ = 0;
  int last_iterations_ = 0;
  int total_iterations_ = 0;
};

}  // namespace slp::internal
