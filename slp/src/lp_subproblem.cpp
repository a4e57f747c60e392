// lp_subproblem.cpp — building and updating the linearised LP.
#include "lp_subproblem.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace slp::internal {

LinearizedLp::LinearizedLp(const NlpModel& model, LpBackend& backend, bool elastic)
    : model_(model), backend_(backend), elastic_(elastic) {}

void LinearizedLp::ComputeRowBounds(const EvaluatedPoint& p, std::span<const double> jacobian,
                                    bool linear_rows) {
  const auto& start = model_.row_entry_start();
  const auto& entries = model_.row_entries();
  const auto& cols = model_.pattern().cols;
  for (int i = 0; i < model_.m(); ++i) {
    if (model_.row_is_linear(i) != linear_rows) continue;
    // c_i = g_i(x_k) - J_i x_k; summed in long double because the paper's
    // squared rows reach 1e8 and the bound is a difference of such terms.
    long double jx = 0.0L;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int k = entries[e];
      jx += static_cast<long double>(jacobian[k]) * p.x[cols[k]];
    }
    const double c = static_cast<double>(static_cast<long double>(p.g[i]) - jx);
    row_lower_[i] = std::isfinite(model_.g_lower()[i]) ? model_.g_lower()[i] - c : -kInfinity;
    row_upper_[i] = std::isfinite(model_.g_upper()[i]) ? model_.g_upper()[i] - c : kInfinity;
  }
}

bool LinearizedLp::Load(const EvaluatedPoint& p) {
  const int n = model_.n(), m = model_.m();
  const auto& pat = model_.pattern();
  const std::size_t nnz = pat.size();

  // Elastic columns: one per finite side of each nonlinear row.
  elastic_row_.clear();
  elastic_sign_.clear();
  if (elastic_) {
    for (int i = 0; i < m; ++i) {
      if (model_.row_is_linear(i)) continue;
      if (std::isfinite(model_.g_lower()[i])) {  // J x + e >= lo
        elastic_row_.push_back(i);
        elastic_sign_.push_back(1.0);
      }
      if (std::isfinite(model_.g_upper()[i])) {  // J x - e <= up
        elastic_row_.push_back(i);
        elastic_sign_.push_back(-1.0);
      }
    }
  }
  const int ne = static_cast<int>(elastic_row_.size());
  num_cols_ = n + ne;

  LpModel lp;
  lp.num_cols = num_cols_;
  lp.num_rows = m;
  lp.col_start.assign(num_cols_ + 1, 0);
  for (std::size_t k = 0; k < nnz; ++k) ++lp.col_start[pat.cols[k] + 1];
  for (int c = 0; c < ne; ++c) lp.col_start[n + c + 1] = 1;
  for (int c = 0; c < num_cols_; ++c) lp.col_start[c + 1] += lp.col_start[c];
  const int total = lp.col_start[num_cols_];
  lp.row_index.assign(total, 0);
  lp.values.assign(total, 0.0);
  std::vector<int> entry_position(nnz, 0);  // pattern entry -> CSC position
  std::vector<int> fill(lp.col_start.begin(), lp.col_start.end() - 1);
  for (std::size_t k = 0; k < nnz; ++k) {
    const int pos = fill[pat.cols[k]]++;
    entry_position[k] = pos;
    lp.row_index[pos] = pat.rows[k];
    lp.values[pos] = p.jacobian[k];
  }
  for (int c = 0; c < ne; ++c) {
    const int pos = lp.col_start[n + c];
    lp.row_index[pos] = elastic_row_[c];
    lp.values[pos] = elastic_sign_[c];
  }
  nonlinear_entries_.clear();
  nonlinear_positions_.clear();
  // Exact sizes: grown by push_back they kept up to twice their length.
  std::size_t num_nonlinear = 0;
  for (std::size_t k = 0; k < nnz; ++k) num_nonlinear += model_.row_is_linear(pat.rows[k]) ? 0 : 1;
  nonlinear_entries_.reserve(num_nonlinear);
  nonlinear_positions_.reserve(num_nonlinear);
  for (std::size_t k = 0; k < nnz; ++k) {
    if (!model_.row_is_linear(pat.rows[k])) {
      nonlinear_entries_.push_back(static_cast<int>(k));
      nonlinear_positions_.push_back(entry_position[k]);
    }
  }

  row_lower_.assign(m, -kInfinity);
  row_upper_.assign(m, kInfinity);
  ComputeRowBounds(p, p.jacobian, /*linear_rows=*/true);
  ComputeRowBounds(p, p.jacobian, /*linear_rows=*/false);
  box_lower_ = model_.x_lower();
  box_upper_ = model_.x_upper();
  lp.objective.assign(num_cols_, 0.0);
  lp.col_lower.assign(num_cols_, 0.0);
  lp.col_upper.assign(num_cols_, kInfinity);
  std::copy(box_lower_.begin(), box_lower_.end(), lp.col_lower.begin());
  std::copy(box_upper_.begin(), box_upper_.end(), lp.col_upper.begin());
  lp.row_lower = row_lower_;
  lp.row_upper = row_upper_;
  return backend_.Load(lp);
}

bool LinearizedLp::Relinearize(const EvaluatedPoint& p) { return Relinearize(p, p.jacobian); }

bool LinearizedLp::Relinearize(const EvaluatedPoint& p, std::span<const double> jacobian) {
  {
    // Gathered per call and freed before the LP is solved: kept, it was one
    // double per nonlinear Jacobian entry through every solve.
    std::vector<double> values(nonlinear_entries_.size());
    for (std::size_t e = 0; e < nonlinear_entries_.size(); ++e)
      values[e] = jacobian[nonlinear_entries_[e]];
    if (!values.empty() && !backend_.SetMatrixValues(nonlinear_positions_, values)) return false;
  }
  ComputeRowBounds(p, jacobian, /*linear_rows=*/false);
  return backend_.SetRowBounds(row_lower_, row_upper_);
}

bool LinearizedLp::SetObjective(std::span<const double> gradient, double weight,
                                double penalty) {
  const int n = model_.n();
  // Built per call (as the column bounds below): the backend keeps its own
  // copy, and a kept one here was a double per column through every LP.
  std::vector<double> objective(num_cols_, penalty);
  for (int j = 0; j < n; ++j) objective[j] = weight * gradient[j];
  return backend_.SetObjective(objective);
}

bool LinearizedLp::SetBox(std::span<const double> lower, std::span<const double> upper) {
  const int n = model_.n();
  box_lower_.assign(lower.begin(), lower.begin() + n);
  box_upper_.assign(upper.begin(), upper.begin() + n);
  std::vector<double> col_lower(num_cols_, 0.0), col_upper(num_cols_, kInfinity);
  std::copy(box_lower_.begin(), box_lower_.end(), col_lower.begin());
  std::copy(box_upper_.begin(), box_upper_.end(), col_upper.begin());
  return backend_.SetColumnBounds(col_lower, col_upper);
}

bool LinearizedLp::CrashBasis(const EvaluatedPoint& p) {
  std::vector<BasisStatus> cols, rows;
  return CrashStatuses(p, cols, rows) && backend_.SetStartingBasis(cols, rows);
}

bool LinearizedLp::CrashStatuses(const EvaluatedPoint& p, std::vector<BasisStatus>& cols,
                                 std::vector<BasisStatus>& rows) const {
  const int n = model_.n(), m = model_.m();
  if (m < n) return false;
  // Relative slack of each row at p, to its nearer finite bound (rows with
  // no finite bound are never guessed active).
  struct Candidate {
    double slack;
    int row;
    BasisStatus status;
  };
  std::vector<Candidate> rows_by_slack;
  rows_by_slack.reserve(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) {
    const double lo = model_.g_lower()[i], up = model_.g_upper()[i], g = p.g[i];
    const double below = std::isfinite(lo) ? std::abs(g - lo) / (1.0 + std::abs(lo)) : kInfinity;
    const double above = std::isfinite(up) ? std::abs(up - g) / (1.0 + std::abs(up)) : kInfinity;
    const double slack = std::min(below, above);
    if (!std::isfinite(slack)) continue;
    rows_by_slack.push_back(
        {slack, i, above <= below ? BasisStatus::kAtUpper : BasisStatus::kAtLower});
  }
  if (static_cast<int>(rows_by_slack.size()) < n) return false;
  // The n nearest (ties by row index, so the guess does not depend on the
  // sort's implementation) are nonbasic, every x column is basic: a square
  // basis, as many basic variables as rows.
  std::partial_sort(rows_by_slack.begin(), rows_by_slack.begin() + n, rows_by_slack.end(),
                    [](const Candidate& a, const Candidate& b) {
                      return a.slack < b.slack || (a.slack == b.slack && a.row < b.row);
                    });
  cols.assign(static_cast<std::size_t>(num_cols_), BasisStatus::kAtLower);
  std::fill(cols.begin(), cols.begin() + n, BasisStatus::kBasic);
  rows.assign(static_cast<std::size_t>(m), BasisStatus::kBasic);
  for (int q = 0; q < n; ++q) rows[rows_by_slack[q].row] = rows_by_slack[q].status;
  return true;
}

LpStatus LinearizedLp::Solve(const LpSolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const LpStatus status = backend_.Solve(options);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++solves_;
  last_iterations_ = backend_.iterations();
  total_iterations_ += last_iterations_;
  return status;
}

std::span<const double> LinearizedLp::x() const {
  return backend_.primal().first(model_.n());
}

// CLP meets column bounds only to its primal tolerance, in its scaled
// space: on a path problem it left a blend time 3.2e-6 outside a MAP step
// bound of 1e-19, the bound's halving had no effect, and MAP repeated the
// same rejected step to its iteration limit. So the point is clipped to the
// box of this LP (which lies inside the model's bounds), then projected.
std::vector<double> LinearizedLp::Point() const {
  const std::span<const double> v = x();
  std::vector<double> point(v.begin(), v.end());
  for (int j = 0; j < model_.n(); ++j) {
    if (box_lower_[j] <= box_upper_[j])
      point[j] = std::min(std::max(point[j], box_lower_[j]), box_upper_[j]);
  }
  model_.ProjectOnBounds(point);
  return point;
}

double LinearizedLp::ElasticSum() const {
  const auto primal = backend_.primal();
  double s = 0.0;
  for (int c = model_.n(); c < num_cols_; ++c) s += std::max(0.0, primal[c]);
  return s;
}

}  // namespace slp::internal
