// path_hessian.h — the exact Hessian of the Lagrangian of a PathProblem in
// the scaled row form (the objective is linear, so only rows contribute),
// for the Ipopt comparison. Lower triangle, coordinate form.
//
// Variables as in PathProblem: T_i at i-1, tau_j at m+j. Nonzeros: every
// (T_i, T_i), every (T_{j+1}, T_j) for a middle blend j = 1..m-1, and
// (tau_j, tau_j) for a middle blend (its row has -tau_j^2).
#pragma once

#include <span>
#include <vector>

#include "slp/path/path_spec.h"

namespace pathbench {

class ScaledPathHessian {
 public:
  explicit ScaledPathHessian(const slp::path::PathSpec& spec);

  [[nodiscard]] int num_entries() const { return static_cast<int>(rows_.size()); }
  /// Row >= column for every entry.
  [[nodiscard]] const std::vector<int>& rows() const { return rows_; }
  [[nodiscard]] const std::vector<int>& cols() const { return cols_; }
  /// sum_i lambda_i * Hessian(g_i)(x) in structure order (lambda length 4m+2).
  void Values(std::span<const double> x, std::span<const double> lambda,
              std::span<double> values) const;

 private:
  int m_ = 0;
  double ka_ = 0.0, kalpha_ = 0.0;
  std::vector<double> length_, angle_;        // D_i, theta_i (index i-1)
  std::vector<double> length_sq_, angle_sq_;  // squares
  std::vector<double> dot_c_, dot_r_;         // at blend j (1..m-1)
  std::vector<int> rows_, cols_;
};

}  // namespace pathbench
