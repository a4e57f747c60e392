// path_hessian.cpp — second derivatives of the scaled path rows.
//
//   end row    d / (2 L t) - tau:                 d2/dt2 = d / (L t^3)
//   middle row s (p/b^2 + q/a^2 - 2c/(ab)) - tau^2, s = 1/(4 L^2):
//     d2/da2   = s (6 q / a^4 - 4 c / (a^3 b))
//     d2/db2   = s (6 p / b^4 - 4 c / (a b^3))
//     d2/dadb  = s (-2 c / (a^2 b^2))
//     d2/dtau2 = -2
// with a = T_j, b = T_{j+1} at blend j, p = D_{j+1}^2, q = D_j^2, c =
// C_{j+1} (angular: theta^2 and R), exactly as PathProblem writes the rows.
#include "path_hessian.h"

#include <algorithm>
#include <cmath>

namespace pathbench {

ScaledPathHessian::ScaledPathHessian(const slp::path::PathSpec& spec) {
  m_ = spec.num_segments();
  ka_ = spec.limits.linear_acceleration;
  kalpha_ = spec.limits.angular_acceleration;
  const std::size_t m = static_cast<std::size_t>(m_);
  std::vector<Eigen::Vector3d> step(m);
  length_.resize(m);
  angle_.resize(m);
  length_sq_.resize(m);
  angle_sq_.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    step[i] = spec.positions[i + 1] - spec.positions[i];
    length_sq_[i] = step[i].squaredNorm();
    length_[i] = std::sqrt(length_sq_[i]);
    angle_[i] = spec.angles[i];
    angle_sq_[i] = angle_[i] * angle_[i];
  }
  dot_c_.assign(m + 1, 0.0);
  dot_r_.assign(m + 1, 0.0);
  for (std::size_t j = 1; j < m; ++j) {
    dot_c_[j] = step[j].dot(step[j - 1]);
    dot_r_[j] = spec.axes[j].dot(spec.axes[j - 1]) * angle_[j] * angle_[j - 1];
  }
  // Layout: [0, m) diagonal T; [m, 2m-1) (T_{j}, T_{j-1}) for blend j =
  // 1..m-1 (indices j, j-1); [2m-1, 3m-2) (tau_j, tau_j) for j = 1..m-1.
  for (int i = 0; i < m_; ++i) rows_.push_back(i), cols_.push_back(i);
  for (int j = 1; j < m_; ++j) rows_.push_back(j), cols_.push_back(j - 1);
  for (int j = 1; j < m_; ++j) rows_.push_back(m_ + j), cols_.push_back(m_ + j);
}

void ScaledPathHessian::Values(std::span<const double> x, std::span<const double> lambda,
                               std::span<double> values) const {
  std::fill(values.begin(), values.begin() + num_entries(), 0.0);
  const double* t = x.data();
  double* diag = values.data();
  double* off = values.data() + m_;
  double* tau_diag = values.data() + 2 * m_ - 1;
  const int row0 = 2 * m_;
  const auto end_row = [&](int segment, double lam_lin, double lam_ang) {
    const double tt = t[segment];
    const double inv_t3 = 1.0 / (tt * tt * tt);
    diag[segment] += (lam_lin * length_[segment] / ka_ +
                      lam_ang * angle_[segment] / kalpha_) * inv_t3;
  };
  end_row(0, lambda[row0], lambda[row0 + 1]);
  end_row(m_ - 1, lambda[row0 + 2 * m_], lambda[row0 + 2 * m_ + 1]);
  const double s_lin = 1.0 / (4.0 * ka_ * ka_);
  const double s_ang = 1.0 / (4.0 * kalpha_ * kalpha_);
  for (int j = 1; j < m_; ++j) {
    const double a = t[j - 1], b = t[j];
    const double wl = lambda[row0 + 2 * j] * s_lin;
    const double wa = lambda[row0 + 2 * j + 1] * s_ang;
    const double a2 = a * a, b2 = b * b;
    const double inv_a4 = 1.0 / (a2 * a2), inv_b4 = 1.0 / (b2 * b2);
    const double inv_a3b = 1.0 / (a2 * a * b), inv_ab3 = 1.0 / (a * b2 * b);
    const double inv_a2b2 = 1.0 / (a2 * b2);
    // p = coefficient of 1/b^2 (segment j+1 = index j), q of 1/a^2.
    const double pl = length_sq_[j], ql = length_sq_[j - 1], cl = dot_c_[j];
    const double pa = angle_sq_[j], qa = angle_sq_[j - 1], ca = dot_r_[j];
    diag[j - 1] += wl * (6.0 * ql * inv_a4 - 4.0 * cl * inv_a3b) +
                   wa * (6.0 * qa * inv_a4 - 4.0 * ca * inv_a3b);
    diag[j] += wl * (6.0 * pl * inv_b4 - 4.0 * cl * inv_ab3) +
               wa * (6.0 * pa * inv_b4 - 4.0 * ca * inv_ab3);
    off[j - 1] += -2.0 * inv_a2b2 * (wl * cl + wa * ca);
    tau_diag[j - 1] += -2.0 * (lambda[row0 + 2 * j] + lambda[row0 + 2 * j + 1]);
  }
}

}  // namespace pathbench
