// eqp_step.cpp — the trust region's second-order step (see eqp_step.h).
#include "eqp_step.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "sparse_kkt.h"

namespace slp::internal {
namespace {

/// The penalty model q(d) = w g^T d + 1/2 d_F^T (H + sigma I) d_F
/// + nu sum_i viol_i(g_i + J_i d) around x.
class PenaltyModel {
 public:
  PenaltyModel(const NlpModel& model, const EvaluatedPoint& x, double weight, double nu)
      : model_(model), x_(x), weight_(weight), nu_(nu) {}

  void SetHessian(const std::vector<int>& free_cols, std::vector<SuiteSparse_long> colp,
                  std::vector<SuiteSparse_long> rowi, std::vector<double> val, double sigma) {
    free_ = free_cols;
    colp_ = std::move(colp);
    rowi_ = std::move(rowi);
    val_ = std::move(val);
    sigma_ = sigma;
  }

  /// J d (length m).
  void Jacobian(const std::vector<double>& d, std::vector<double>& jd) const {
    const SparsityPattern& pat = model_.pattern();
    jd.assign(model_.m(), 0.0);
    for (std::size_t k = 0; k < pat.size(); ++k) jd[pat.rows[k]] += x_.jacobian[k] * d[pat.cols[k]];
  }

  /// q(d) - w f; jd = J d.
  [[nodiscard]] double Value(const std::vector<double>& d, const std::vector<double>& jd,
                             bool quadratic) const {
    double lin = 0.0;
    for (int j = 0; j < model_.n(); ++j) lin += x_.gradient[j] * d[j];
    double quad = 0.0;
    if (quadratic) {
      for (std::size_t c = 0; c < free_.size(); ++c) {
        const double dc = d[free_[c]];
        if (dc == 0.0) continue;
        double s = sigma_ * dc;
        for (SuiteSparse_long e = colp_[c]; e < colp_[c + 1]; ++e) s += val_[e] * d[free_[rowi_[e]]];
        quad += dc * s;
      }
    }
    double viol = 0.0;
    for (int i = 0; i < model_.m(); ++i) viol += model_.RowViolation(i, x_.g[i] + jd[i]);
    return weight_ * lin + 0.5 * quad + nu_ * viol;
  }

 private:
  const NlpModel& model_;
  const EvaluatedPoint& x_;
  double weight_, nu_;
  std::vector<int> free_;
  std::vector<SuiteSparse_long> colp_, rowi_;
  std::vector<double> val_;
  double sigma_ = 0.0;
};

bool Near(double v, double bound, double tol) {
  return std::isfinite(bound) && std::abs(v - bound) <= tol * (1.0 + std::abs(bound));
}

/// CHOLMOD factor of a symmetric matrix (full CSC given, upper part used),
/// re-factorised with shifts.
class ShiftedCholesky {
 public:
  /// colp/rowi/val: compressed columns (rows sorted); a missing diagonal
  /// entry is added as an explicit zero so that shifts reach it.
  ShiftedCholesky(long long dim, const std::vector<SuiteSparse_long>& colp,
                  const std::vector<SuiteSparse_long>& rowi, const std::vector<double>& val)
      : dim_(dim) {
    std::vector<SuiteSparse_long> p(dim + 1, 0), r;
    r.reserve(rowi.size() + dim);
    base_.reserve(rowi.size() + dim);
    diag_.assign(dim, -1);
    for (long long c = 0; c < dim; ++c) {
      bool have = false;
      for (SuiteSparse_long e = colp[c]; e <= colp[c + 1]; ++e) {
        const bool end = e == colp[c + 1];
        if (!have && (end || rowi[e] > c)) {
          diag_[c] = static_cast<long long>(r.size());
          r.push_back(c);
          base_.push_back(0.0);
          have = true;
        }
        if (end) break;
        if (rowi[e] == c) {
          diag_[c] = static_cast<long long>(r.size());
          have = true;
        }
        r.push_back(rowi[e]);
        base_.push_back(val[e]);
      }
      p[c + 1] = static_cast<SuiteSparse_long>(r.size());
    }
    a_ = cholmod_l_allocate_sparse(static_cast<std::size_t>(dim), static_cast<std::size_t>(dim),
                                   r.size(), 1, 1, /*stype=*/1, CHOLMOD_REAL, cc_.get());
    if (a_ == nullptr) return;
    std::copy(p.begin(), p.end(), static_cast<SuiteSparse_long*>(a_->p));
    std::copy(r.begin(), r.end(), static_cast<SuiteSparse_long*>(a_->i));
    std::copy(base_.begin(), base_.end(), static_cast<double*>(a_->x));
    // Supernodal is always LL^T, so an indefinite matrix fails (a
    // simplicial LDL^T would factorise it without complaint).
    cc_.get()->supernodal = CHOLMOD_SUPERNODAL;
    l_ = cholmod_l_analyze(a_, cc_.get());
  }
  ~ShiftedCholesky() {
    if (l_ != nullptr) cholmod_l_free_factor(&l_, cc_.get());
    if (a_ != nullptr) cholmod_l_free_sparse(&a_, cc_.get());
  }
  ShiftedCholesky(const ShiftedCholesky&) = delete;
  ShiftedCholesky& operator=(const ShiftedCholesky&) = delete;

  /// Factorises A + shift I; true if positive definite.
  bool Factorize(double shift) {
    if (l_ == nullptr) return false;
    double* ax = static_cast<double*>(a_->x);
    std::copy(base_.begin(), base_.end(), ax);
    for (long long c = 0; c < dim_; ++c) ax[diag_[c]] += shift;
    const int ok = cholmod_l_factorize(a_, l_, cc_.get());
    return ok && cc_.get()->status == CHOLMOD_OK && l_->minor == static_cast<std::size_t>(dim_);
  }
  /// Solves (A + shift I) u = rhs with the last factor.
  bool Solve(const std::vector<double>& rhs, std::vector<double>& u) {
    cholmod_dense* b = cholmod_l_allocate_dense(static_cast<std::size_t>(dim_), 1,
                                                static_cast<std::size_t>(dim_), CHOLMOD_REAL,
                                                cc_.get());
    if (b == nullptr) return false;
    std::copy(rhs.begin(), rhs.end(), static_cast<double*>(b->x));
    cholmod_dense* x = cholmod_l_solve(CHOLMOD_A, l_, b, cc_.get());
    bool ok = x != nullptr;
    if (ok) {
      const double* xx = static_cast<const double*>(x->x);
      u.assign(xx, xx + dim_);
      for (double v : u) ok = ok && std::isfinite(v);
    }
    cholmod_l_free_dense(&x, cc_.get());
    cholmod_l_free_dense(&b, cc_.get());
    return ok;
  }

 private:
  CholmodCommon cc_;
  long long dim_;
  cholmod_sparse* a_ = nullptr;
  cholmod_factor* l_ = nullptr;
  std::vector<double> base_;
  std::vector<long long> diag_;
};

bool Fail(EqpStep* step, const char* why) {
  step->why = why;
  return false;
}

bool EqpImpl(const NlpModel& model, const EvaluatedPoint& x, std::span<const double> lp_x,
             std::span<const double> y, std::span<const double> box_lo,
             std::span<const double> box_hi, double weight, double nu, const EqpOptions& o,
             EqpStep* out) {
  const int n = model.n(), m = model.m();
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& rstart = model.row_entry_start();
  const std::vector<int>& rentries = model.row_entries();
  const std::vector<double>& xl = model.x_lower();
  const std::vector<double>& xu = model.x_upper();
  const std::vector<double>& gl = model.g_lower();
  const std::vector<double>& gu = model.g_upper();
  if (!x.has_values || !x.has_derivatives || static_cast<int>(lp_x.size()) != n ||
      static_cast<int>(y.size()) != m || static_cast<int>(box_lo.size()) != n ||
      static_cast<int>(box_hi.size()) != n)
    return Fail(out, "bad input");

  PenaltyModel q(model, x, weight, nu);
  std::vector<double> d_lp(n);
  for (int j = 0; j < n; ++j) d_lp[j] = lp_x[j] - x.x[j];
  std::vector<double> jd_lp;
  q.Jacobian(d_lp, jd_lp);

  // 1. Working set and penalty gradient.
  std::vector<int> w_rows;
  std::vector<double> w_target;
  std::vector<double> gp(x.gradient.begin(), x.gradient.end());
  for (double& v : gp) v *= weight;
  for (int i = 0; i < m; ++i) {
    const double v = x.g[i] + jd_lp[i];
    const double tl = o.active_tolerance * (1.0 + std::abs(gl[i]));
    const double tu = o.active_tolerance * (1.0 + std::abs(gu[i]));
    if (Near(v, gl[i], o.active_tolerance)) {
      w_rows.push_back(i);
      w_target.push_back(gl[i]);
    } else if (Near(v, gu[i], o.active_tolerance)) {
      w_rows.push_back(i);
      w_target.push_back(gu[i]);
    } else if (!model.row_is_linear(i) && (v < gl[i] - tl || v > gu[i] + tu)) {
      const double s = v > gu[i] ? nu : -nu;
      for (int r = rstart[i]; r < rstart[i + 1]; ++r) {
        const int k = rentries[r];
        gp[pat.cols[k]] += s * x.jacobian[k];
      }
    }
  }
  std::vector<int> free_cols, fpos(n, -1);
  std::vector<double> d_eqp(n, 0.0);
  for (int j = 0; j < n; ++j) {
    if (xl[j] == xu[j] || Near(lp_x[j], xl[j], 1e-12) || Near(lp_x[j], xu[j], 1e-12)) {
      const double b = xl[j] == xu[j] || Near(lp_x[j], xl[j], 1e-12) ? xl[j] : xu[j];
      d_eqp[j] = b - x.x[j];
    } else {
      fpos[j] = static_cast<int>(free_cols.size());
      free_cols.push_back(j);
    }
  }
  const long long nf = static_cast<long long>(free_cols.size());
  const long long nw = static_cast<long long>(w_rows.size());
  out->working_rows = static_cast<int>(nw);
  if (nf == 0) return Fail(out, "no free columns");

  // 2. Hessian of the Lagrangian over the free columns.
  ColumnEntries columns(model);
  FdHessian fd(model, columns);
  out->colours = fd.Colour(free_cols, fpos, y, weight);
  if (out->colours == 0) return Fail(out, "no curvature");
  if (out->colours > o.max_colours) return Fail(out, "too many colours");
  std::vector<SparseEntry> h;
  if (!fd.Evaluate(x, y, weight, h)) return Fail(out, "Hessian evaluation failed");
  std::vector<SuiteSparse_long> hp, hi;
  std::vector<double> hv;
  ToCompressedColumns(nf, h, hp, hi, hv);
  std::vector<SparseEntry>().swap(h);
  double hnorm = 0.0;  // Gershgorin bound (H symmetric: column sums = row sums)
  for (long long c = 0; c < nf; ++c) {
    double s = 0.0;
    for (SuiteSparse_long e = hp[c]; e < hp[c + 1]; ++e) s += std::abs(hv[e]);
    hnorm = std::max(hnorm, s);
  }
  if (!(hnorm > 0.0) || !std::isfinite(hnorm)) return Fail(out, "no curvature");

  // 3. Working rows on the free columns, residuals with the fixed steps.
  std::vector<SparseEntry> jw;  // (col = free index, row = w index)
  std::vector<double> rw(nw, 0.0), row_scale(nw, 0.0);
  for (long long a = 0; a < nw; ++a) {
    const int i = w_rows[a];
    double r = x.g[i] - w_target[a], norm2 = 0.0;
    for (int q2 = rstart[i]; q2 < rstart[i + 1]; ++q2) {
      const int k = rentries[q2];
      const int j = pat.cols[k];
      const double v = x.jacobian[k];
      if (v == 0.0) continue;
      if (fpos[j] < 0) {
        r += v * d_eqp[j];
      } else {
        jw.push_back({fpos[j], a, v});
        norm2 += v * v;
      }
    }
    rw[a] = r;
    row_scale[a] = norm2 > 0.0 ? 1.0 / std::sqrt(norm2) : 0.0;
  }

  // 4. Inertia control: H + sigma I + rho J_W^T J_W (scaled rows) positive
  // definite proves H + sigma I positive definite on null(J_W).
  std::vector<SparseEntry> a_ent;
  a_ent.reserve(hv.size() + nf);
  for (long long c = 0; c < nf; ++c)
    for (SuiteSparse_long e = hp[c]; e < hp[c + 1]; ++e) a_ent.push_back({c, hi[e], hv[e]});
  if (nw > 0) {
    std::vector<std::vector<std::pair<long long, double>>> by_row(nw);
    for (const SparseEntry& e : jw) by_row[e.row].push_back({e.col, e.v * row_scale[e.row]});
    long long product = 0;
    for (const auto& r : by_row) product += static_cast<long long>(r.size()) * r.size();
    if (product > o.max_product_entries) return Fail(out, "working rows too dense");
    const double rho = 10.0 * (1.0 + hnorm);
    for (const auto& r : by_row)
      for (const auto& [c1, v1] : r)
        for (const auto& [c2, v2] : r) a_ent.push_back({c1, c2, rho * v1 * v2});
  }
  std::vector<SuiteSparse_long> ap, ai;
  std::vector<double> av;
  ToCompressedColumns(nf, a_ent, ap, ai, av);
  std::vector<SparseEntry>().swap(a_ent);
  ShiftedCholesky chol(nf, ap, ai, av);
  double sigma = 0.0;
  bool pd = chol.Factorize(0.0);
  for (double s = 1e-4 * hnorm; !pd && s <= 2.0 * hnorm * 1.0001; s *= 10.0) {
    sigma = std::min(s, 2.0 * hnorm);
    pd = chol.Factorize(sigma);
  }
  if (!pd) {
    sigma = 2.0 * hnorm;
    pd = chol.Factorize(sigma);
  }
  if (!pd) return Fail(out, "Cholesky failed");
  out->sigma = sigma;

  // 5. The EQP step on the free columns.
  std::vector<double> rhs(nf + nw, 0.0), u;
  for (long long f = 0; f < nf; ++f) rhs[f] = -gp[free_cols[f]];
  if (nw == 0) {
    if (!chol.Solve(rhs, u)) return Fail(out, "solve failed");
  } else {
    std::vector<SparseEntry> kkt;
    kkt.reserve(hv.size() + nf + 2 * jw.size());
    for (long long c = 0; c < nf; ++c)
      for (SuiteSparse_long e = hp[c]; e < hp[c + 1]; ++e) kkt.push_back({c, hi[e], hv[e]});
    if (sigma > 0.0)
      for (long long c = 0; c < nf; ++c) kkt.push_back({c, c, sigma});
    for (const SparseEntry& e : jw) {
      kkt.push_back({nf + e.row, e.col, -e.v});  // -J_W^T
      kkt.push_back({e.col, nf + e.row, e.v});   //  J_W
    }
    for (long long a = 0; a < nw; ++a) rhs[nf + a] = -rw[a];
    if (!SolveSquareQr(nf + nw, std::move(kkt), rhs, u)) return Fail(out, "KKT solve failed");
  }
  for (long long f = 0; f < nf; ++f) d_eqp[free_cols[f]] = u[f];
  q.SetHessian(free_cols, std::move(hp), std::move(hi), std::move(hv), sigma);

  // 6. Cauchy step along the LP step.
  std::vector<double> zero(n, 0.0), jd_zero(m, 0.0);
  const double q0 = q.Value(zero, jd_zero, false);
  const double pred_lin = q0 - q.Value(d_lp, jd_lp, false);
  if (!(pred_lin > 0.0)) return Fail(out, "no linear decrease");
  std::vector<double> d_c(n), jd_c(m);
  double beta = 1.0, pred_c = 0.0;
  for (;; beta *= 0.5) {
    for (int j = 0; j < n; ++j) d_c[j] = beta * d_lp[j];
    for (int i = 0; i < m; ++i) jd_c[i] = beta * jd_lp[i];
    pred_c = q0 - q.Value(d_c, jd_c, true);
    if (pred_c >= 0.1 * beta * pred_lin || beta < 1e-3) break;
  }
  out->beta = beta;

  // 7. Combination d_C + alpha (d_EQP - d_C) inside the box and the linear
  // rows (never more violated than at d_C).
  std::vector<double> jd_e;
  q.Jacobian(d_eqp, jd_e);
  double alpha_max = 1.0;
  auto limit = [&alpha_max](double from, double to, double lo, double up) {
    const double u2 = std::max(up, from), l2 = std::min(lo, from);
    if (to > u2) alpha_max = std::min(alpha_max, (u2 - from) / (to - from));
    if (to < l2) alpha_max = std::min(alpha_max, (l2 - from) / (to - from));
  };
  for (int j = 0; j < n; ++j)
    limit(x.x[j] + d_c[j], x.x[j] + d_eqp[j], box_lo[j], box_hi[j]);
  for (int i = 0; i < m; ++i)
    if (model.row_is_linear(i)) limit(x.g[i] + jd_c[i], x.g[i] + jd_e[i], gl[i], gu[i]);
  alpha_max = std::max(alpha_max, 0.0);
  std::vector<double> d(n), jd(m);
  for (double alpha = alpha_max; alpha >= 1e-3; alpha *= 0.5) {
    for (int j = 0; j < n; ++j) d[j] = d_c[j] + alpha * (d_eqp[j] - d_c[j]);
    for (int i = 0; i < m; ++i) jd[i] = jd_c[i] + alpha * (jd_e[i] - jd_c[i]);
    const double pred = q0 - q.Value(d, jd, true);
    if (pred > 0.0 && pred >= pred_c) {
      out->x.assign(n, 0.0);
      for (int j = 0; j < n; ++j) out->x[j] = x.x[j] + d[j];
      model.ProjectOnBounds(out->x);
      out->predicted = pred;
      out->alpha = alpha;
      return true;
    }
  }
  return Fail(out, "no model decrease");
}

}  // namespace

bool ComputeEqpStep(const NlpModel& model, const EvaluatedPoint& x, std::span<const double> lp_x,
                    std::span<const double> row_duals, std::span<const double> box_lo,
                    std::span<const double> box_hi, double weight, double nu,
                    const EqpOptions& options, EqpStep* step) {
  EqpStep local;
  EqpStep* out = step != nullptr ? step : &local;
  *out = EqpStep{};
  try {
    return EqpImpl(model, x, lp_x, row_duals, box_lo, box_hi, weight, nu, options, out);
  } catch (...) {
    out->why = "exception";
    return false;
  }
}

}  // namespace slp::internal
