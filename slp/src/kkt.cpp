// kkt.cpp — first-order optimality residuals and multiplier estimates.
//
// Two sources of multipliers, tried in this order:
//  1. The LP duals handed in by the engine, accepted only if every nonzero
//     multiplier sits on a row/column that is active at x on the side its
//     sign belongs to (y > 0 lower, y < 0 upper; either for equality rows,
//     fixed columns, or ranges so narrow that both sides are active).
//  2. A sparse least-squares estimate on the active set A:
//         min_y || grad_F - (J_A^T)_F y ||_2 ,
//     F = columns not at an active bound (the bound multipliers of the other
//     columns absorb their components exactly). The columns of (J_A^T)_F are
//     scaled to unit 2-norm first, so SPQR's rank-revealing tolerance (the
//     default, relative to the largest column norm) does not depend on how
//     the rows of g are scaled; y is unscaled afterwards.
//
// Everything is O(nnz) apart from the SPQR factorisation; no dense n x m or
// m x m object is formed.
#include "kkt.h"

#include <SuiteSparseQR.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

namespace slp::internal {
namespace {

constexpr std::uint8_t kLower = 1;  // active at (or within tolerance of) lower
constexpr std::uint8_t kUpper = 2;  // active at upper

/// Multipliers below this (times max(1, ||grad f||_inf)) count as zero.
constexpr double kZeroMultiplier = 1e-14;

/// cholmod_common with start/finish tied to scope.
class CholmodCommon {
 public:
  CholmodCommon() {
    cholmod_l_start(&cc_);
    cc_.print = 0;  // the engine reports failures itself
  }
  ~CholmodCommon() { cholmod_l_finish(&cc_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &cc_; }

 private:
  cholmod_common cc_;
};

bool Near(double v, double bound, double tol) {
  return std::isfinite(bound) && std::abs(v - bound) <= tol * (1.0 + std::abs(bound));
}

std::uint8_t Activity(double v, double lo, double up, double tol) {
  std::uint8_t a = 0;
  if (Near(v, lo, tol)) a |= kLower;
  if (Near(v, up, tol)) a |= kUpper;
  if (lo == up) a = kLower | kUpper;  // equality row / fixed column: free sign
  return a;
}

/// True if multiplier `mult` has the sign its activity allows (0 always does).
bool SignOk(double mult, std::uint8_t activity) {
  if (mult > 0.0) return (activity & kLower) != 0;
  if (mult < 0.0) return (activity & kUpper) != 0;
  return true;
}

/// |mult| times the slack to the bound the multiplier's sign attaches it to.
/// A multiplier whose bound is infinite is wrong-signed and is counted as
/// dual infeasibility instead, so it contributes 0 here.
double ComplementarityTerm(double mult, double v, double lo, double up) {
  if (mult > 0.0 && std::isfinite(lo)) return mult * std::max(0.0, v - lo);
  if (mult < 0.0 && std::isfinite(up)) return -mult * std::max(0.0, up - v);
  return 0.0;
}

double NoNan(double v) { return std::isnan(v) ? std::numeric_limits<double>::infinity() : v; }

/// r = grad - J^T y (O(nnz)).
void ReducedGradient(const NlpModel& model, const EvaluatedPoint& p,
                     const std::vector<double>& y, std::vector<double>& r) {
  const SparsityPattern& pat = model.pattern();
  r.assign(p.gradient.begin(), p.gradient.end());
  for (std::size_t k = 0; k < pat.size(); ++k) {
    const double yi = y[pat.rows[k]];
    if (yi != 0.0) r[pat.cols[k]] -= p.jacobian[k] * yi;
  }
}

/// Least-squares multipliers on the active rows (see the file comment).
/// Returns false if SPQR failed (y is then all zero).
bool LeastSquaresMultipliers(const NlpModel& model, const EvaluatedPoint& p,
                             const std::vector<std::uint8_t>& row_act,
                             const std::vector<std::uint8_t>& col_act,
                             std::vector<double>& y) {
  const int n = model.n(), m = model.m();
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& start = model.row_entry_start();
  const std::vector<int>& entries = model.row_entries();
  y.assign(m, 0.0);

  // F: free columns, numbered 0..|F|-1.
  std::vector<SuiteSparse_long> fpos(n, -1);
  SuiteSparse_long num_free = 0;
  for (int j = 0; j < n; ++j)
    if (col_act[j] == 0) fpos[j] = num_free++;
  if (num_free == 0) return true;  // every column absorbs its residual: y = 0

  // Columns of M = (J_A^T)_F, one per active row with a nonzero F-part.
  std::vector<int> sys_rows;        // model row of each column of M
  std::vector<double> col_scale;    // 1 / 2-norm of that column
  std::vector<SuiteSparse_long> colp{0};
  std::vector<std::pair<SuiteSparse_long, double>> colbuf;
  std::vector<SuiteSparse_long> mi;
  std::vector<double> mx;
  for (int i = 0; i < m; ++i) {
    if (row_act[i] == 0) continue;
    colbuf.clear();
    double norm2 = 0.0;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int k = entries[e];
      const SuiteSparse_long f = fpos[pat.cols[k]];
      const double v = p.jacobian[k];
      if (f < 0 || v == 0.0) continue;
      colbuf.emplace_back(f, v);
      norm2 += v * v;
    }
    if (colbuf.empty() || !(norm2 > 0.0) || !std::isfinite(norm2)) continue;
    const double s = 1.0 / std::sqrt(norm2);
    std::sort(colbuf.begin(), colbuf.end());
    for (const auto& [f, v] : colbuf) {
      mi.push_back(f);
      mx.push_back(v * s);
    }
    colp.push_back(static_cast<SuiteSparse_long>(mi.size()));
    sys_rows.push_back(i);
    col_scale.push_back(s);
  }
  const std::size_t num_cols = sys_rows.size();
  if (num_cols == 0) return true;  // no active row reaches a free column

  CholmodCommon cc;
  cholmod_sparse* a = cholmod_l_allocate_sparse(
      static_cast<std::size_t>(num_free), num_cols, mi.size(), /*sorted=*/1,
      /*packed=*/1, /*stype=*/0, CHOLMOD_REAL, cc.get());
  cholmod_dense* b = cholmod_l_allocate_dense(static_cast<std::size_t>(num_free), 1,
                                              static_cast<std::size_t>(num_free),
                                              CHOLMOD_REAL, cc.get());
  bool ok = a != nullptr && b != nullptr;
  if (ok) {
    std::copy(colp.begin(), colp.end(), static_cast<SuiteSparse_long*>(a->p));
    std::copy(mi.begin(), mi.end(), static_cast<SuiteSparse_long*>(a->i));
    std::copy(mx.begin(), mx.end(), static_cast<double*>(a->x));
    double* bx = static_cast<double*>(b->x);
    for (int j = 0; j < n; ++j)
      if (fpos[j] >= 0) bx[fpos[j]] = p.gradient[j];
    cholmod_dense* x = SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL,
                                             a, b, cc.get());
    ok = x != nullptr && x->nrow == num_cols;
    if (ok) {
      const double* xv = static_cast<const double*>(x->x);
      for (std::size_t c = 0; c < num_cols; ++c) {
        const double yi = xv[c] * col_scale[c];
        y[sys_rows[c]] = std::isfinite(yi) ? yi : 0.0;
      }
    }
    cholmod_l_free_dense(&x, cc.get());
  }
  cholmod_l_free_sparse(&a, cc.get());
  cholmod_l_free_dense(&b, cc.get());
  if (!ok) std::fill(y.begin(), y.end(), 0.0);
  return ok;
}

}  // namespace

KktEstimate ComputeKkt(const NlpModel& model, const EvaluatedPoint& p,
                       std::span<const double> lp_y, std::span<const double> lp_z,
                       double active_tolerance) {
  const NlpModel::KktTimer timer(model);
  const int n = model.n(), m = model.m();
  KktEstimate out;
  out.y.assign(m, 0.0);
  out.z.assign(n, 0.0);
  if (!p.has_values || !p.has_derivatives || static_cast<int>(p.x.size()) != n ||
      static_cast<int>(p.g.size()) != m || static_cast<int>(p.gradient.size()) != n ||
      p.jacobian.size() != model.pattern().size()) {
    return out;  // residuals stay NaN: not computed
  }
  if (!(active_tolerance >= 0.0)) active_tolerance = 0.0;

  const std::vector<double>& xl = model.x_lower();
  const std::vector<double>& xu = model.x_upper();
  const std::vector<double>& gl = model.g_lower();
  const std::vector<double>& gu = model.g_upper();

  double gnorm = 0.0;
  for (double v : p.gradient) gnorm = std::max(gnorm, std::abs(v));
  const double scale = std::max(1.0, gnorm);
  const double zero = kZeroMultiplier * scale;

  std::vector<std::uint8_t> row_act(m), col_act(n);
  for (int i = 0; i < m; ++i) row_act[i] = Activity(p.g[i], gl[i], gu[i], active_tolerance);
  for (int j = 0; j < n; ++j) col_act[j] = Activity(p.x[j], xl[j], xu[j], active_tolerance);

  // ---- 1. LP duals, if present and consistent with the active set at x ----
  // lp_z may be empty when lp_y is given: z then comes from the residual on
  // the active columns, as in the least-squares path.
  bool use_lp = static_cast<int>(lp_y.size()) == m &&
                (static_cast<int>(lp_z.size()) == n || lp_z.empty()) &&
                !(lp_y.empty() && lp_z.empty());
  // A dual that does not belong at x (wrong side, or a row inactive at x —
  // degenerate LPs leave tiny ones) is dropped rather than discarding the
  // whole vector; z is then recomputed from the residual on the active
  // columns. The result is still an honest multiplier vector whose
  // residual is reported, and the caller can compare it with others.
  bool z_dropped = false;
  if (use_lp) {
    for (int i = 0; i < m && use_lp; ++i) {
      const double v = lp_y[i];
      if (!std::isfinite(v)) use_lp = false;
      else if (std::abs(v) >= zero && SignOk(v, row_act[i])) out.y[i] = v;
    }
    for (std::size_t j = 0; j < lp_z.size() && use_lp; ++j) {
      const double v = lp_z[j];
      if (!std::isfinite(v)) use_lp = false;
      else if (std::abs(v) >= zero) {
        if (SignOk(v, col_act[j])) out.z[j] = v;
        else z_dropped = true;
      }
    }
  }
  const bool z_from_residual = !use_lp || lp_z.empty() || z_dropped;

  // ---- 2. otherwise least squares on the active set ----
  if (!use_lp) {
    std::fill(out.z.begin(), out.z.end(), 0.0);
    (void)LeastSquaresMultipliers(model, p, row_act, col_act, out.y);
    // A failed factorisation leaves y = 0: the residuals then say so.
  }
  out.residuals.multiplier_source = use_lp ? "lp-duals" : "least-squares";

  auto residuals = [&](KktEstimate& e, bool z_from_res) {
    std::vector<double> r;
    ReducedGradient(model, p, e.y, r);
    double stat = 0.0, dual_inf = 0.0, comp = 0.0;
    for (int j = 0; j < n; ++j) {
      if (z_from_res) e.z[j] = col_act[j] != 0 ? r[j] : 0.0;
      stat = std::max(stat, NoNan(std::abs(r[j] - e.z[j])));
      const double zj = e.z[j];
      if (zj == 0.0) continue;
      if (!SignOk(zj, col_act[j])) dual_inf = std::max(dual_inf, NoNan(std::abs(zj)));
      comp = std::max(comp, NoNan(ComplementarityTerm(zj, p.x[j], xl[j], xu[j])));
    }
    for (int i = 0; i < m; ++i) {
      const double yi = e.y[i];
      if (yi == 0.0) continue;
      if (!SignOk(yi, row_act[i])) dual_inf = std::max(dual_inf, std::abs(yi));
      comp = std::max(comp, NoNan(ComplementarityTerm(yi, p.g[i], gl[i], gu[i])));
    }
    e.residuals.stationarity = std::max(stat, dual_inf) / scale;
    e.residuals.complementarity = comp / scale;
    e.residuals.feasibility = NoNan(model.MaxViolation(p));
  };
  residuals(out, z_from_residual);
  // Cleaned LP duals that do not certify x are compared with the
  // least-squares estimate; the smaller residual wins (both are honest).
  if (use_lp && std::max(out.residuals.stationarity, out.residuals.complementarity) > 1e-12) {
    KktEstimate ls;
    ls.y.assign(m, 0.0);
    ls.z.assign(n, 0.0);
    (void)LeastSquaresMultipliers(model, p, row_act, col_act, ls.y);
    ls.residuals.multiplier_source = "least-squares";
    residuals(ls, true);
    if (std::max(ls.residuals.stationarity, ls.residuals.complementarity) <
        std::max(out.residuals.stationarity, out.residuals.complementarity))
      out = std::move(ls);
  }
  return out;
}

}  // namespace slp::internal
