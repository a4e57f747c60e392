// slp/problem.h — the problem plug-in interface.
//
// A nonlinear program solved by the SLP engine is a class derived from
// slp::Problem. It states
//
//     minimise    f(x)
//     subject to  x_lower <= x <= x_upper            (column bounds)
//                 g_lower <= g(x) <= g_upper         (constraint rows)
//
// with n variables and m rows. Infinite bounds are +-slp::kInfinity. Equality
// rows have g_lower == g_upper. The Jacobian of g is sparse: its structure
// (row, column) pairs are given once, its values at each point in the same
// order. Rows the problem declares linear are linearised once and kept exact
// in every LP; the engine never re-evaluates their Jacobian.
//
// Every evaluation returns an EvalStatus. A problem that cannot evaluate at a
// point (outside its domain, say) returns kFailed instead of producing NaN;
// the engine then treats that trial point as infeasible.
//
// The engine never forms a dense n x n or m x n object: problems with 1e5
// variables and 1e6 Jacobian entries are the design target.
#pragma once

#include <limits>
#include <span>
#include <string>
#include <vector>

namespace slp {

/// Value used for an absent bound.
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Outcome of one evaluation call.
enum class EvalStatus {
  kOk,      ///< Values were written and are finite.
  kFailed,  ///< The point is outside the domain (or the evaluation threw).
};

/// Sparse Jacobian structure in coordinate form: entry k is (rows[k], cols[k]).
/// Duplicate (row, col) pairs are not allowed.
struct SparsityPattern {
  std::vector<int> rows;  ///< Row index of each entry, in [0, m).
  std::vector<int> cols;  ///< Column index of each entry, in [0, n).
  [[nodiscard]] std::size_t size() const { return rows.size(); }
};

class Problem {
 public:
  virtual ~Problem() = default;

  // ---- sizes and bounds -------------------------------------------------
  [[nodiscard]] virtual int num_variables() const = 0;
  [[nodiscard]] virtual int num_constraints() const = 0;
  /// Writes n lower and n upper column bounds.
  virtual void variable_bounds(std::span<double> lower,
                               std::span<double> upper) const = 0;
  /// Writes m lower and m upper row bounds.
  virtual void constraint_bounds(std::span<double> lower,
                                 std::span<double> upper) const = 0;
  /// Writes a start point and returns true, or returns false if the problem
  /// has none (the engine then starts from the projection of 0 on the bounds).
  [[nodiscard]] virtual bool start_point(std::span<double> x) const {
    (void)x;
    return false;
  }

  /// True if f or g is undefined at x_j == lower bound itself (say, a row
  /// divides by x_j >= 0), so only x_j > lower may be evaluated. The
  /// trust-region method then never steps more than
  /// TrustRegionOptions::open_bound_step_fraction of the way to that bound:
  /// a zero-cost variable whose row is slack would otherwise be put on the
  /// bound by the LP, every trial there fails to evaluate, and the radius
  /// of all variables shrinks with it. Called once per solve.
  [[nodiscard]] virtual bool lower_bound_is_open(int j) const {
    (void)j;
    return false;
  }

  // ---- linearity ----------------------------------------------------------
  /// True if row `row` is linear in x (its Jacobian values never change).
  [[nodiscard]] virtual bool constraint_is_linear(int row) const {
    (void)row;
    return false;
  }
  /// True if f is linear (its gradient never changes).
  [[nodiscard]] virtual bool objective_is_linear() const { return false; }

  // ---- values and derivatives ---------------------------------------------
  [[nodiscard]] virtual EvalStatus objective(std::span<const double> x,
                                             double& f) const = 0;
  /// Writes the dense gradient (length n).
  [[nodiscard]] virtual EvalStatus objective_gradient(
      std::span<const double> x, std::span<double> gradient) const = 0;
  /// Writes g(x) (length m).
  [[nodiscard]] virtual EvalStatus constraints(std::span<const double> x,
                                               std::span<double> g) const = 0;
  /// The Jacobian structure; called once per solve.
  [[nodiscard]] virtual SparsityPattern jacobian_structure() const = 0;
  /// Writes the Jacobian values in the order of jacobian_structure().
  [[nodiscard]] virtual EvalStatus jacobian_values(
      std::span<const double> x, std::span<double> values) const = 0;

  // ---- some rows only (optional) -----------------------------------------
  /// Writes g_i(x) into g[i] for every i in `rows` (ascending, distinct); g
  /// has length m, and entries of other rows may be written too. kFailed if
  /// x is outside the domain of these rows (or a row is out of range). The engine's local solves (a
  /// few columns of a large problem moved, the rest held: after a problem
  /// hook's move or a partial polish) ask only for the rows through the
  /// columns they move. The default evaluates every row; a problem whose
  /// rows each depend on a few columns overrides it and the local solve
  /// costs O(its size) instead of O(the problem's) per evaluation. An
  /// override must give the same values, bit for bit, as constraints().
  [[nodiscard]] virtual EvalStatus constraints_of_rows(std::span<const double> x,
                                                       std::span<const int> rows,
                                                       std::span<double> g) const {
    (void)rows;
    return constraints(x, g);
  }
  /// The same for the Jacobian: writes the values of every entry in one of
  /// `rows` at its position (jacobian_structure() order) in values (length
  /// nnz); entries of other rows may be written too. The default evaluates
  /// them all.
  [[nodiscard]] virtual EvalStatus jacobian_values_of_rows(std::span<const double> x,
                                                           std::span<const int> rows,
                                                           std::span<double> values) const {
    (void)rows;
    return jacobian_values(x, values);
  }

  // ---- reset hook ---------------------------------------------------------
  /// Called after each accepted iterate when resets are enabled. The problem
  /// may move x (as the paper's "lines of indifference" do) and returns true
  /// if it did. The engine checks that the moved point is still feasible
  /// (the objective may rise: the paper's reset does) and rejects the reset
  /// otherwise.
  virtual bool reset(std::span<double> x) const {
    (void)x;
    return false;
  }

  // ---- leaving a local minimum -------------------------------------------
  /// Called by the trust-region method when its stop rule holds at x
  /// (TrustRegionOptions::max_local_minimum_escapes). A problem that knows
  /// where its feasible set falls apart into branches, or of moves a local
  /// method cannot find, may move x to a lower point and return true;
  /// change only the entries that must change. The engine takes the moved
  /// point only if it evaluates, is feasible and has a lower objective,
  /// re-solves the changed entries and their neighbours alone
  /// (TrustRegionOptions::escape_local_rings) and, unless that point
  /// passes the KKT test, the whole problem; if nothing ends at a point
  /// that passes it, the first point is returned. The path problem moves
  /// short segments off their slow branch and short segments with their
  /// neighbours (slp::path::PathProblem::JumpToFastBranches,
  /// SearchNeighbourhoods).
  virtual bool leave_local_minimum(std::span<double> x) const {
    (void)x;
    return false;
  }

  // ---- naming (optional, for logs) ----------------------------------------
  [[nodiscard]] virtual std::string name() const { return "problem"; }
  [[nodiscard]] virtual std::string variable_name(int j) const {
    return "x" + std::to_string(j);
  }
  [[nodiscard]] virtual std::string constraint_name(int i) const {
    return "g" + std::to_string(i);
  }
};

}  // namespace slp
