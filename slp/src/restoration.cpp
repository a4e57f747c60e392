// restoration.cpp — Gauss-Newton feasibility restoration onto violated rows.
//
// One step: V = violated rows, r_V = g_V - (the violated bound of each row),
// d = minimum-2-norm solution of J_V d = -r_V (SuiteSparseQR_min2norm: QR of
// J_V^T when |V| < #columns, least squares otherwise). The rows of J_V are
// scaled to unit 2-norm first; for a consistent system of full row rank this
// leaves d unchanged and makes SPQR's rank tolerance independent of the
// scaling of g. Columns with lower == upper never move. A column the step
// would carry across one of its bounds is fixed at that bound (d_j = bound -
// x_j, i.e. 0 for a column already at it), its contribution is moved to the
// right-hand side, and the system is solved once more for the others; the
// result is finally clamped into the bounds.
//
// The iteration stops with success as soon as a point is feasible, and gives
// up when an evaluation fails, the l1 row violation does not decrease, or
// max_steps steps have been taken.
#include "restoration.h"

#include <SuiteSparseQR.hpp>

#include "sparse_kkt.h"  // CholmodCommon

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace slp::internal {
namespace {

/// The bound row i violates at gi (only called for violated rows).
double ViolatedBound(const NlpModel& model, int i, double gi) {
  return gi < model.g_lower()[i] ? model.g_lower()[i] : model.g_upper()[i];
}

/// Minimum-norm d (entries of the columns with movable[j]) solving
/// J_V d = rhs in the least-squares sense. d must be zero on entry for the
/// movable columns; other entries are left alone. Returns false if SPQR
/// fails, nothing can move, or the result is not finite.
bool MinNormSolve(const NlpModel& model, const EvaluatedPoint& p,
                  const std::vector<int>& rows, const std::vector<double>& rhs,
                  const std::vector<char>& movable, std::vector<double>& d) {
  const int n = model.n();
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& start = model.row_entry_start();
  const std::vector<int>& entries = model.row_entries();

  // Row scales; rows with no movable nonzero are dropped from the system.
  std::vector<double> row_scale(rows.size(), 0.0);
  std::vector<SuiteSparse_long> sys_row(rows.size(), -1);
  SuiteSparse_long num_rows = 0;
  std::vector<SuiteSparse_long> cpos(n, -1);
  std::vector<int> sys_cols;  // model column of each system column
  std::vector<SuiteSparse_long> count;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int i = rows[r];
    double norm2 = 0.0;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int k = entries[e];
      if (movable[pat.cols[k]]) norm2 += p.jacobian[k] * p.jacobian[k];
    }
    if (!(norm2 > 0.0) || !std::isfinite(norm2)) continue;
    row_scale[r] = 1.0 / std::sqrt(norm2);
    sys_row[r] = num_rows++;
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int k = entries[e];
      const int j = pat.cols[k];
      if (!movable[j] || p.jacobian[k] == 0.0) continue;
      if (cpos[j] < 0) {
        cpos[j] = static_cast<SuiteSparse_long>(sys_cols.size());
        sys_cols.push_back(j);
        count.push_back(0);
      }
      ++count[cpos[j]];
    }
  }
  const std::size_t num_cols = sys_cols.size();
  if (num_rows == 0 || num_cols == 0) return false;

  std::vector<SuiteSparse_long> colp(num_cols + 1, 0);
  for (std::size_t c = 0; c < num_cols; ++c) colp[c + 1] = colp[c] + count[c];
  const auto nnz = static_cast<std::size_t>(colp[num_cols]);

  CholmodCommon cc;
  cholmod_sparse* a = cholmod_l_allocate_sparse(static_cast<std::size_t>(num_rows),
                                                num_cols, nnz, /*sorted=*/1,
                                                /*packed=*/1, /*stype=*/0,
                                                CHOLMOD_REAL, cc.get());
  cholmod_dense* b = cholmod_l_allocate_dense(static_cast<std::size_t>(num_rows), 1,
                                              static_cast<std::size_t>(num_rows),
                                              CHOLMOD_REAL, cc.get());
  bool ok = a != nullptr && b != nullptr;
  if (ok) {
    auto* ap = static_cast<SuiteSparse_long*>(a->p);
    auto* ai = static_cast<SuiteSparse_long*>(a->i);
    auto* ax = static_cast<double*>(a->x);
    auto* bx = static_cast<double*>(b->x);
    std::copy(colp.begin(), colp.end(), ap);
    std::vector<SuiteSparse_long> fill(colp.begin(), colp.end() - 1);
    // Rows are visited in increasing system order, so each column's row
    // indices come out sorted.
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (sys_row[r] < 0) continue;
      const int i = rows[r];
      bx[sys_row[r]] = rhs[r] * row_scale[r];
      for (int e = start[i]; e < start[i + 1]; ++e) {
        const int k = entries[e];
        const SuiteSparse_long c = cpos[pat.cols[k]];
        if (c < 0 || p.jacobian[k] == 0.0) continue;
        ai[fill[c]] = sys_row[r];
        ax[fill[c]] = p.jacobian[k] * row_scale[r];
        ++fill[c];
      }
    }
    cholmod_dense* x = SuiteSparseQR_min2norm<double>(SPQR_ORDERING_DEFAULT,
                                                      SPQR_DEFAULT_TOL, a, b, cc.get());
    ok = x != nullptr && x->nrow == num_cols;
    if (ok) {
      const auto* xv = static_cast<const double*>(x->x);
      for (std::size_t c = 0; c < num_cols && ok; ++c) ok = std::isfinite(xv[c]);
      if (ok)
        for (std::size_t c = 0; c < num_cols; ++c) d[sys_cols[c]] = xv[c];
    }
    cholmod_l_free_dense(&x, cc.get());
  }
  cholmod_l_free_sparse(&a, cc.get());
  cholmod_l_free_dense(&b, cc.get());
  return ok;
}

/// One Gauss-Newton step at p (values and derivatives present) for rows.
bool GaussNewtonStep(const NlpModel& model, const EvaluatedPoint& p,
                     const std::vector<int>& violated, const std::vector<int>& hold,
                     std::vector<double>& d) {
  std::vector<int> rows(violated);
  rows.insert(rows.end(), hold.begin(), hold.end());
  const int n = model.n();
  const std::vector<double>& xl = model.x_lower();
  const std::vector<double>& xu = model.x_upper();
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& start = model.row_entry_start();
  const std::vector<int>& entries = model.row_entries();

  std::vector<double> rhs(rows.size(), 0.0);  // held rows: J_i d = 0
  for (std::size_t r = 0; r < violated.size(); ++r) {
    const int i = rows[r];
    rhs[r] = ViolatedBound(model, i, p.g[i]) - p.g[i];
  }
  std::vector<char> movable(n);
  for (int j = 0; j < n; ++j) movable[j] = xl[j] < xu[j] ? 1 : 0;

  d.assign(n, 0.0);
  if (!MinNormSolve(model, p, rows, rhs, movable, d)) return false;

  // Columns the step carries across a bound: fix them at that bound.
  bool any_fixed = false;
  for (int j = 0; j < n; ++j) {
    if (!movable[j] || d[j] == 0.0) continue;
    const double to = p.x[j] + d[j];
    if (to < xl[j]) {
      d[j] = xl[j] - p.x[j];
    } else if (to > xu[j]) {
      d[j] = xu[j] - p.x[j];
    } else {
      continue;
    }
    movable[j] = 0;
    any_fixed = true;
  }
  if (!any_fixed) return true;

  // Move the fixed columns' contribution to the right-hand side and solve
  // once more for the rest (if nothing is left to move, keep the fixed part).
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int i = rows[r];
    for (int e = start[i]; e < start[i + 1]; ++e) {
      const int k = entries[e];
      const int j = pat.cols[k];
      if (!movable[j]) rhs[r] -= p.jacobian[k] * d[j];
    }
  }
  std::vector<double> d2(d);
  for (int j = 0; j < n; ++j)
    if (movable[j]) d2[j] = 0.0;
  if (MinNormSolve(model, p, rows, rhs, movable, d2)) d = std::move(d2);
  // else: keep the first step; the clamp below handles the bounds.
  return true;
}

}  // namespace

bool RestoreFeasibility(const NlpModel& model, EvaluatedPoint& trial,
                        const RestorationOptions& options) {
  const int n = model.n(), m = model.m();
  if (!trial.has_values || static_cast<int>(trial.x.size()) != n ||
      static_cast<int>(trial.g.size()) != m || options.max_steps <= 0)
    return false;

  std::vector<int> rows;
  model.ViolatedRows(trial, rows);
  if (rows.empty() || rows.size() > static_cast<std::size_t>(std::max(0, options.max_rows)))
    return false;
  for (int i : rows) {
    const double bound = ViolatedBound(model, i, trial.g[i]);
    if (model.RowViolation(i, trial.g[i]) > options.max_violation * (1.0 + std::abs(bound)))
      return false;
  }

  EvaluatedPoint current = trial;
  if (!current.has_derivatives || current.gradient.size() != static_cast<std::size_t>(n) ||
      current.jacobian.size() != model.pattern().size()) {
    if (!model.EvaluateDerivatives(current)) return false;
  }
  double violation = model.L1Violation(current);
  std::vector<double> d;
  std::vector<int> hold;
  const auto tight_rows = [&](const EvaluatedPoint& p) {
    hold.clear();
    if (!options.hold_active_rows) return;
    const std::vector<double>& lo = model.g_lower();
    const std::vector<double>& up = model.g_upper();
    for (int i = 0; i < m; ++i) {
      if (model.RowViolation(i, p.g[i]) > 0.0) continue;  // violated: in rows
      const double v = p.g[i];
      const bool at_lo = std::isfinite(lo[i]) && v - lo[i] <= options.hold_tolerance * (1.0 + std::abs(lo[i]));
      const bool at_up = std::isfinite(up[i]) && up[i] - v <= options.hold_tolerance * (1.0 + std::abs(up[i]));
      if (at_lo || at_up) hold.push_back(i);
    }
  };
  for (int step = 0; step < options.max_steps; ++step) {
    if (step > 0) {
      model.ViolatedRows(current, rows);
      if (rows.empty()) return false;  // rows fine but still infeasible (columns)
    }
    tight_rows(current);
    if (!GaussNewtonStep(model, current, rows, hold, d)) return false;

    EvaluatedPoint next;
    next.x.resize(n);
    for (int j = 0; j < n; ++j) next.x[j] = current.x[j] + d[j];
    model.ProjectOnBounds(next.x);
    if (!model.EvaluateValues(next)) return false;
    if (model.IsFeasible(next)) {
      trial = std::move(next);
      return true;
    }
    const double next_violation = model.L1Violation(next);
    if (!(next_violation < violation)) return false;  // not converging
    violation = next_violation;
    if (step + 1 < options.max_steps) {
      if (!model.EvaluateDerivatives(next)) return false;
      current = std::move(next);
    }
  }
  return false;
}

}  // namespace slp::internal
