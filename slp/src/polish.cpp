// polish.cpp — active-set Newton polish of a converged point (see polish.h).
//
// Outline:
//  1. Active set at the start point x0: rows within active_tolerance of a
//     finite bound, and the rows the caller's LP held active
//     (PolishOptions::lp_active_rows) on their nearer finite bound (A; the
//     row's target is that bound); columns at a bound (fixed there; every
//     other column is free, F).
//  2. Newton's method on  (grad f - J_A^T y)_F = 0,  g_A(x) = t_A  in the
//     unknowns (x_F, y_A). Each step solves the square, possibly
//     rank-deficient system
//         [ H_FF   -J_AF^T ] [ d_F   ]   [ -grad f_F   ]
//         [ J_AF    0      ] [ y_new ] = [ -(g_A - t_A)]
//     by SolveSquareQr (sparse_kkt.h): SPQR's least-squares solution of the
//     equilibrated system; a long chain's is damped by 1e-9, so that it is
//     the minimum-norm solution whatever the column order. H is the Hessian of
//     the Lagrangian at the current (x, y), by forward differences of the
//     gradient and Jacobian.
//  3. The Hessian: columns are grouped so that no active nonlinear row (and,
//     if the objective is nonlinear, no pair at all) contains two columns of
//     a group; one derivative evaluation per group then gives every entry
//     d J_ik / d x_j of the rows i containing j, attributed to the unique
//     perturbed column j in row i. H_cj = sum_i -y_i dJ_ic/dx_j (+ d grad_c
//     / d x_j). Cost per Newton step: #groups derivative evaluations plus
//     O(sum over perturbed columns of their rows' lengths).
//  4. A full step is kept only if every free column stays within its bounds,
//     the point evaluates and every inactive row stays within its allowance
//     (its violation at x0 plus 1e-12 (1 + |bound|): the polish never makes
//     a row more infeasible, even inside the feasibility tolerance);
//     otherwise the Newton loop stops (no cut-back: near a KKT point of this
//     active set a blocked step means the active set is wrong).
//  5. The best iterate (smallest Newton residual among those with every row
//     within its allowance — an active row, once the residual is at most
//     1e-10, within the residual beyond it — and f not raised) is checked:
//     multipliers of the right signs, model.IsFeasible, and ComputeKkt with
//     these multipliers must report a smaller residual than `current`.
//  6. One retry from x0 with a smaller active set, if the first run's best
//     iterate had wrong-signed multipliers (those rows/columns are
//     released), or if some row ended outside its allowance: then the
//     active rows' equations were inconsistent (dependent rows with
//     different slacks — a weakly active row that is really inactive), and
//     the active rows not on their target at x0 are released (or, if there
//     are none, the rows that ended outside). The better certified of the
//     two runs' acceptable points is returned. While a retry converges and
//     fails only on signs, up to three more releases follow (an active-set
//     method's dropping of constraints whose multipliers have the wrong
//     sign).
//
// A row that is violated at x0 (within the feasibility tolerance, as the
// trust region may leave it) is held at its current value rather than
// pulled onto its bound, so that the polish never buys feasibility with
// objective: t_i = g_i(x0) for such rows, the bound otherwise.
//
// SLP_DEBUG_POLISH (environment) prints one line per Newton step to stderr.
#include "polish.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>
#include <vector>

#include "sparse_kkt.h"

namespace slp::internal {
namespace {

/// Multipliers below this (times max(1, ||grad f||_inf)) count as zero (as
/// in kkt.cpp).
constexpr double kZeroMultiplier = 1e-14;

/// Row violation (times 1 + |bound|) a polished point may add to the start
/// point's.
constexpr double kRounding = 1e-12;

/// A Newton residual at or below this is converged to rounding (see Run).
constexpr double kConvergedResidual = 1e-10;

/// Violated rows (relative to 1 + |bound|) that a polish from an infeasible
/// point (PolishOptions::restore_violated_rows) pulls onto their bound even
/// beyond active_tolerance.
constexpr double kRestoreBelow = 1e-4;

bool Near(double v, double bound, double tol) {
  return std::isfinite(bound) && std::abs(v - bound) <= tol * (1.0 + std::abs(bound));
}

double Residual(const KktEstimate& k) {
  if (!k.residuals.computed()) return std::numeric_limits<double>::infinity();
  const double r = std::max(k.residuals.stationarity, k.residuals.complementarity);
  return std::isnan(r) ? std::numeric_limits<double>::infinity() : r;
}

/// The active rows and fixed columns. Multiplier signs: +1 (>= 0, at a
/// lower bound), -1 (<= 0, at an upper bound), 0 / 2 (either: an equality
/// row or a very narrow range; a column with lo == up or both bounds near).
struct ActiveSet {
  std::vector<int> rows;                ///< Active rows (model indices).
  std::vector<double> target;           ///< t_i for each active row.
  std::vector<int> row_sign;            ///< Required multiplier sign per active row.
  std::vector<std::int8_t> fixed_sign;  ///< Per column: 0 free, else +1/-1/2.
  std::vector<double> fixed_value;      ///< Per column: the bound it is fixed at.
};

using Entry = SparseEntry;

/// One Newton run's best iterate.
struct Candidate {
  EvaluatedPoint p;
  std::vector<double> y;  ///< Length m, nonzero only on active rows.
  double residual = std::numeric_limits<double>::infinity();
};

/// What stopped a Newton step: free columns it would have taken past a
/// bound (-1 lower, +1 upper) and inactive rows it would have violated
/// beyond their allowance (-1 lower, +1 upper side).
struct Blocking {
  std::vector<std::pair<int, int>> cols;
  std::vector<std::pair<int, int>> rows;
  // Rows a Newton step that stopped converging left far over their
  // allowance (Polisher::set_report_unsettled); their columns are frozen.
  std::vector<int> far_rows;
  // Free columns with a nonzero gradient that no active row reaches (no
  // nonzero Jacobian entry): no multiplier can balance them, so Newton's
  // method leaves their stationarity residual where it is; failing those,
  // the columns that hold up a residual which stopped falling
  // (Polisher::ResidualColumns). Frozen too.
  std::vector<int> stranded_cols;
  void clear() {
    cols.clear();
    rows.clear();
    far_rows.clear();
    stranded_cols.clear();
  }
  [[nodiscard]] bool empty() const { return cols.empty() && rows.empty(); }
};

class Polisher {
 public:
  Polisher(const NlpModel& model, const PolishOptions& options)
      : model_(model), options_(options), n_(model.n()), m_(model.m()), columns_(model) {}

  /// Runs Newton from x0 with the given active set and start multipliers.
  /// `best` receives the iterate with the smallest Newton residual among
  /// those (after at least one step) that keep every row within its
  /// allowance (see Allowance) and do not raise f; returns false if there
  /// is none. `over` receives the rows outside their allowance at the last
  /// iterate (active rows the linearisation could not satisfy together).
  bool Run(const EvaluatedPoint& x0, const ActiveSet& as, const std::vector<double>& y0,
           Candidate& best, std::vector<int>& over, Blocking& blocking) {
    over.clear();
    blocking.clear();
    Setup(as);
    if (num_colors_ > options_.max_colors) return false;
    frozen_ = std::any_of(as.fixed_sign.begin(), as.fixed_sign.end(), [](int s) { return s == 2; });
    Allowance(x0);

    EvaluatedPoint p;
    p.x = x0.x;
    bool moved = false;
    for (int j = 0; j < n_; ++j)
      if (as.fixed_sign[j] != 0 && p.x[j] != as.fixed_value[j]) {
        p.x[j] = as.fixed_value[j];
        moved = true;
      }
    if (moved) {
      if (!model_.EvaluateValues(p) || !InactiveWithin(p) || !model_.EvaluateDerivatives(p))
        return false;
    } else {
      p = x0;
    }
    std::vector<double> y(m_, 0.0);
    for (int i : as.rows) y[i] = y0[i];

    // From an infeasible x0 (restore_violated_rows) feasibility may cost
    // objective: the caller's limit (its best feasible f) applies, as in
    // PolishImpl's final check. With x0.f here a 1e5-segment iterate 2.8e-3
    // infeasible was polished onto the optimum, to 3e-14, and thrown away.
    const double f_limit = std::isfinite(options_.objective_limit)
                               ? options_.objective_limit
                               : x0.f + 1e-12 * (1.0 + std::abs(x0.f));
    double previous = std::numeric_limits<double>::infinity();
    double last_floor = 0.0;  // of the last iterate p
    bool have = false;
    const bool debug = std::getenv("SLP_DEBUG_POLISH") != nullptr;
    if (debug)
      std::fprintf(stderr, "polish: %zu free columns, %zu active rows, %d colours\n",
                   free_.size(), as.rows.size(), num_colors_);
    for (int step = 0;; ++step) {
      const double res = NewtonResidual(p, y, as);
      // An active row cannot be put closer to its target than rounding in
      // its value allows, which on a long path is more than the allowance's
      // 1e-12: at 1e5 segments Newton's method stalled at a residual of
      // 2.3e-12 with two active rows 2.2e-12 off their bound 0, the polish
      // failed at the optimum for 20 iterations and SLP stalled. Once the
      // residual is below 1e-10 an active row may be off by the residual
      // (which bounds its scaled violation) beyond its allowance.
      const double floor = res <= kConvergedResidual ? res : 0.0;
      const bool within = AllWithin(p, as, floor);
      last_floor = floor;
      if (debug) {
        std::fprintf(stderr, "polish: step %d residual %.3e f %.17g max violation %.3e%s\n",
                     step, res, p.f, model_.MaxViolation(p), within ? "" : " (over allowance)");
        if (!within) {  // how many rows, and the one furthest over
          int count = 0, worst = -1;
          double excess = 0.0;
          for (int i = 0; i < m_; ++i) {
            const double e = model_.RowViolation(i, p.g[i]) - Allowed(i, as, floor);
            if (!(e <= 0.0)) {
              ++count;
              if (worst < 0 || e > excess) worst = i, excess = e;
            }
          }
          if (worst >= 0)
            std::fprintf(stderr, "polish:   %d rows over, worst row %d (%s) by %.3e, allowance %.3e\n",
                         count, worst, apos_[worst] >= 0 ? "active" : "inactive", excess,
                         Allowed(worst, as, floor));
        }
      }
      if (debug) DescribeResidual(p, y, as);
      if (!std::isfinite(res)) break;
      if (step > 0 && within && p.f <= f_limit && res < best.residual) {
        best.p = p;
        best.y = y;
        best.residual = res;
        have = true;
      }
      if (step > 0 && res <= options_.target) break;
      if (step >= options_.max_newton_steps) break;
      if (step > 1 && res > 0.5 * previous) {  // no longer converging
        if (!have && res > previous) FarRows(p, as, floor, blocking.far_rows);
        if (res > options_.target) {
          StrandedColumns(p, blocking.stranded_cols);
          if (blocking.stranded_cols.empty()) ResidualColumns(p, y, res, blocking.stranded_cols);
        }
        break;
      }
      // With frozen columns the run is a gamble on the corners left free; a
      // first step that raises the residual lost it on every long path
      // looked at (the 1e5-segment seed-1 file: 5 such runs, each went on to
      // a residual of 2e2 at the next step), so it ends there, reporting
      // the columns that hold the residual up (ResidualColumns).
      if (step == 1 && res > previous && !have) FarRows(p, as, floor, blocking.far_rows);
      if (step == 1 && frozen_ && res > previous) {
        ResidualColumns(p, y, res, blocking.stranded_cols);
        break;
      }
      previous = res;

      std::vector<double> d, y_new;
      if (!NewtonStep(p, y, as, d, y_new)) break;
      EvaluatedPoint trial;
      trial.x = p.x;
      bool ok = true;
      for (std::size_t f = 0; f < free_.size(); ++f) {
        const int j = free_[f];
        const double v = p.x[j] + d[f];
        if (!std::isfinite(v)) return have;
        if (v < model_.x_lower()[j]) blocking.cols.push_back({j, -1});
        if (v > model_.x_upper()[j]) blocking.cols.push_back({j, +1});
        trial.x[j] = v;
      }
      ok = blocking.cols.empty();
      if (!ok || !model_.EvaluateValues(trial)) break;
      if (!InactiveWithin(trial)) {
        for (int i = 0; i < m_; ++i)
          if (apos_[i] < 0 && !(model_.RowViolation(i, trial.g[i]) <= allow_[i]))
            blocking.rows.push_back({i, trial.g[i] < model_.g_lower()[i] ? -1 : +1});
        break;
      }
      if (!model_.EvaluateDerivatives(trial)) break;
      for (std::size_t a = 0; a < as.rows.size(); ++a) y[as.rows[a]] = y_new[a];
      p = std::move(trial);
    }
    for (int i = 0; i < m_; ++i)
      if (model_.RowViolation(i, p.g[i]) > Allowed(i, as, last_floor)) over.push_back(i);
    return have;
  }

  /// Whether Run reports unsettled corners (Blocking::far_rows and
  /// stranded_cols): only a caller that freezes them wants them.
  void set_report_unsettled(bool report) { report_unsettled_ = report; }

 private:
  // A Newton step from a point where a few corners have the wrong active
  // set (still settling) is huge at those corners and right elsewhere: on
  // the 1e5-segment seed-1 file five polishes failed so, each time with 4-7
  // rows over by more than 0.1 and the rest by less than 1e-4, the same row
  // the worst each time, and SLP crept 60 iterations until that corner
  // settled. The rows over by more than 1e-3 of the worst (and more than
  // 1e-6) are reported if they are few (at most 1 % of the active rows);
  // the caller freezes their columns and polishes the rest.
  void FarRows(const EvaluatedPoint& p, const ActiveSet& as, double floor,
               std::vector<int>& far) const {
    far.clear();
    if (!report_unsettled_) return;
    double worst = 0.0;
    for (int i = 0; i < m_; ++i)
      worst = std::max(worst, model_.RowViolation(i, p.g[i]) - Allowed(i, as, floor));
    if (!(worst > 0.0) || !std::isfinite(worst)) return;
    const double cut = std::max(1e-3 * worst, 1e-6);
    for (int i = 0; i < m_; ++i)
      if (model_.RowViolation(i, p.g[i]) - Allowed(i, as, floor) > cut) far.push_back(i);
    if (far.size() > std::max<std::size_t>(1, as.rows.size() / 100)) far.clear();
  }

  // On the 1e5 seed-3 path, after the far rows' corners were frozen, the
  // residual stayed at exactly 1 for two steps: a segment time whose only
  // active row had a zero entry in it (the corner still on its way, no
  // row of its solution active yet). Reported if few, as far rows are.
  void StrandedColumns(const EvaluatedPoint& p, std::vector<int>& stranded) const {
    stranded.clear();
    if (!report_unsettled_) return;
    const SparsityPattern& pat = model_.pattern();
    for (int j : free_) {
      if (p.gradient[j] == 0.0) continue;
      bool reached = false;
      for (int e = columns_.start[j]; e < columns_.start[j + 1] && !reached; ++e)
        reached = apos_[pat.rows[columns_.entries[e]]] >= 0 && p.jacobian[columns_.entries[e]] != 0.0;
      if (!reached) stranded.push_back(j);
    }
    if (stranded.size() > std::max<std::size_t>(1, free_.size() / 100)) stranded.clear();
  }

  // A column its active rows do reach can still hold the residual up: on
  // the 1e5-segment seed-6 path four polishes failed with the stationarity
  // residual at exactly 2 in one blend time (no gradient, one active row,
  // whose multiplier the rows' other columns set), while the rows
  // converged; SLP crept 34 iterations until that corner settled. The free
  // columns whose scaled stationarity error is at least half of `res`, the
  // residual that stopped falling, are reported if few (0.1 % of the free
  // columns): the caller freezes them as it does stranded ones.
  void ResidualColumns(const EvaluatedPoint& p, const std::vector<double>& y, double res,
                       std::vector<int>& held) const {
    held.clear();
    if (!report_unsettled_) return;
    std::vector<double> r;
    const double scale = StationarityErrors(p, y, r);
    for (int j : free_)
      if (std::abs(r[j]) / scale >= 0.5 * res) held.push_back(j);
    if (held.size() > std::max<std::size_t>(1, free_.size() / 1000)) held.clear();
  }

  /// r = grad f - J_A^T y (every column; the free ones matter). Returns
  /// the residual's scale max(1, ||grad f||_inf).
  double StationarityErrors(const EvaluatedPoint& p, const std::vector<double>& y,
                            std::vector<double>& r) const {
    const SparsityPattern& pat = model_.pattern();
    r.assign(p.gradient.begin(), p.gradient.end());
    double gnorm = 0.0;
    for (double v : p.gradient) gnorm = std::max(gnorm, std::abs(v));
    for (std::size_t k = 0; k < pat.size(); ++k) {
      const int i = pat.rows[k];
      if (apos_[i] >= 0 && y[i] != 0.0) r[pat.cols[k]] -= p.jacobian[k] * y[i];
    }
    return std::max(1.0, gnorm);
  }

  void Setup(const ActiveSet& as) {
    const SparsityPattern& pat = model_.pattern();
    fpos_.assign(n_, -1);
    free_.clear();
    for (int j = 0; j < n_; ++j)
      if (as.fixed_sign[j] == 0) {
        fpos_[j] = static_cast<int>(free_.size());
        free_.push_back(j);
      }
    apos_.assign(m_, -1);
    for (std::size_t a = 0; a < as.rows.size(); ++a) apos_[as.rows[a]] = static_cast<int>(a);
    nonlinear_active_.assign(m_, 0);
    for (int i : as.rows)
      if (!model_.row_is_linear(i)) nonlinear_active_[i] = 1;

    // Greedy colouring of the free columns: two columns conflict when an
    // active nonlinear row contains both; a nonlinear objective (structure
    // unknown, taken dense) makes every pair conflict.
    color_.assign(n_, -1);
    num_colors_ = 0;
    if (!model_.objective_is_linear()) {
      for (std::size_t f = 0; f < free_.size(); ++f) color_[free_[f]] = static_cast<int>(f);
      num_colors_ = static_cast<int>(free_.size());
      return;
    }
    const std::vector<int>& rstart = model_.row_entry_start();
    const std::vector<int>& rentries = model_.row_entries();
    std::vector<int> stamp;  // stamp[c] == j: colour c is used by a neighbour of j
    bool any_nonlinear = false;
    for (int j : free_) {
      bool has_rows = false;
      for (int e = columns_.start[j]; e < columns_.start[j + 1]; ++e) {
        const int i = pat.rows[columns_.entries[e]];
        if (!nonlinear_active_[i]) continue;
        has_rows = true;
        for (int q = rstart[i]; q < rstart[i + 1]; ++q) {
          const int c = color_[pat.cols[rentries[q]]];
          if (c >= 0) stamp[c] = j;
        }
      }
      if (!has_rows) continue;  // no curvature: never perturbed
      any_nonlinear = true;
      int c = 0;
      while (c < static_cast<int>(stamp.size()) && stamp[c] == j) ++c;
      if (c == static_cast<int>(stamp.size())) stamp.push_back(-1);
      color_[j] = c;
      num_colors_ = std::max(num_colors_, c + 1);
    }
    if (!any_nonlinear) num_colors_ = 0;
  }

  /// Per row, the violation a polished point may have: what x0 had plus
  /// rounding, 1e-12 (1 + |bound|). The polish never makes a row more
  /// infeasible than that, even within the feasibility tolerance.
  void Allowance(const EvaluatedPoint& x0) {
    allow_.assign(m_, 0.0);
    for (int i = 0; i < m_; ++i) {
      const double lo = model_.g_lower()[i], up = model_.g_upper()[i];
      double b = 0.0;
      if (std::isfinite(lo)) b = std::max(b, std::abs(lo));
      if (std::isfinite(up)) b = std::max(b, std::abs(up));
      allow_[i] = model_.RowViolation(i, x0.g[i]) + kRounding * (1.0 + b);
    }
  }

  [[nodiscard]] bool InactiveWithin(const EvaluatedPoint& p) const {
    for (int i = 0; i < m_; ++i)
      if (apos_[i] < 0 && !(model_.RowViolation(i, p.g[i]) <= allow_[i])) return false;
    return true;
  }

  /// Row i's allowance; an active row's also `floor` (1 + |its target|)
  /// more (see Run).
  [[nodiscard]] double Allowed(int i, const ActiveSet& as, double floor) const {
    const int a = apos_[i];
    return a >= 0 ? allow_[i] + floor * (1.0 + std::abs(as.target[a])) : allow_[i];
  }

  [[nodiscard]] bool AllWithin(const EvaluatedPoint& p, const ActiveSet& as, double floor) const {
    for (int i = 0; i < m_; ++i)
      if (!(model_.RowViolation(i, p.g[i]) <= Allowed(i, as, floor))) return false;
    return true;
  }

  /// max(||(grad f - J_A^T y)_F||_inf / max(1, ||grad f||_inf),
  ///     max_A |g_i - t_i| / (1 + |t_i|)).
  [[nodiscard]] double NewtonResidual(const EvaluatedPoint& p, const std::vector<double>& y,
                                      const ActiveSet& as) const {
    std::vector<double> r;
    const double scale = StationarityErrors(p, y, r);
    double stat = 0.0;
    for (int j : free_) stat = std::max(stat, std::abs(r[j]));
    stat /= scale;
    double feas = 0.0;
    for (std::size_t a = 0; a < as.rows.size(); ++a) {
      const double t = as.target[a];
      feas = std::max(feas, std::abs(p.g[as.rows[a]] - t) / (1.0 + std::abs(t)));
    }
    const double res = std::max(stat, feas);
    return std::isnan(res) ? std::numeric_limits<double>::infinity() : res;
  }

  /// SLP_DEBUG_POLISH: where NewtonResidual's maximum sits (the free
  /// column of the largest stationarity error, the active row of the
  /// largest scaled error), to stderr.
  void DescribeResidual(const EvaluatedPoint& p, const std::vector<double>& y,
                        const ActiveSet& as) const {
    const SparsityPattern& pat = model_.pattern();
    std::vector<double> r;
    const double scale = StationarityErrors(p, y, r);
    int col = -1, row = -1;
    double stat = 0.0, feas = 0.0;
    for (int j : free_)
      if (std::abs(r[j]) > stat) stat = std::abs(r[j]), col = j;
    for (std::size_t a = 0; a < as.rows.size(); ++a) {
      const double t = as.target[a];
      const double e = std::abs(p.g[as.rows[a]] - t) / (1.0 + std::abs(t));
      if (e > feas) feas = e, row = as.rows[a];
    }
    int active_entries = 0, nonzero = 0;
    if (col >= 0)
      for (int e = columns_.start[col]; e < columns_.start[col + 1]; ++e) {
        const int k = columns_.entries[e];
        if (apos_[pat.rows[k]] < 0) continue;
        ++active_entries;
        if (p.jacobian[k] != 0.0) ++nonzero;
      }
    std::fprintf(stderr,
                 "polish:   stationarity %.3e at column %d (gradient %.3g, %d active rows, %d "
                 "nonzero entries), feasibility %.3e at row %d\n",
                 stat / scale, col, col >= 0 ? p.gradient[col] : 0.0, active_entries,
                 nonzero, feas, row);
  }

  /// Appends the entries of (H_FF + H_FF^T)/2 at (p, y) to h (unsummed).
  bool Hessian(const EvaluatedPoint& p, const std::vector<double>& y, std::vector<Entry>& h) {
    if (num_colors_ == 0) return true;
    const SparsityPattern& pat = model_.pattern();
    const std::vector<int>& rstart = model_.row_entry_start();
    const std::vector<int>& rentries = model_.row_entries();
    const bool dense_objective = !model_.objective_is_linear();
    std::vector<std::vector<int>> groups(num_colors_);
    for (int j : free_)
      if (color_[j] >= 0) groups[color_[j]].push_back(j);
    std::vector<double> step(n_, 0.0);
    constexpr double kRootEps = 1.4901161193847656e-08;  // sqrt(2^-52)
    EvaluatedPoint q;
    auto add = [&](int c, int j, double v) {
      if (v == 0.0 || !std::isfinite(v) || fpos_[c] < 0) return;
      const long long a = fpos_[c], b = fpos_[j];
      h.push_back({b, a, 0.5 * v});
      h.push_back({a, b, 0.5 * v});
    };
    for (const std::vector<int>& group : groups) {
      if (group.empty()) continue;
      q.x = p.x;
      for (int j : group) {
        double s = kRootEps * (1.0 + std::abs(p.x[j]));
        if (p.x[j] + s > model_.x_upper()[j]) s = -s;
        q.x[j] = p.x[j] + s;
        step[j] = q.x[j] - p.x[j];  // the step actually taken
        if (step[j] == 0.0) return false;
      }
      if (!model_.EvaluateDerivatives(q)) {
        // Try the other side once (a domain edge just past x).
        for (int j : group) {
          q.x[j] = p.x[j] - step[j];
          step[j] = q.x[j] - p.x[j];
        }
        if (!model_.EvaluateDerivatives(q)) return false;
      }
      for (int j : group) {
        const double inv = 1.0 / step[j];
        if (dense_objective) {
          for (int c : free_) add(c, j, (q.gradient[c] - p.gradient[c]) * inv);
        }
        for (int e = columns_.start[j]; e < columns_.start[j + 1]; ++e) {
          const int i = pat.rows[columns_.entries[e]];
          if (!nonlinear_active_[i] || y[i] == 0.0) continue;
          const double yi = y[i];
          for (int r = rstart[i]; r < rstart[i + 1]; ++r) {
            const int k = rentries[r];
            add(pat.cols[k], j, -yi * (q.jacobian[k] - p.jacobian[k]) * inv);
          }
        }
      }
    }
    return true;
  }

  /// An upper bound on the entries NewtonStep writes: the Hessian's (its
  /// curvature from the active nonlinear rows; the objective's, dense when
  /// it is nonlinear, is left to grow) and twice the active rows' free
  /// Jacobian entries. Only free columns count, so a long row with few
  /// free columns does not inflate it.
  std::size_t EntryBound(const std::vector<double>& y, const ActiveSet& as) const {
    const SparsityPattern& pat = model_.pattern();
    const std::vector<int>& rstart = model_.row_entry_start();
    const std::vector<int>& rentries = model_.row_entries();
    std::vector<std::size_t> free_in_row(static_cast<std::size_t>(m_), 0);
    std::size_t bound = 0;
    for (const int i : as.rows) {
      for (int q = rstart[i]; q < rstart[i + 1]; ++q)
        if (fpos_[pat.cols[rentries[q]]] >= 0) ++free_in_row[i];
      bound += 2 * free_in_row[i];
    }
    if (num_colors_ == 0) return bound;
    for (int j : free_) {
      if (color_[j] < 0) continue;
      for (int e = columns_.start[j]; e < columns_.start[j + 1]; ++e) {
        const int i = pat.rows[columns_.entries[e]];
        if (nonlinear_active_[i] && y[i] != 0.0) bound += 2 * free_in_row[i];
      }
    }
    return bound;
  }

  /// Solves the KKT system at (p, y); d has |F| entries, y_new |A|.
  bool NewtonStep(const EvaluatedPoint& p, const std::vector<double>& y, const ActiveSet& as,
                  std::vector<double>& d, std::vector<double>& y_new) {
    const SparsityPattern& pat = model_.pattern();
    const std::vector<int>& rstart = model_.row_entry_start();
    const std::vector<int>& rentries = model_.row_entries();
    const long long nf = static_cast<long long>(free_.size());
    const long long na = static_cast<long long>(as.rows.size());
    const long long dim = nf + na;
    if (dim == 0) return false;

    // Reserved at the size the loops below can reach: grown by push_back,
    // the ~3e6 entries of a 1e5-segment path's system were copied and their
    // pages touched afresh at every doubling (memcpy 2.4 % of such a solve).
    std::vector<Entry> ent;
    ent.reserve(EntryBound(y, as));
    if (!Hessian(p, y, ent)) return false;
    for (long long a = 0; a < na; ++a) {
      const int i = as.rows[a];
      for (int q = rstart[i]; q < rstart[i + 1]; ++q) {
        const int k = rentries[q];
        const int f = fpos_[pat.cols[k]];
        const double v = p.jacobian[k];
        if (f < 0 || v == 0.0) continue;
        ent.push_back({nf + a, f, -v});  // -J_AF^T
        ent.push_back({f, nf + a, v});   //  J_AF
      }
    }
    std::vector<double> rhs(dim, 0.0);
    for (long long f = 0; f < nf; ++f) rhs[f] = -p.gradient[free_[f]];
    for (long long a = 0; a < na; ++a) rhs[nf + a] = -(p.g[as.rows[a]] - as.target[a]);
    std::vector<double> u;
    const bool ok = SolveSquareQr(dim, std::move(ent), rhs, u);
    if (!ok) return false;
    d.assign(u.begin(), u.begin() + nf);
    y_new.assign(u.begin() + nf, u.end());
    return true;
  }

  const NlpModel& model_;
  const PolishOptions& options_;
  int n_, m_;
  ColumnEntries columns_;  // column -> Jacobian entries: the rows touching a perturbed column
  std::vector<int> fpos_, free_, apos_, color_;
  std::vector<char> nonlinear_active_;
  std::vector<double> allow_;
  int num_colors_ = 0;
  bool frozen_ = false;  // the active set holds frozen columns (fixed_sign 2)
  bool report_unsettled_ = false;
};

/// The active set at x0 (see the file comment).
ActiveSet FindActiveSet(const NlpModel& model, const EvaluatedPoint& x0, double tol,
                        bool restore_violated, const std::vector<int>& lp_active) {
  const int n = model.n(), m = model.m();
  const std::vector<double>& xl = model.x_lower();
  const std::vector<double>& xu = model.x_upper();
  const std::vector<double>& gl = model.g_lower();
  const std::vector<double>& gu = model.g_upper();
  ActiveSet as;
  std::vector<char> lp_says_active(static_cast<std::size_t>(m), 0);
  for (int i : lp_active)
    if (i >= 0 && i < m) lp_says_active[static_cast<std::size_t>(i)] = 1;
  for (int i = 0; i < m; ++i) {
    const double v = x0.g[i];
    bool lo = Near(v, gl[i], tol), up = Near(v, gu[i], tol);
    // Pulling violated rows onto their bounds (restore_violated): also
    // those violated by more than tol, up to kRestoreBelow (the gap of a
    // corner still settling), or one is kept at its violation (its
    // allowance) and the polished point is infeasible (seen: 6e-6 on a
    // 1e5-segment path). Not further: from an iterate 1e-2 infeasible a
    // 12-segment path was polished onto a KKT point 4.9e-4 above SLP's.
    if (restore_violated && !lo && !up) {
      if (v < gl[i] && Near(v, gl[i], kRestoreBelow)) lo = true;
      else if (v > gu[i] && Near(v, gu[i], kRestoreBelow)) up = true;
    }
    if (!lo && !up && lp_says_active[static_cast<std::size_t>(i)]) {
      const double to_lo = std::isfinite(gl[i]) ? std::abs(v - gl[i]) : kInfinity;
      const double to_up = std::isfinite(gu[i]) ? std::abs(v - gu[i]) : kInfinity;
      if (to_lo <= to_up && std::isfinite(to_lo)) lo = true;
      else if (std::isfinite(to_up)) up = true;
    }
    if (!lo && !up) continue;
    int sign;
    double bound;
    if (gl[i] == gu[i] || (lo && up)) {  // equality row or a very narrow range
      sign = 0;
      bound = std::abs(v - gl[i]) <= std::abs(v - gu[i]) ? gl[i] : gu[i];
    } else if (lo) {
      sign = 1;
      bound = gl[i];
    } else {
      sign = -1;
      bound = gu[i];
    }
    // Hold a row violated at x0 (within tolerance) at its current value.
    const bool violated = v < gl[i] || v > gu[i];
    as.rows.push_back(i);
    as.target.push_back(violated && !restore_violated ? v : bound);
    as.row_sign.push_back(sign);
  }
  as.fixed_sign.assign(n, 0);
  as.fixed_value.assign(n, 0.0);
  for (int j = 0; j < n; ++j) {
    const double v = x0.x[j];
    const bool lo = Near(v, xl[j], tol), up = Near(v, xu[j], tol);
    if (xl[j] == xu[j]) {
      as.fixed_sign[j] = 2;
      as.fixed_value[j] = xl[j];
    } else if (lo && up) {
      as.fixed_sign[j] = 2;
      as.fixed_value[j] = std::abs(v - xl[j]) <= std::abs(v - xu[j]) ? xl[j] : xu[j];
    } else if (lo) {
      as.fixed_sign[j] = 1;
      as.fixed_value[j] = xl[j];
    } else if (up) {
      as.fixed_sign[j] = -1;
      as.fixed_value[j] = xu[j];
    }
  }
  return as;
}

/// z on the fixed columns: the reduced gradient there.
std::vector<double> BoundMultipliers(const NlpModel& model, const EvaluatedPoint& p,
                                     const std::vector<double>& y, const ActiveSet& as) {
  const SparsityPattern& pat = model.pattern();
  std::vector<double> r(p.gradient.begin(), p.gradient.end());
  for (std::size_t k = 0; k < pat.size(); ++k)
    if (y[pat.rows[k]] != 0.0) r[pat.cols[k]] -= p.jacobian[k] * y[pat.rows[k]];
  for (int j = 0; j < model.n(); ++j)
    if (as.fixed_sign[j] == 0) r[j] = 0.0;
  return r;
}

/// Rows and columns of `as` whose multiplier has the wrong sign by more
/// than `zero`; wrong-signed multipliers up to `zero` are set to 0.
void WrongSigns(std::vector<double>& y, std::vector<double>& z, double zero,
                const ActiveSet& as, std::vector<int>& rows, std::vector<int>& cols) {
  rows.clear();
  cols.clear();
  for (std::size_t a = 0; a < as.rows.size(); ++a) {
    const int i = as.rows[a];
    const int s = as.row_sign[a];
    if (s != 0 && y[i] * s < 0.0) {
      if (std::abs(y[i]) > zero) rows.push_back(i);
      else y[i] = 0.0;
    }
  }
  for (std::size_t j = 0; j < z.size(); ++j) {
    const int s = as.fixed_sign[j];
    if ((s == 1 || s == -1) && z[j] * s < 0.0) {
      if (std::abs(z[j]) > zero) cols.push_back(static_cast<int>(j));
      else z[j] = 0.0;
    }
  }
}

/// Removes rows from A and frees columns (fixed columns with lo == up stay).
/// Returns true if anything changed.
bool Release(ActiveSet& as, const std::vector<int>& rows, const std::vector<int>& cols) {
  bool changed = false;
  std::vector<char> drop_row;
  for (int i : rows) {
    if (drop_row.size() <= static_cast<std::size_t>(i)) drop_row.resize(i + 1, 0);
    drop_row[i] = 1;
  }
  ActiveSet kept = as;
  kept.rows.clear();
  kept.target.clear();
  kept.row_sign.clear();
  for (std::size_t a = 0; a < as.rows.size(); ++a) {
    const int i = as.rows[a];
    if (static_cast<std::size_t>(i) < drop_row.size() && drop_row[i]) {
      changed = true;
      continue;
    }
    kept.rows.push_back(i);
    kept.target.push_back(as.target[a]);
    kept.row_sign.push_back(as.row_sign[a]);
  }
  for (int j : cols)
    if (kept.fixed_sign[j] == 1 || kept.fixed_sign[j] == -1) {
      kept.fixed_sign[j] = 0;
      changed = true;
    }
  as = std::move(kept);
  return changed;
}

/// Freezes the columns that block a Newton step (PolishOptions::
/// freeze_blockers) at their values in x: the blocking columns, and every
/// column of a blocking row. Active rows through a frozen column are held at
/// their values in x with a multiplier of either sign: the corner they
/// belong to is left as SLP had it. Returns the number of columns frozen.
int FreezeBlockers(const NlpModel& model, const EvaluatedPoint& x, const Blocking& blocking,
                   ActiveSet& as, std::vector<char>& frozen) {
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& rstart = model.row_entry_start();
  const std::vector<int>& rentries = model.row_entries();
  int count = 0;
  const auto freeze = [&](int j) {
    if (frozen[static_cast<std::size_t>(j)] || as.fixed_sign[j] != 0) return;
    frozen[static_cast<std::size_t>(j)] = 1;
    as.fixed_sign[j] = 2;
    as.fixed_value[j] = x.x[j];
    ++count;
  };
  for (const auto& [j, side] : blocking.cols) freeze(j);
  for (const auto& [i, side] : blocking.rows)
    for (int r = rstart[i]; r < rstart[i + 1]; ++r) freeze(pat.cols[rentries[r]]);
  for (int i : blocking.far_rows)
    for (int r = rstart[i]; r < rstart[i + 1]; ++r) freeze(pat.cols[rentries[r]]);
  for (int j : blocking.stranded_cols) freeze(j);
  for (std::size_t a = 0; a < as.rows.size(); ++a) {
    const int i = as.rows[a];
    for (int r = rstart[i]; r < rstart[i + 1]; ++r)
      if (frozen[static_cast<std::size_t>(pat.cols[rentries[r]])]) {
        as.target[a] = x.g[i];
        as.row_sign[a] = 0;
        break;
      }
  }
  return count;
}

bool PolishImpl(const NlpModel& model, EvaluatedPoint& x, const KktEstimate& current,
                const PolishOptions& options, KktEstimate* polished,
                std::vector<int>* frozen_columns) {
  const int n = model.n(), m = model.m();
  if (!x.has_values || !x.has_derivatives || static_cast<int>(x.x.size()) != n ||
      static_cast<int>(x.g.size()) != m || static_cast<int>(x.gradient.size()) != n ||
      x.jacobian.size() != model.pattern().size() ||
      (!options.restore_violated_rows && !model.IsFeasible(x)))
    return false;
  const double tol = options.active_tolerance >= 0.0 ? options.active_tolerance : 0.0;
  const double current_res = Residual(current);
  if (current_res == 0.0) return false;  // nothing to improve

  std::vector<double> y0;
  if (static_cast<int>(current.y.size()) == m) y0 = current.y;
  else y0 = ComputeKkt(model, x, {}, {}, tol).y;
  for (double& v : y0)
    if (!std::isfinite(v)) v = 0.0;

  ActiveSet as = FindActiveSet(model, x, tol, options.restore_violated_rows, options.lp_active_rows);
  const double f_limit = std::isfinite(options.objective_limit)
                             ? options.objective_limit
                             : x.f + 1e-12 * (1.0 + std::abs(x.f));
  Polisher polisher(model, options);
  const int max_frozen = static_cast<int>(options.max_frozen_share * n);
  // Only where a column may be frozen (short problems: none).
  polisher.set_report_unsettled(options.freeze_blockers && frozen_columns != nullptr && max_frozen > 0);
  bool found = false;
  EvaluatedPoint best_point;
  KktEstimate best_kkt;
  double best_res = current_res;
  std::vector<int> over, wrong_rows, wrong_cols;
  Blocking blocking;
  // A Newton step that would cross a bound or violate an inactive row means
  // the active set misses those: add them and run again (a few times; on a
  // long path a handful of corners are still settling while the rest sit
  // at their optimum).
  int augmentations = 0;
  constexpr int kMaxAugmentations = 4;
  // Partial results (freeze_blockers): the columns frozen so far and the
  // best acceptable point with them frozen.
  const bool may_freeze = options.freeze_blockers && frozen_columns != nullptr;
  std::vector<char> frozen(static_cast<std::size_t>(n), 0);
  int num_frozen = 0, freezes = 0;
  constexpr int kMaxFreezes = 8;
  bool partial = false;
  std::vector<char> unsettled;  // of the partial point: frozen, or wrong-signed
  EvaluatedPoint partial_point;
  KktEstimate partial_kkt;
  constexpr double kPartialResidual = 1e-10;
  const bool debug = std::getenv("SLP_DEBUG_POLISH") != nullptr;
  int sign_releases = 0;  // further retries after attempt 1 (see there)
  constexpr int kMaxSignReleases = 3;
  for (int attempt = 0; attempt < 2; ++attempt) {
    Candidate cand;
    const bool have = polisher.Run(x, as, y0, cand, over, blocking);
    // Blocking columns are frozen at once: fixing one at its bound moved
    // the start off its rows on every long path looked at (a corner still
    // on its way, not one that ends at the bound), and trying the bound
    // first took 3e4 segments from 19 to 24 iterations. Blocking rows join
    // the active set first, as without freezing.
    // Far rows and stranded columns (Run) are frozen like blocking columns,
    // stranded ones also after a run that found a point but did not
    // converge (its residual held up by them).
    const bool far = !blocking.far_rows.empty() || !blocking.stranded_cols.empty();
    const bool rows_only = blocking.cols.empty() && !far;
    const bool stuck = !have || (!blocking.stranded_cols.empty() && cand.residual > kPartialResidual);
    if (stuck && (!blocking.empty() || far) && may_freeze &&
        freezes < kMaxFreezes &&
        !(rows_only && augmentations < kMaxAugmentations)) {
      ++freezes;
      num_frozen += FreezeBlockers(model, x, blocking, as, frozen);
      if (debug)
        std::fprintf(stderr, "polish: %d columns frozen (%zu blocking columns, %zu rows, %zu far rows, %zu stranded columns)\n",
                     num_frozen, blocking.cols.size(), blocking.rows.size(), blocking.far_rows.size(),
                     blocking.stranded_cols.size());
      if (num_frozen > max_frozen) break;
      --attempt;
      continue;
    }
    if (!have && !blocking.empty() && augmentations < kMaxAugmentations) {
      ++augmentations;
      for (const auto& [j, side] : blocking.cols) {
        as.fixed_sign[j] = side < 0 ? 1 : -1;
        as.fixed_value[j] = side < 0 ? model.x_lower()[j] : model.x_upper()[j];
      }
      for (const auto& [i, side] : blocking.rows) {
        as.rows.push_back(i);
        as.target.push_back(side < 0 ? model.g_lower()[i] : model.g_upper()[i]);
        as.row_sign.push_back(side < 0 ? 1 : -1);
        y0[i] = 0.0;
      }
      --attempt;  // an augmented run does not use up the release retry
      continue;
    }
    wrong_rows.clear();
    wrong_cols.clear();
    if (have) {
      double gnorm = 0.0;
      for (double v : cand.p.gradient) gnorm = std::max(gnorm, std::abs(v));
      const double zero = kZeroMultiplier * std::max(1.0, gnorm);
      std::vector<double> z = BoundMultipliers(model, cand.p, cand.y, as);
      WrongSigns(cand.y, z, zero, as, wrong_rows, wrong_cols);
      if (num_frozen > 0) {
        // Run's best keeps every row within its violation at x and f within
        // the limit; what is asked of a partial point besides is that
        // Newton's method converged on the rest. Wrong-signed multipliers
        // mark more corners whose active set is not yet the solution's:
        // they join the unsettled columns.
        if (cand.residual <= kPartialResidual && cand.p.f <= f_limit &&
            (!partial || cand.p.f < partial_point.f)) {
          partial_kkt = ComputeKkt(model, cand.p, cand.y, z, tol);
          partial_point = cand.p;
          unsettled = frozen;
          const std::vector<int>& rs = model.row_entry_start();
          const std::vector<int>& re = model.row_entries();
          for (int i : wrong_rows)
            for (int r = rs[i]; r < rs[i + 1]; ++r)
              unsettled[static_cast<std::size_t>(model.pattern().cols[re[r]])] = 1;
          for (int j : wrong_cols) unsettled[static_cast<std::size_t>(j)] = 1;
          partial = true;
        }
      } else if (wrong_rows.empty() && wrong_cols.empty() && model.IsFeasible(cand.p) &&
          cand.p.f <= f_limit) {
        KktEstimate k = ComputeKkt(model, cand.p, cand.y, z, tol);
        const double res = Residual(k);
        if (res < best_res && std::isfinite(k.residuals.feasibility)) {
          best_res = res;
          best_point = std::move(cand.p);
          best_kkt = std::move(k);
          found = true;
        }
      }
    }
    if (debug)
      std::fprintf(stderr, "polish: attempt %d: %s, residual %.3e, %zu rows and %zu columns of the wrong sign, %zu rows over\n",
                   attempt, found ? "certified" : have ? "not certified" : "no point", cand.residual,
                   wrong_rows.size(), wrong_cols.size(), over.size());
    if (found && best_res <= options.target) break;
    if (attempt == 1) {
      // A run that converged (to rounding, every row within its allowance)
      // and failed only on multipliers of the wrong sign has the rest of
      // its active set right: those rows and columns go too and Newton's
      // method runs again, as an active-set method drops constraints
      // whose multipliers have the wrong sign. Each such run costs one to
      // three factorizations; on the 1e5-segment seed-3 path a frozen
      // corners' point failed its certificate so (2, then 9 rows of the
      // wrong sign) and SLP took six more iterations, 4 s, to certify the
      // same point after a polish from the LP's multipliers.
      const bool only_signs = num_frozen == 0 && have && !found && over.empty() &&
                              cand.residual <= kConvergedResidual &&
                              (!wrong_rows.empty() || !wrong_cols.empty());
      if (!only_signs || sign_releases >= kMaxSignReleases) break;
      ++sign_releases;
      --attempt;
    }
    // A frozen run that neither converged nor was blocked diverged: the
    // attempt ends without the release retry below (on the 1e5-segment
    // seed-1 file that retry was blocked by >1000 columns, past the cap).
    // With the first-step rule in Run this took 0.6-3 s off each failed
    // attempt: 1e5 segments, seeds 1-5 (files) and the benchmark's seed 1,
    // never slower (70.3 -> 63.1 s in the benchmark). It also drops the
    // retry that could succeed: on the seed-3 file the old code's release
    // found partial points, 39 iterations in 115 s; now 51 in 89 s.
    if (num_frozen > 0 && !have && blocking.empty()) break;
    // Retry once without the wrong-signed rows/columns. If some row ended
    // outside its allowance, the active rows' equations were inconsistent
    // (dependent rows with different slacks): release the weakly active
    // rows, those not on their bound at x0, which are the likely inactive
    // ones; failing those, the rows that ended outside.
    if (!over.empty()) {
      // Prefer the rows that are both off their target at x0 and outside
      // their allowance at the end (the conflicting group's weakly active
      // members); on a long path releasing every row off its target at x0
      // drops thousands of truly active ones.
      std::vector<char> is_over(static_cast<std::size_t>(model.m()), 0);
      for (int i : over) is_over[static_cast<std::size_t>(i)] = 1;
      std::vector<int> slack_rows, both;
      for (std::size_t a = 0; a < as.rows.size(); ++a) {
        const int i = as.rows[a];
        const double t = as.target[a];
        if (std::abs(x.g[i] - t) > kRounding * (1.0 + std::abs(t))) {
          slack_rows.push_back(i);
          if (is_over[static_cast<std::size_t>(i)]) both.push_back(i);
        }
      }
      const std::vector<int>& chosen = !both.empty() ? both : !slack_rows.empty() ? slack_rows : over;
      wrong_rows.insert(wrong_rows.end(), chosen.begin(), chosen.end());
    }
    if (!Release(as, wrong_rows, wrong_cols)) break;
  }
  if (frozen_columns != nullptr) frozen_columns->clear();
  if (!found && partial) {
    for (int j = 0; j < n; ++j)
      if (unsettled[static_cast<std::size_t>(j)]) frozen_columns->push_back(j);
    if (debug)
      std::fprintf(stderr, "polish: partial result, %d columns frozen, %zu unsettled, f %.17g\n",
                   num_frozen, frozen_columns->size(), partial_point.f);
    x = std::move(partial_point);
    if (polished != nullptr) *polished = std::move(partial_kkt);
    return true;
  }
  if (!found) return false;
  x = std::move(best_point);
  if (polished != nullptr) *polished = std::move(best_kkt);
  return true;
}

}  // namespace

bool PolishKkt(const NlpModel& model, EvaluatedPoint& x, const KktEstimate& current,
               const PolishOptions& options, KktEstimate* polished,
               std::vector<int>* frozen_columns) {
  const NlpModel::KktTimer timer(model);
  try {
    EvaluatedPoint work = x;
    KktEstimate result;
    if (frozen_columns != nullptr) frozen_columns->clear();
    if (!PolishImpl(model, work, current, options, &result, frozen_columns)) return false;
    x = std::move(work);
    if (polished != nullptr) *polished = std::move(result);
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace slp::internal
