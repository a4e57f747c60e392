// feasible_point.cpp — the paper's two feasible-point schemes.
//
// MAP (Griffith & Stewart 1961): the LP of the linearisation lives inside
// per-variable, per-direction step bounds around the current feasible
// iterate; an infeasible LP solution shrinks bounds and the LP is solved
// again from the same iterate.
//
// DAPA (Luh & Lin 1981): no step bounds; an infeasible LP solution t is
// contracted toward the last feasible iterate, t <- lambda t + (1-lambda) x_k,
// until it is feasible.
//
// Both only ever move to points checked feasible (and not worse), so every
// iterate, and the returned point, is feasible.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine_internal.h"
#include "restoration.h"

namespace slp::internal {
namespace {

// Trial point acceptable: evaluates, feasible, objective not raised.
bool Acceptable(const SolveContext& ctx, EvaluatedPoint& trial, double f_current) {
  if (!ctx.model.EvaluateValues(trial)) return false;
  if (!ctx.model.IsFeasible(trial)) return false;
  const double slack = ctx.options.objective_increase_tolerance * (1.0 + std::abs(f_current));
  return trial.f <= f_current + slack;
}

// Shared bookkeeping after a trial point was accepted: reset, derivatives,
// stop test. Returns false (with outcome set) if the solve must end.
bool AcceptIterate(SolveContext& ctx, EvaluatedPoint& x, EvaluatedPoint& trial,
                   IterationRecord& rec, StopTest& stop, Outcome& outcome,
                   bool& stop_rule) {
  rec.step_norm = InfNormDiff(trial.x, x.x);
  rec.objective = rec.objective_after_reset = trial.f;
  // The accepted point itself (before any reset) is a feasible candidate:
  // the paper's reset raises ET, so the pre-reset point is often the best.
  ctx.OfferBest(trial);
  x = std::move(trial);
  TryReset(ctx, x, rec, /*max_objective=*/kInfinity);
  rec.max_violation = ctx.model.MaxViolation(x);
  ctx.OfferBest(x);
  if (!ctx.model.EvaluateDerivatives(x)) {
    outcome = {SolveStatus::kEvaluationFailure,
               "derivatives failed at an accepted iterate"};
    return false;
  }
  stop_rule = stop.Accept(rec.objective, rec.step_norm, InfNorm(x.x));
  return true;
}

class MapStepBounds {
 public:
  MapStepBounds(const MapOptions& o, int n) : options_(o) {
    if (!o.initial_bounds.upper.empty()) {
      bounds_ = o.initial_bounds;
    } else {
      bounds_.upper.assign(n, o.initial_step);
      bounds_.lower.assign(n, o.initial_step);
    }
    start_ = bounds_;
  }
  [[nodiscard]] const StepBounds& bounds() const { return bounds_; }
  [[nodiscard]] double Max() const {
    double s = 0.0;
    for (std::size_t j = 0; j < bounds_.upper.size(); ++j)
      s = std::max({s, bounds_.upper[j], bounds_.lower[j]});
    return s;
  }
  // Halves the bound of variable j in the direction it moved.
  int ShrinkMoved(int j, double moved) {
    if (moved > 0.0) return Shrink(bounds_.upper[j]);
    if (moved < 0.0) return Shrink(bounds_.lower[j]);
    return 0;
  }
  int ShrinkAll() {
    int count = 0;
    for (std::size_t j = 0; j < bounds_.upper.size(); ++j)
      count += Shrink(bounds_.upper[j]) + Shrink(bounds_.lower[j]);
    return count;
  }
  void Grow() {
    if (options_.growth_factor <= 1.0) return;
    for (std::size_t j = 0; j < bounds_.upper.size(); ++j) {
      bounds_.upper[j] = std::min(bounds_.upper[j] * options_.growth_factor,
                                  start_.upper[j] * options_.max_growth);
      bounds_.lower[j] = std::min(bounds_.lower[j] * options_.growth_factor,
                                  start_.lower[j] * options_.max_growth);
    }
  }

 private:
  int Shrink(double& b) {
    b *= options_.shrink_factor;
    return 1;
  }
  const MapOptions& options_;
  StepBounds bounds_, start_;
};

// Shrinks per policy after an infeasible trial; returns how many bounds.
int ShrinkAfterFailure(const SolveContext& ctx, const EvaluatedPoint& x,
                       const EvaluatedPoint& trial, MapStepBounds& sb) {
  const NlpModel& model = ctx.model;
  if (ctx.options.map.halving == HalvingPolicy::kAllVariables || !trial.has_values)
    return sb.ShrinkAll();
  std::vector<int> violated;
  model.ViolatedRows(trial, violated);
  std::vector<char> done(model.n(), 0);
  int count = 0;
  for (int i : violated) {
    for (int e = model.row_entry_start()[i]; e < model.row_entry_start()[i + 1]; ++e) {
      const int k = model.row_entries()[e];
      const int j = model.pattern().cols[k];
      // A structural entry whose derivative is 0 here does not "appear" in
      // the row at this point; the paper halves only variables that do.
      if (done[j] || x.jacobian[k] == 0.0) continue;
      done[j] = 1;
      count += sb.ShrinkMoved(j, trial.x[j] - x.x[j]);
    }
  }
  // Objective rise, or violated rows whose variables did not move: shrink
  // every bound so the next LP surely differs.
  if (count == 0) count = sb.ShrinkAll();
  return count;
}

bool TryRestoration(const SolveContext& ctx, EvaluatedPoint& trial, double f_current) {
  if (!ctx.options.restoration || !trial.has_values) return false;
  RestorationOptions ro;
  EvaluatedPoint restored = trial;
  if (!RestoreFeasibility(ctx.model, restored, ro)) return false;
  const double slack = ctx.options.objective_increase_tolerance * (1.0 + std::abs(f_current));
  if (restored.f > f_current + slack) return false;
  trial = std::move(restored);
  return true;
}

}  // namespace

Outcome RunMap(SolveContext& ctx, EvaluatedPoint& x) {
  const NlpModel& model = ctx.model;
  const SolverOptions& o = ctx.options;
  const int n = model.n();
  MapStepBounds sb(o.map, n);
  if (static_cast<int>(sb.bounds().upper.size()) != n)
    return {SolveStatus::kInvalidOptions,
            "map.initial_bounds has " + std::to_string(sb.bounds().upper.size()) +
                " entries, the problem has " + std::to_string(n) + " variables"};
  LinearizedLp lp(model, ctx.backend, /*elastic=*/false);
  if (!lp.Load(x) || !lp.SetObjective(x.gradient, 1.0, 0.0))
    return {SolveStatus::kLpFailure, "loading the LP failed: " + lp.last_error()};
  StopTest stop(o.termination, x.f);
  std::vector<double> lo(n), hi(n);
  Outcome outcome{SolveStatus::kIterationLimit, "iteration limit reached"};
  bool moved = false;  // x changed since the LP was last linearised
  double last_accepted = x.f;  // before reset: what the paper's tables show
  for (int k = 1;; ++k) {
    if (k > o.termination.max_iterations) break;
    if (ctx.TimeUp()) { outcome = {SolveStatus::kTimeLimit, "time limit reached"}; break; }
    if (moved) {
      if (!lp.Relinearize(x) ||
          (!model.objective_is_linear() && !lp.SetObjective(x.gradient, 1.0, 0.0))) {
        outcome = {SolveStatus::kLpFailure, "updating the LP failed: " + lp.last_error()};
        break;
      }
      moved = false;
    }
    for (int j = 0; j < n; ++j) {
      lo[j] = std::max(model.x_lower()[j], x.x[j] - sb.bounds().lower[j]);
      hi[j] = std::min(model.x_upper()[j], x.x[j] + sb.bounds().upper[j]);
    }
    IterationRecord rec;
    rec.iteration = ctx.next_iteration++;
    rec.objective = last_accepted;
    rec.objective_after_reset = x.f;
    const int lp_iter_before = lp.total_iterations();
    if (!lp.SetBox(lo, hi)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
    rec.lp_status = lp.Solve(ctx.LpOptions());
    rec.lp_solves = 1;
    rec.lp_iterations = lp.total_iterations() - lp_iter_before;
    if (rec.lp_status == LpStatus::kLimit && ctx.TimeUp()) {
      outcome = {SolveStatus::kTimeLimit, "time limit reached inside an LP"};
      (void)ctx.Record(rec, x);
      break;
    }
    if (rec.lp_status == LpStatus::kError || rec.lp_status == LpStatus::kLimit) {
      outcome = {SolveStatus::kLpFailure,
                 std::string("LP ") + ToString(rec.lp_status) + ": " + lp.last_error()};
      break;
    }
    bool stop_rule = false;
    EvaluatedPoint trial;
    bool ok = false;
    if (rec.lp_status == LpStatus::kOptimal) {
      trial.x = lp.Point();
      ok = Acceptable(ctx, trial, x.f) || TryRestoration(ctx, trial, x.f);
    }
    rec.feasible = ok;
    rec.accepted = ok;
    if (ok) {
      if (!AcceptIterate(ctx, x, trial, rec, stop, outcome, stop_rule)) {
        (void)ctx.Record(rec, x);
        break;
      }
      // A feasible step that does not lower f lies on a flat face of the
      // LP (a degenerate optimum): with the bounds kept, MAP wandered along
      // it at constant f (about 800 such steps at the tangent point of
      // testing::Hyperbola). It is taken, but the bounds shrink as after a
      // rejection.
      const double tiny = o.termination.objective_tolerance * (1.0 + std::abs(last_accepted));
      if (last_accepted - rec.objective <= tiny) {
        rec.bounds_shrunk = sb.ShrinkAll();
      } else {
        sb.Grow();
      }
      moved = true;
      last_accepted = rec.objective;
    } else {
      rec.bounds_shrunk = ShrinkAfterFailure(ctx, x, trial, sb);
      rec.max_violation = model.MaxViolation(x);
    }
    rec.max_step_bound = sb.Max();
    if (!ctx.Record(rec, x)) { outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"}; break; }
    if (stop_rule) { outcome = {SolveStatus::kConverged, "", true}; break; }
    if (sb.Max() < o.map.min_step) {
      outcome = {SolveStatus::kStepBoundsCollapsed,
                 "every step bound fell below map.min_step", true};
      break;
    }
  }
  ctx.CountLp(lp);
  return outcome;
}

Outcome RunDapa(SolveContext& ctx, EvaluatedPoint& x) {
  const NlpModel& model = ctx.model;
  const SolverOptions& o = ctx.options;
  const int n = model.n();
  const double lambda = o.dapa.contraction_factor;
  LinearizedLp lp(model, ctx.backend, /*elastic=*/false);
  if (!lp.Load(x) || !lp.SetObjective(x.gradient, 1.0, 0.0))
    return {SolveStatus::kLpFailure, "loading the LP failed: " + lp.last_error()};
  StopTest stop(o.termination, x.f);
  std::vector<double> lo(n), hi(n);
  Outcome outcome{SolveStatus::kIterationLimit, "iteration limit reached"};
  bool boxed = false;  // last LP used the fallback box
  for (int k = 1;; ++k) {
    if (k > o.termination.max_iterations) break;
    if (ctx.TimeUp()) { outcome = {SolveStatus::kTimeLimit, "time limit reached"}; break; }
    IterationRecord rec;
    rec.iteration = ctx.next_iteration++;
    const int lp_iter_before = lp.total_iterations();
    if (boxed) {
      if (!lp.SetBox(model.x_lower(), model.x_upper())) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
      boxed = false;
    }
    rec.lp_status = lp.Solve(ctx.LpOptions());
    rec.lp_solves = 1;
    if (rec.lp_status == LpStatus::kUnbounded) {
      // The step-bound-free LP is unbounded (a nonlinear objective or a
      // direction the linearisation does not limit): fall back to a box.
      for (int j = 0; j < n; ++j) {
        lo[j] = std::max(model.x_lower()[j], x.x[j] - o.dapa.fallback_box);
        hi[j] = std::min(model.x_upper()[j], x.x[j] + o.dapa.fallback_box);
      }
      boxed = true;
      rec.note = "LP unbounded: solved in the fallback box";
      if (!lp.SetBox(lo, hi)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
      rec.lp_status = lp.Solve(ctx.LpOptions());
      rec.lp_solves = 2;
    }
    rec.lp_iterations = lp.total_iterations() - lp_iter_before;
    if (rec.lp_status == LpStatus::kLimit && ctx.TimeUp()) {
      outcome = {SolveStatus::kTimeLimit, "time limit reached inside an LP"};
      (void)ctx.Record(rec, x);
      break;
    }
    if (rec.lp_status != LpStatus::kOptimal) {
      outcome = {SolveStatus::kLpFailure,
                 std::string("LP ") + ToString(rec.lp_status) + ": " + lp.last_error()};
      (void)ctx.Record(rec, x);
      break;
    }
    EvaluatedPoint trial;
    trial.x = lp.Point();
    bool ok = Acceptable(ctx, trial, x.f) || TryRestoration(ctx, trial, x.f);
    while (!ok && rec.contractions < o.dapa.max_contractions) {
      for (int j = 0; j < n; ++j) trial.x[j] = lambda * trial.x[j] + (1.0 - lambda) * x.x[j];
      ++rec.contractions;
      ok = Acceptable(ctx, trial, x.f) || TryRestoration(ctx, trial, x.f);
    }
    if (!ok) {
      rec.accepted = rec.feasible = false;
      rec.objective = rec.objective_after_reset = x.f;
      (void)ctx.Record(rec, x);
      outcome = {SolveStatus::kContractionLimit,
                 "no feasible point after " + std::to_string(rec.contractions) + " contractions"};
      break;
    }
    bool stop_rule = false;
    if (!AcceptIterate(ctx, x, trial, rec, stop, outcome, stop_rule)) {
      (void)ctx.Record(rec, x);
      break;
    }
    if (!lp.Relinearize(x) ||
        (!model.objective_is_linear() && !lp.SetObjective(x.gradient, 1.0, 0.0))) {
      outcome = {SolveStatus::kLpFailure, "updating the LP failed: " + lp.last_error()};
      (void)ctx.Record(rec, x);
      break;
    }
    if (!ctx.Record(rec, x)) { outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"}; break; }
    if (stop_rule) { outcome = {SolveStatus::kConverged, "", true}; break; }
  }
  ctx.CountLp(lp);
  return outcome;
}

}  // namespace slp::internal
