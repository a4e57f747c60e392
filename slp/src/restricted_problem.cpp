// restricted_problem.cpp — see restricted_problem.h.
#include "restricted_problem.h"

#include <algorithm>

namespace slp::internal {

RestrictedProblem::RestrictedProblem(const NlpModel& model, std::vector<double> base,
                                     std::vector<int> columns)
    : model_(model), base_(std::move(base)), columns_(std::move(columns)) {
  std::sort(columns_.begin(), columns_.end());
  columns_.erase(std::unique(columns_.begin(), columns_.end()), columns_.end());
  const int n = model_.n();
  std::vector<int> local(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < columns_.size(); ++k) local[columns_[k]] = static_cast<int>(k);
  const SparsityPattern& full = model_.pattern();
  std::vector<int> row_of(static_cast<std::size_t>(model_.m()), -1);
  for (std::size_t e = 0; e < full.size(); ++e)
    if (local[full.cols[e]] >= 0) row_of[full.rows[e]] = 0;
  for (int i = 0; i < model_.m(); ++i)
    if (row_of[i] == 0) {
      row_of[i] = static_cast<int>(rows_.size());
      rows_.push_back(i);
    }
  for (std::size_t e = 0; e < full.size(); ++e) {
    const int c = local[full.cols[e]];
    if (c < 0) continue;
    entries_.push_back(static_cast<int>(e));
    pattern_.rows.push_back(row_of[full.rows[e]]);
    pattern_.cols.push_back(c);
  }
  full_ = base_;
  full_values_.resize(full.size());
  full_rows_.resize(static_cast<std::size_t>(model_.m()));
  full_gradient_.resize(static_cast<std::size_t>(n));
}

std::vector<double> RestrictedProblem::Expand(std::span<const double> x) const {
  Substitute(x);
  return full_;
}

void RestrictedProblem::Substitute(std::span<const double> x) const {
  for (std::size_t k = 0; k < columns_.size(); ++k) full_[columns_[k]] = x[k];
}

void RestrictedProblem::variable_bounds(std::span<double> lower, std::span<double> upper) const {
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    lower[k] = model_.x_lower()[columns_[k]];
    upper[k] = model_.x_upper()[columns_[k]];
  }
}

void RestrictedProblem::constraint_bounds(std::span<double> lower,
                                          std::span<double> upper) const {
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    lower[r] = model_.g_lower()[rows_[r]];
    upper[r] = model_.g_upper()[rows_[r]];
  }
}

bool RestrictedProblem::start_point(std::span<double> x) const {
  for (std::size_t k = 0; k < columns_.size(); ++k) x[k] = base_[columns_[k]];
  return true;
}

bool RestrictedProblem::lower_bound_is_open(int j) const {
  return model_.problem().lower_bound_is_open(columns_[j]);
}

bool RestrictedProblem::constraint_is_linear(int row) const {
  return model_.problem().constraint_is_linear(rows_[row]);
}

bool RestrictedProblem::objective_is_linear() const {
  return model_.problem().objective_is_linear();
}

EvalStatus RestrictedProblem::objective(std::span<const double> x, double& f) const {
  Substitute(x);
  return model_.problem().objective(full_, f);
}

EvalStatus RestrictedProblem::objective_gradient(std::span<const double> x,
                                                 std::span<double> gradient) const {
  Substitute(x);
  const EvalStatus s = model_.problem().objective_gradient(full_, full_gradient_);
  if (s != EvalStatus::kOk) return s;
  for (std::size_t k = 0; k < columns_.size(); ++k) gradient[k] = full_gradient_[columns_[k]];
  return s;
}

EvalStatus RestrictedProblem::constraints(std::span<const double> x, std::span<double> g) const {
  Substitute(x);
  const EvalStatus s = model_.problem().constraints_of_rows(full_, rows_, full_rows_);
  if (s != EvalStatus::kOk) return s;
  for (std::size_t r = 0; r < rows_.size(); ++r) g[r] = full_rows_[rows_[r]];
  return s;
}

EvalStatus RestrictedProblem::jacobian_values(std::span<const double> x,
                                              std::span<double> values) const {
  Substitute(x);
  const EvalStatus s = model_.problem().jacobian_values_of_rows(full_, rows_, full_values_);
  if (s != EvalStatus::kOk) return s;
  for (std::size_t k = 0; k < entries_.size(); ++k) values[k] = full_values_[entries_[k]];
  return s;
}

bool RestrictedProblem::reset(std::span<double> x) const {
  Substitute(x);
  std::vector<double> moved = full_;
  if (!model_.problem().reset(moved)) return false;
  bool changed = false;
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    if (moved[columns_[k]] != x[k]) {
      x[k] = moved[columns_[k]];
      changed = true;
    }
  }
  return changed;
}

std::string RestrictedProblem::name() const {
  return model_.problem().name() + " (restricted to " + std::to_string(columns_.size()) +
         " columns)";
}

}  // namespace slp::internal
