// restricted_problem.h (internal) — a problem on a subset of another
// problem's columns, the rest held at a given point.
//
// After a problem hook (leave_local_minimum) has moved a few columns of a
// point that was otherwise at a KKT point, the engine first re-solves only
// those columns and their neighbours: the LP of that restricted problem is
// tiny, while one iteration of the full trust region costs a full-size LP
// (1e5 path segments: about 1 s each, and 10-35 iterations to settle the
// moved windows).
#pragma once

#include <vector>

#include "nlp_model.h"
#include "slp/problem.h"

namespace slp::internal {

/// The columns `columns` of model's problem, every other column fixed at
/// `base`; the rows are those with an entry in one of those columns. Every
/// evaluation substitutes the columns into base and asks the problem for
/// these rows only (Problem::constraints_of_rows, jacobian_values_of_rows:
/// O(these rows) where the problem overrides them, as the path problem
/// does; the whole problem otherwise); no allocation after construction.
/// On the 1e5-segment seed-1 benchmark a frozen-corner solve of 1905
/// columns took 2.11 s, 0.41 s with the path problem's rows alone.
class RestrictedProblem : public Problem {
 public:
  RestrictedProblem(const NlpModel& model, std::vector<double> base, std::vector<int> columns);

  /// The full point: base with x's columns substituted.
  [[nodiscard]] std::vector<double> Expand(std::span<const double> x) const;

  [[nodiscard]] int num_variables() const override { return static_cast<int>(columns_.size()); }
  [[nodiscard]] int num_constraints() const override { return static_cast<int>(rows_.size()); }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override;
  [[nodiscard]] bool start_point(std::span<double> x) const override;
  [[nodiscard]] bool lower_bound_is_open(int j) const override;
  [[nodiscard]] bool constraint_is_linear(int row) const override;
  [[nodiscard]] bool objective_is_linear() const override;
  [[nodiscard]] EvalStatus objective(std::span<const double> x, double& f) const override;
  [[nodiscard]] EvalStatus objective_gradient(std::span<const double> x,
                                              std::span<double> gradient) const override;
  [[nodiscard]] EvalStatus constraints(std::span<const double> x,
                                       std::span<double> g) const override;
  [[nodiscard]] SparsityPattern jacobian_structure() const override { return pattern_; }
  [[nodiscard]] EvalStatus jacobian_values(std::span<const double> x,
                                           std::span<double> values) const override;
  /// The full problem's reset at the expanded point, kept on the columns.
  bool reset(std::span<double> x) const override;
  [[nodiscard]] std::string name() const override;

 private:
  // Writes x into full_ at the columns.
  void Substitute(std::span<const double> x) const;

  const NlpModel& model_;
  std::vector<double> base_;
  std::vector<int> columns_;
  std::vector<int> rows_;
  std::vector<int> entries_;  // full pattern position of each restricted entry
  SparsityPattern pattern_;
  mutable std::vector<double> full_, full_values_, full_rows_, full_gradient_;
};

}  // namespace slp::internal
