// trust_region.cpp — l1 exact-penalty SLP in an l-infinity trust region
// (Fletcher & Sainz de la Maza 1989; the LP phase of SLQP, Byrd, Gould,
// Nocedal & Waltz 2003), and the phase 1 that the feasible-point schemes
// use when their start is infeasible.
//
// Each iteration solves
//     min  w grad f^T x + nu sum(e)
//     s.t. linearised nonlinear rows with elastic columns e >= 0,
//          linear rows exact, |x - x_k|_inf <= Delta, column bounds,
// and judges the step by the ratio of the actual to the predicted reduction
// of the exact penalty phi = w f + nu h (h = l1 row violation). nu is raised
// by a steering rule when the LP reduces linearised infeasibility by too
// little of what is achievable in the box. A rejected step gets one second-
// order correction (row bounds shifted by the trial point's nonlinearity),
// which is what lets SLP move along curved boundaries (Maratos effect).
#include <algorithm>
#include <cmath>
#include <sstream>
#include <cstdio>
#include <cstdlib>

#include "engine_internal.h"
#include "eqp_step.h"
#include "kkt.h"
#include "polish.h"
#include "restoration.h"
#include "sparse_kkt.h"

namespace slp::internal {
namespace {

// Linear-row violation at x beyond tolerance?
bool LinearRowsHold(const NlpModel& model, const EvaluatedPoint& x) {
  for (int i = 0; i < model.m(); ++i)
    if (model.row_is_linear(i) && !model.RowFeasible(i, x.g[i])) return false;
  return true;
}

void BoxAround(const NlpModel& model, const std::vector<double>& x, double radius,
               std::vector<double>& lo, std::vector<double>& hi) {
  for (int j = 0; j < model.n(); ++j) {
    lo[j] = std::max(model.x_lower()[j], x[j] - radius);
    hi[j] = std::min(model.x_upper()[j], x[j] + radius);
  }
}

// The trust region is a box with half-width radius * scale[j] for variable
// j, scale in (0, 1]. One global radius makes a long problem crawl: the
// most curved corner of a 1e5-segment path sets the step of every variable,
// and near a non-vertex optimum every LP solution sits on the box edge and
// zig-zags. So, per variable (as in MAP's step bounds): a component whose
// step is at the edge of its box and changes sign between accepted iterates
// has its scale halved, one that keeps its direction at the edge has it
// doubled (up to 1). A sign change inside the box is not a zig-zag the box
// caused and leaves the scale alone: halving there too shrank the box of a
// blend time that had to travel from 14.6 s to 7e-4 s, and that path ended
// 17 % above the plain box's answer. The global radius and the ratio test
// are as before, so the merit function still decreases monotonically.
constexpr double kMinScale = 1e-12;

// An open lower bound (Problem::lower_bound_is_open) is approached by at
// most open_fraction of the remaining distance per step: on random paths
// the LP put zero-cost blend times tau_j on 0, where the ratio rows divide
// by tau_j, every such trial failed to evaluate and the one radius of all
// variables shrank until the solve crept (500 iterations; 23 with the rule).
void KeepOffOpenBounds(const NlpModel& model, const std::vector<double>& x, double open_fraction,
                       std::vector<double>& lo) {
  for (int j = 0; j < model.n(); ++j)
    if (model.lower_open(j) && x[j] > model.x_lower()[j])
      lo[j] = std::max(lo[j], x[j] - open_fraction * (x[j] - model.x_lower()[j]));
}

void ScaledBoxAround(const NlpModel& model, const std::vector<double>& x, double radius,
                     const std::vector<double>& scale, double open_fraction,
                     std::vector<double>& lo, std::vector<double>& hi) {
  for (int j = 0; j < model.n(); ++j) {
    const double r = radius * scale[j];
    lo[j] = std::max(model.x_lower()[j], x[j] - r);
    hi[j] = std::min(model.x_upper()[j], x[j] + r);
  }
  KeepOffOpenBounds(model, x, open_fraction, lo);
}

void AdaptScales(const std::vector<double>& from, const std::vector<double>& to, double radius,
                 std::vector<double>& scale, std::vector<double>& last_step) {
  for (std::size_t j = 0; j < from.size(); ++j) {
    const double d = to[j] - from[j];
    if (d == 0.0) continue;
    const bool at_edge = std::abs(d) >= 0.5 * radius * scale[j];
    if (d * last_step[j] < 0.0 && at_edge) {
      scale[j] = std::max(0.5 * scale[j], kMinScale);
    } else if (d * last_step[j] >= 0.0 && at_edge) {
      scale[j] = std::min(2.0 * scale[j], 1.0);
    }
    last_step[j] = d;
  }
}

// After a partial polish (TrustRegionOptions::partial_polish): the columns
// within `rings` rows of a frozen one keep a full box, every other column's
// scale drops to `settled`: Newton's method has put those at a KKT point of
// their part, and an LP step there would only zig-zag along the directions
// the linear model cannot see (the non-vertex optimum's null space).
std::vector<char> SettleOutside(const NlpModel& model, const std::vector<int>& frozen, int rings,
                                double settled, std::vector<double>& scale) {
  std::vector<char> keep(static_cast<std::size_t>(model.n()), 0);
  for (int j : ColumnsWithin(model, frozen, rings)) keep[static_cast<std::size_t>(j)] = 1;
  for (int j = 0; j < model.n(); ++j) scale[j] = keep[static_cast<std::size_t>(j)] ? 1.0 : settled;
  return keep;
}

// The step test is per component: relative to ||x||_inf, a blend time of
// 1e-3 s beside segment times of 6.6e4 s counted as converged while it
// still moved by 5e-5 s, and the KKT certificate then failed. On 2000
// validation paths: converged 1674 -> 1680, stalled 234 -> 225.
bool SmallStepInEveryComponent(const std::vector<double>& from, const std::vector<double>& to,
                               double tolerance) {
  for (std::size_t j = 0; j < from.size(); ++j)
    if (std::abs(to[j] - from[j]) > tolerance * (1.0 + std::abs(from[j]))) return false;
  return true;
}

// The rows the last LP solve held on a bound with a nonzero multiplier: its
// estimate of the active set, handed to the early polish. The polish's
// slack rule missed corners still settling (rows 1e-6..1e-4 off their
// bound); with these rows the runs on six 1e3-1e4-segment files ended 0-36
// iterations sooner (docs/algorithms.md, "The LP's active rows in the
// polish").
std::vector<int> LpActiveRows(std::span<const double> duals) {
  double largest = 0.0;
  for (double y : duals)
    if (std::isfinite(y)) largest = std::max(largest, std::abs(y));
  std::vector<int> rows;
  if (largest == 0.0) return rows;
  for (std::size_t i = 0; i < duals.size(); ++i)
    if (std::abs(duals[i]) > 1e-12 * largest) rows.push_back(static_cast<int>(i));
  return rows;
}

// The elastic LP is feasible whenever x_k meets the linear rows, so a
// failure is numerical (CLP on a badly scaled basis): solve once more from
// a slack basis with primal simplex before giving up.
LpStatus SolveWithRetry(LinearizedLp& lp, const LpSolveOptions& options) {
  LpStatus status = lp.Solve(options);
  if (status == LpStatus::kOptimal || status == LpStatus::kUnbounded || status == LpStatus::kLimit)
    return status;  // a limit is not numerical trouble: do not spend it twice
  LpSolveOptions cold = options;
  cold.warm_start = false;
  cold.algorithm = LpAlgorithm::kPrimal;
  return lp.Solve(cold);
}

}  // namespace

Outcome SatisfyLinearRows(SolveContext& ctx, EvaluatedPoint& x) {
  const NlpModel& model = ctx.model;
  if (LinearRowsHold(model, x)) return {SolveStatus::kConverged, ""};
  LinearizedLp lp(model, ctx.backend, /*elastic=*/true);
  if (!lp.Load(x) || !lp.SetObjective(x.gradient, 0.0, 0.0))
    return {SolveStatus::kLpFailure, "loading the LP failed: " + lp.last_error()};
  std::vector<double> lo(model.n()), hi(model.n());
  // Grow a box around x until the linear rows can be met inside it, so the
  // point found is near the start rather than an arbitrary vertex: from ten
  // times the worst linear-row violation (relative to |x|), and, while the
  // box is small, no open lower bound approached by more than
  // open_bound_step_fraction of the distance (f or g is undefined there).
  // From a box of 1 + |x| a start 1.1e-5 off its linear rows (a partial
  // polish's point on a 1e5-segment path) went to a vertex with a blend
  // time on 0, where the rows cannot be evaluated.
  double violation = 0.0;
  for (int i = 0; i < model.m(); ++i)
    if (model.row_is_linear(i)) violation = std::max(violation, model.RowViolation(i, x.g[i]));
  const double scale = 1.0 + InfNorm(x.x);
  const double open_fraction = ctx.options.trust_region.open_bound_step_fraction;
  LpStatus status = LpStatus::kInfeasible;
  for (double radius = std::clamp(10.0 * violation / scale, 1e-10, 1.0);
       radius <= 1e12 && status != LpStatus::kOptimal; radius *= 100.0) {
    BoxAround(model, x.x, radius * scale, lo, hi);
    if (radius < 1.0) KeepOffOpenBounds(model, x.x, open_fraction, lo);
    if (!lp.SetBox(lo, hi)) break;
    status = lp.Solve(ctx.options.lp);
    if (status != LpStatus::kOptimal && status != LpStatus::kInfeasible) break;
  }
  if (status != LpStatus::kOptimal) {
    if (lp.SetBox(model.x_lower(), model.x_upper())) status = lp.Solve(ctx.options.lp);
  }
  ctx.CountLp(lp);
  if (status == LpStatus::kInfeasible)
    return {SolveStatus::kInfeasibleProblem,
            "the linear constraints and bounds have no feasible point"};
  if (status != LpStatus::kOptimal)
    return {SolveStatus::kLpFailure,
            std::string("LP for the linear rows: ") + ToString(status) + " " + lp.last_error()};
  x.x = lp.Point();
  if (!model.EvaluateValues(x) || !model.EvaluateDerivatives(x))
    return {SolveStatus::kEvaluationFailure,
            "the problem cannot be evaluated at the point that satisfies its linear rows"};
  return {SolveStatus::kConverged, ""};
}

Outcome RunTrustRegion(SolveContext& ctx, EvaluatedPoint& x, bool phase1,
                       const std::vector<int>* moved) {
  const NlpModel& model = ctx.model;
  const SolverOptions& o = ctx.options;
  const TrustRegionOptions& t = o.trust_region;
  const int n = model.n();
  const double weight = phase1 ? 0.0 : 1.0;
  double nu = phase1 ? 1.0 : t.initial_penalty;
  double radius = t.initial_radius;

  LinearizedLp lp(model, ctx.backend, /*elastic=*/true);
  if (!lp.Load(x)) return {SolveStatus::kLpFailure, "loading the LP failed: " + lp.last_error()};
  if (t.crash_first_lp) (void)lp.CrashBasis(x);
  std::vector<double> lo(n), hi(n);
  std::vector<double> scale(n, 1.0), last_step(n, 0.0);
  // The per-variable scales can shrink a component's box to nothing while
  // that component is still needed (to remove a violation, or to move
  // once its neighbours have settled); a stationary LP, an infeasible LP or
  // a small step then means "stuck in this box", not "converged". Reset the
  // scales once per accepted step and look again.
  bool scales_reset_since_step = false;
  bool settled_by_partial = false;  // the scales are a partial polish's (SettleOutside)
  std::vector<double> partial_y;    // that polish's multipliers
  std::vector<int> partial_frozen;  // its unsettled columns
  std::vector<char> partial_keep;   // the columns whose box it kept
  int partial_rings = 0;            // rings of neighbours kept
  // When the corners left to SLP cannot move on (no predicted reduction, a
  // rejected step: a violated row, say, that needs a settled column), the
  // kept region grows fourfold, and past 64 rings every box is reopened.
  const auto widen_kept = [&]() -> bool {
    partial_rings *= 4;
    if (partial_rings > 64) return false;
    partial_keep = SettleOutside(model, partial_frozen, partial_rings, t.settled_scale, scale);
    std::fill(last_step.begin(), last_step.end(), 0.0);
    return true;
  };
  if (moved != nullptr && !moved->empty() && t.adaptive_scaling) {
    partial_rings = t.partial_polish_rings;
    partial_frozen = *moved;
    partial_keep =
        SettleOutside(model, partial_frozen, partial_rings, t.escape_settled_scale, scale);
    settled_by_partial = true;
  }
  const auto can_reset_scales = [&] {
    return t.adaptive_scaling && !scales_reset_since_step &&
           std::any_of(scale.begin(), scale.end(), [](double v) { return v < 1.0; });
  };
  const auto reset_scales = [&] {
    std::fill(scale.begin(), scale.end(), 1.0);
    std::fill(last_step.begin(), last_step.end(), 0.0);
    scales_reset_since_step = true;
    settled_by_partial = false;
  };
  auto merit = [&](const EvaluatedPoint& p) { return weight * p.f + nu * model.L1Violation(p); };
  Outcome outcome{SolveStatus::kIterationLimit, "iteration limit reached"};
  // The main run shares the iteration limit with any run before it (the
  // restart from the best feasible point, engine.cpp); a phase 1 has its own.
  const int max_iterations =
      phase1 ? o.termination.max_iterations : o.termination.max_iterations - (ctx.next_iteration - 1);
  int lp_failures = 0;  // consecutive numerical LP failures
  int polish_wait = 0, polish_backoff = 1;  // early polish (see options)
  int stall_polish_wait = 0;  // early polish once f stops moving
  int restore_wait = 0, restore_backoff = 1;  // restore_infeasible_iterates
  // Neither the polish nor the restoration watches the clock: start one only
  // if the time left exceeds what the last one of its kind took (at 1e5
  // segments the 900 s limit was overrun by 150 s).
  double polish_seconds = 0.0, restore_seconds = 0.0;
  const auto time_for = [&](double last) {
    return o.termination.time_limit - ctx.Elapsed() > 2.0 * last;
  };
  const double kkt_tol = o.termination.kkt_tolerance;
  const auto kkt_good = [&](const KktEstimate& k) { return MeetsTolerance(k.residuals, kkt_tol); };
  // After a partial polish the rest of x sits at a KKT point of its part:
  // the frozen corners and frozen_corner_rings rings of neighbours are
  // solved alone (a small LP; SolveAround), and a point with a lower
  // penalty function becomes the iterate, the answer if it passes the KKT
  // test. On the 1e5-segment seed-1 file the full solve had crept 60 more
  // iterations (0.6 s each) at radii of 1e-3 to 1e-2 until one such corner
  // settled; the local solve took 1 s. The solve runs on this LP's backend,
  // so the LP is loaded again after it, from its basis. False if that fails.
  const auto SolveFrozenCorners = [&](IterationRecord& rec, bool& kkt_point,
                                      KktEstimate& certificate) -> bool {
    if (t.frozen_corner_rings <= 0 || phase1 || kkt_point) return true;
    const LpBasis basis = ctx.backend.SaveBasis();
    const double phi_x = merit(x);
    const LocalSolve s = SolveAround(ctx, x, partial_frozen, t.frozen_corner_rings, n / 2, phi_x);
    if (s.columns == 0) return true;  // not run: the backend still holds this LP
    if (!lp.Load(x) || !ctx.backend.RestoreBasis(basis)) return false;
    if (!s.replaced) return true;
    const std::string what = "frozen corners re-solved (" + std::to_string(s.columns) +
                             " columns, " + std::to_string(s.iterations) + " iterations)";
    rec.note += rec.note.empty() ? what : "; " + what;
    rec.objective = rec.objective_after_reset = x.f;
    if (CertifiedAt(ctx, x, certificate)) kkt_point = true;
    return true;
  };
  // The early polish (TrustRegionOptions::early_polish) of the iterate x,
  // whose LP is the last one solved, and after a partial point its frozen
  // corners solved alone. Sets kkt_point and certificate when x (polished
  // or not) meets the KKT tolerance; the caller relinearizes. False if the
  // LP could not be loaded again after the frozen corners' solve.
  const auto EarlyPolish = [&](IterationRecord& rec, bool& kkt_point,
                               KktEstimate& certificate) -> bool {
    const double polish_start = ctx.Elapsed();
    bool partial = false;
    PolishOptions po;
    const std::vector<int> lp_rows = LpActiveRows(lp.row_duals());
    if (t.polish_lp_active_rows) po.lp_active_rows = lp_rows;
    const std::span<const double> lp_y = lp.row_duals();
    // CLP's kept work areas and factorization go before the least-squares
    // estimate and the polish factorize (the caller relinearizes next, so
    // the next LP rebuilds them anyway; the duals stay). Held through SPQR
    // they made the solve's peak: at 1e5 segments 316 MB of CLP's next to
    // 77 MB of SPQR's and the estimate's.
    lp.ReleaseWorkspace();
    const bool x_feasible = model.IsFeasible(x);
    const KktEstimate current = ComputeKkt(model, x, {}, {}, 1e-6);
    // The polish's baseline (its residuals) and start multipliers (y).
    KktEstimate start = current;
    if (settled_by_partial && partial_y.size() == start.y.size() && start.y.size() == lp_y.size()) {
      // Where the settled columns' boxes are tiny the box, not the rows,
      // holds them, and the LP's duals there say nothing: start from the
      // partial polish's multipliers, and from the LP's on the rows through
      // the columns SLP was left to move.
      start.y = partial_y;
      const SparsityPattern& pat = model.pattern();
      std::vector<char> near(start.y.size(), 0);
      for (std::size_t k = 0; k < pat.size(); ++k)
        if (partial_keep[static_cast<std::size_t>(pat.cols[k])]) near[pat.rows[k]] = 1;
      for (std::size_t i = 0; i < near.size(); ++i)
        if (near[i]) start.y[i] = 0.0;
      if (t.polish_lp_multipliers)
        for (int i : lp_rows)
          if (near[static_cast<std::size_t>(i)]) start.y[i] = lp_y[i];
    } else if (t.polish_lp_multipliers && start.y.size() == lp_y.size()) {
      for (int i : lp_rows) start.y[i] = lp_y[i];
    }
    KktEstimate polished;
    if (!x_feasible) {
      // The iterate may creep with a row violated by a constant second-
      // order amount (seen: 4e-8 for 300 iterations on a 1e4-segment
      // path); Newton on the active set also pulls it onto its bound.
      po.restore_violated_rows = true;
      // Feasibility may cost objective, but no more than the penalty
      // function says it is worth (f + nu h): from an iterate early in the
      // run, the best feasible f alone let the polish end on a KKT point
      // 4.9e-4 above the optimum SLP would have reached (a 12-segment path).
      double limit = weight * x.f + nu * model.L1Violation(x);
      if (ctx.has_best) limit = std::min(limit, ctx.best.f);
      po.objective_limit = limit + 1e-12 * (1.0 + std::abs(limit));
    }
    EvaluatedPoint p = x;
    po.freeze_blockers = t.partial_polish && t.adaptive_scaling;
    if (std::getenv("SLP_DEBUG_POLISH"))
      std::fprintf(stderr, "polish attempt at iteration %d (feasible %d)\n", rec.iteration, (int)x_feasible);
    std::vector<int> frozen;
    if (x_feasible && kkt_good(current)) {
      kkt_point = true;
      certificate = current;
    } else if (PolishKkt(model, p, start, po, &polished, &frozen) &&
               ((frozen.empty() && kkt_good(polished)) || merit(p) < merit(x))) {
      x = std::move(p);
      ctx.OfferBest(x);
      rec.objective = rec.objective_after_reset = x.f;
      if (frozen.empty()) {
        rec.note += rec.note.empty() ? "Newton polish" : "; Newton polish";
        kkt_point = kkt_good(polished);
        if (kkt_point) certificate = std::move(polished);
      } else {
        rec.note += rec.note.empty() ? "partial Newton polish" : "; partial Newton polish";
        partial_rings = t.partial_polish_rings;
        partial_keep = SettleOutside(model, frozen, partial_rings, t.settled_scale, scale);
        partial_frozen = std::move(frozen);
        std::fill(last_step.begin(), last_step.end(), 0.0);
        settled_by_partial = true;
        partial_y = polished.y;
        partial = true;
      }
      polish_backoff = 1;
    } else {
      polish_backoff = std::min(2 * polish_backoff, 64);
    }
    polish_wait = polish_backoff;
    polish_seconds = ctx.Elapsed() - polish_start;
    return !partial || SolveFrozenCorners(rec, kkt_point, certificate);
  };
  // The end at a point the early polish certified: its record, then the
  // outcome that carries the certificate.
  const auto CertifiedEnd = [&](IterationRecord& rec, KktEstimate&& certificate) {
    rec.feasible = true;
    rec.max_violation = model.MaxViolation(x);
    (void)ctx.Record(rec, x);
    ++ctx.next_iteration;
    Outcome end{SolveStatus::kConverged, "KKT conditions met (Newton polish on the active set)", true};
    end.kkt = std::move(certificate);
    end.kkt_x = x.x;
    return end;
  };
  // The point of the last LP at a new linearization, and its pivots.
  std::vector<double> x_of_last_new_point_lp;
  int pivots_of_last_new_point_lp = 0;
  for (int k = 1;; ++k) {
    if (k > max_iterations) break;
    if (ctx.TimeUp()) { outcome = {SolveStatus::kTimeLimit, "time limit reached"}; break; }
    IterationRecord rec;
    rec.iteration = ctx.next_iteration;
    rec.phase1 = phase1;
    rec.objective = rec.objective_after_reset = x.f;
    const double f_before = x.f;
    const int lp_before = lp.solves(), it_before = lp.total_iterations();
    ScaledBoxAround(model, x.x, radius, scale, t.open_bound_step_fraction, lo, hi);
    const double h = model.L1Violation(x);
    if (!lp.SetBox(lo, hi) || !lp.SetObjective(x.gradient, weight, nu)) {
      outcome = {SolveStatus::kLpFailure, lp.last_error()};
      break;
    }
    LpSolveOptions solve_options = ctx.LpOptions();
    if (lp.solves() == 0) solve_options.algorithm = t.first_lp_algorithm;
    // A window basis replaces the crash guess (the windows start from it).
    if (lp.solves() == 0 && t.first_lp_windows > 0)
      (void)lp.WindowBasis(x, x.gradient, weight, nu, t.first_lp_windows, t.first_lp_window_margin,
                           t.crash_first_lp ? WindowStart::kCrash : WindowStart::kSlack);
    // An LP at a new point after one that needed many pivots: window LPs
    // from the current basis (relinearized_window_pivots).
    const bool new_point = lp.solves() > 0 && x.x != x_of_last_new_point_lp;
    if (new_point && t.first_lp_windows > 0 && t.relinearized_window_pivots > 0 &&
        pivots_of_last_new_point_lp >= t.relinearized_window_pivots)
      (void)lp.WindowBasis(x, x.gradient, weight, nu, t.first_lp_windows, t.first_lp_window_margin,
                           WindowStart::kCurrentBasis);
    LpStatus status = SolveWithRetry(lp, solve_options);
    if (lp.solves() == 1 || new_point) {
      x_of_last_new_point_lp = x.x;
      pivots_of_last_new_point_lp = lp.total_iterations() - it_before;
    }
    double lin_inf = status == LpStatus::kOptimal ? lp.ElasticSum() : 0.0;
    // Steering: ask the LP to remove at least a fraction of the linearised
    // infeasibility that is removable inside this box.
    if (status == LpStatus::kOptimal && lin_inf > 0.0 && !phase1) {
      // At a point that meets every row (h = 0) the step d = 0 already has
      // zero linearised infeasibility, so that LP need not be solved.
      double best_inf = 0.0;
      bool holds_penalty_lp = true;  // the LP's last solve is the penalty LP
      if (h > 0.0) {
        if (!lp.SetObjective(x.gradient, 0.0, 1.0)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
        const LpStatus fs = lp.Solve(ctx.LpOptions());
        best_inf = fs == LpStatus::kOptimal ? lp.ElasticSum() : lin_inf;
        holds_penalty_lp = false;
      }
      const double needed = t.steering_fraction * (h - best_inf);
      // d = 0 has infeasibility h, so a feasibility LP that cannot get
      // below h is solved to its tolerances only (seen: 5e-6 at h = 2e-12
      // with many tiny boxes); what it reaches is then the reference. From
      // h no nu could meet the demand: it went to 1e12, and every later
      // step was rejected down to radius 4e-9.
      const double reference = std::max(h, best_inf);
      while (reference - lin_inf < needed && nu < t.max_penalty) {
        nu = std::min(nu * 10.0, t.max_penalty);
        if (!lp.SetObjective(x.gradient, weight, nu)) break;
        status = SolveWithRetry(lp, ctx.LpOptions());
        holds_penalty_lp = true;
        if (status != LpStatus::kOptimal) break;
        lin_inf = lp.ElasticSum();
      }
      if (status == LpStatus::kOptimal && !holds_penalty_lp) {
        // Re-solve with the final nu so the primal values are the penalty LP's.
        if (!lp.SetObjective(x.gradient, weight, nu)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
        status = SolveWithRetry(lp, ctx.LpOptions());
        lin_inf = status == LpStatus::kOptimal ? lp.ElasticSum() : lin_inf;
      }
    }
    rec.lp_status = status;
    rec.penalty = nu;
    if (status == LpStatus::kLimit && ctx.TimeUp()) {
      rec.lp_solves = lp.solves() - lp_before;
      (void)ctx.Record(rec, x);
      ++ctx.next_iteration;
      outcome = {SolveStatus::kTimeLimit, "time limit reached inside an LP"};
      break;
    }
    if (status != LpStatus::kOptimal) {
      rec.lp_solves = lp.solves() - lp_before;
      rec.lp_iterations = lp.total_iterations() - it_before;
      rec.accepted = false;
      rec.feasible = model.IsFeasible(x);
      rec.max_violation = model.MaxViolation(x);
      rec.max_step_bound = radius;
      // A numerical LP failure in a smaller box is often a success: shrink
      // and try again a few times before reporting it.
      // A box some of whose scales have shrunk to almost nothing can make
      // the exact linear rows infeasible (x_k meets them only within the
      // tolerance): widen it again before shrinking the radius.
      const bool rescale = can_reset_scales();
      const bool retry = rescale || (++lp_failures <= 3 && radius * t.shrink_factor >= t.min_radius);
      rec.note = std::string("LP ") + ToString(status) +
                 (rescale ? "; box scales reset" : retry ? "; radius shrunk" : "");
      const bool go_on = ctx.Record(rec, x);
      ++ctx.next_iteration;
      if (retry && go_on) {
        if (rescale) reset_scales();
        else radius *= t.shrink_factor;
        continue;
      }
      outcome = {go_on ? SolveStatus::kLpFailure : SolveStatus::kStoppedByObserver,
                 std::string("trust-region LP ") + ToString(status) + ": " + lp.last_error()};
      break;
    }
    lp_failures = 0;
    EvaluatedPoint trial;
    trial.x = lp.Point();
    double grad_d = 0.0;
    for (int j = 0; j < n; ++j) grad_d += x.gradient[j] * (trial.x[j] - x.x[j]);
    const double phi = merit(x);
    const double pred = -weight * grad_d + nu * (h - lin_inf);
    double step = InfNormDiff(trial.x, x.x);
    const double x_norm = InfNorm(x.x);
    const bool feasible = model.IsFeasible(x);
    rec.max_step_bound = radius;

    // No predicted progress: x is stationary for the penalty model, unless
    // shrunk box scales are what stops it (then they are reset once).
    if (pred <= 1e-15 * (1.0 + std::abs(phi)) || step <= 1e-15 * (1.0 + x_norm)) {
      const bool rescale = can_reset_scales();
      rec.lp_solves = lp.solves() - lp_before;
      rec.lp_iterations = lp.total_iterations() - it_before;
      rec.accepted = false;
      rec.feasible = feasible;
      rec.max_violation = model.MaxViolation(x);
      rec.note = rescale ? "no predicted reduction; box scales reset" : "no predicted reduction";
      // After a partial polish the corners left to SLP have stopped: polish
      // again before the box opens for every column (there the first LPs
      // of a 1e5-segment path took 2.8e5 pivots and were all rejected).
      if (settled_by_partial && !phase1 && t.polish && t.early_polish && time_for(polish_seconds)) {
        bool kkt_point = false;
        KktEstimate certificate;
        const std::vector<double> x_was = x.x;
        rec.note = "no predicted reduction";
        if (!EarlyPolish(rec, kkt_point, certificate)) {
          outcome = {SolveStatus::kLpFailure, "reloading the LP failed: " + lp.last_error()};
          break;
        }
        const bool moved = x.x != x_was;
        if (moved && !lp.Relinearize(x)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
        if (kkt_point) {
          rec.accepted = moved;
          outcome = CertifiedEnd(rec, std::move(certificate));
          break;
        }
        // Another partial point (its scales hold), or else a wider kept
        // region; past 64 rings the scales are reset below.
        const bool again = moved && settled_by_partial;
        if (again || (settled_by_partial && widen_kept())) {
          rec.accepted = moved;
          rec.feasible = model.IsFeasible(x);
          rec.max_violation = model.MaxViolation(x);
          if (!again) rec.note = "no predicted reduction; kept region widened";
          const bool go_on = ctx.Record(rec, x);
          ++ctx.next_iteration;
          if (!go_on) {
            outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"};
            break;
          }
          continue;
        }
        rec.note = rescale ? "no predicted reduction; box scales reset" : "no predicted reduction";
      }
      const bool go_on = ctx.Record(rec, x);
      ++ctx.next_iteration;
      if (rescale) {
        if (!go_on) {
          outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"};
          break;
        }
        reset_scales();
        continue;
      }
      if (feasible) {
        outcome = {SolveStatus::kConverged, "", !phase1};
        if (!phase1) {
          // This LP was solved at x with weight 1: its duals are the
          // multipliers if x is a KKT point.
          outcome.lp_y.assign(lp.row_duals().begin(), lp.row_duals().end());
          outcome.lp_z.assign(lp.reduced_costs().begin(), lp.reduced_costs().end());
        }
      } else {
        outcome = {SolveStatus::kInfeasibleProblem,
                   "converged to a stationary point of the infeasibility (violation " +
                       std::to_string(model.MaxViolation(x)) + ")"};
      }
      break;
    }

    bool accepted = false;
    double ratio = -kInfinity;
    // Replaces the LP point as the trial (its length becomes the step).
    const auto take = [&](EvaluatedPoint&& p, double r, const char* note) {
      trial = std::move(p);
      ratio = r;
      step = InfNormDiff(trial.x, x.x);
      rec.note = note;
    };
    // Second-order (EQP) step first (eqp_step.h); the LP step as before if
    // there is none or the ratio test rejects it.
    EqpStep eqp;
    bool second_order = false;
    if (t.second_order && !phase1 &&
        (model.num_nonlinear_rows() == 0 || t.second_order_nonlinear_rows) &&
        ComputeEqpStep(model, x, lp.x(), lp.row_duals(), lo, hi, weight, nu, {}, &eqp)) {
      EvaluatedPoint second;
      second.x = std::move(eqp.x);
      const double r2 = model.EvaluateValues(second) ? (phi - merit(second)) / eqp.predicted : -kInfinity;
      if (r2 >= t.accept_ratio) {
        take(std::move(second), r2, "second-order step");
        second_order = true;
      }
    }
    if (!second_order && model.EvaluateValues(trial)) ratio = (phi - merit(trial)) / pred;
    // Second-order correction: keep J(x_k) but take the row constants from
    // the trial point, so the LP sees the curvature the step ran into. Tried
    // when the step is rejected, and also when it is accepted at the box
    // edge with a ratio too low to grow the radius: there each step re-
    // creates a second-order violation as large as the one it removes, the
    // ratio stays near 0.5 however small the box, and the radius never grows
    // (a 1e4-segment path crept 3000 iterations at radius 6e-5, ratio 0.4-0.56).
    const bool correct_rejected = ratio < t.accept_ratio;
    const bool correct_creep = t.correct_slow_steps && ratio < t.grow_ratio && step >= 0.5 * radius;
    if (!second_order && (correct_rejected || correct_creep) && trial.has_values &&
        model.L1Violation(trial) > 0.0) {
      if (lp.Relinearize(trial, x.jacobian) && lp.Solve(ctx.LpOptions()) == LpStatus::kOptimal) {
        EvaluatedPoint corrected;
        corrected.x = lp.Point();
        if (model.EvaluateValues(corrected)) {
          const double r2 = (phi - merit(corrected)) / pred;
          if (r2 >= t.accept_ratio && r2 > ratio && InfNormDiff(corrected.x, x.x) <= 2.0 * radius) {
            trial = std::move(corrected);
            ratio = r2;
            rec.note = "second-order correction";
          }
        }
      }
      if (!lp.Relinearize(x)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
    }
    // Backtracking (TrustRegionOptions::backtrack_rejected_steps; Nocedal
    // & Yuan 1998 combine trust regions and line searches so): the
    // linearised penalty model is convex, so along the LP step d its
    // reduction at alpha d is at least alpha pred, and d is a descent
    // direction of the exact penalty. A fraction whose actual reduction is
    // at least shrink_ratio * alpha pred is taken instead of solving a new
    // LP in a smaller box (at 1e5 segments ~0.3 s each). A rejected trial
    // here is still the LP point: the correction replaces it only when
    // accepted.
    bool backtracked = false;
    if (t.backtrack_rejected_steps && ratio < t.accept_ratio && !second_order) {
      const std::vector<double>& lp_point = trial.x;
      for (double alpha = 0.5; alpha >= 0.25; alpha *= 0.5) {
        EvaluatedPoint shorter;
        shorter.x.resize(static_cast<std::size_t>(n));
        for (int j = 0; j < n; ++j) shorter.x[j] = x.x[j] + alpha * (lp_point[j] - x.x[j]);
        if (!model.EvaluateValues(shorter)) continue;
        const double ra = (phi - merit(shorter)) / (alpha * pred);
        if (ra >= t.shrink_ratio) {
          take(std::move(shorter), ra, "backtracked");
          backtracked = true;
          break;
        }
      }
    }
    accepted = ratio >= t.accept_ratio;
    rec.ratio = std::isfinite(ratio) ? ratio : -1e300;
    rec.accepted = accepted;
    bool small_step = false;  // accepted, and no component moved much
    if (accepted) {
      rec.step_norm = InfNormDiff(trial.x, x.x);
      small_step = SmallStepInEveryComponent(x.x, trial.x, o.termination.step_tolerance);
      if (t.adaptive_scaling) AdaptScales(x.x, trial.x, radius, scale, last_step);
      if (!small_step) scales_reset_since_step = false;
      if (backtracked)  // the full step was too long: the box shrinks to the taken one
        radius = std::max(step, t.min_radius);
      else if (ratio >= t.grow_ratio && step >= 0.5 * radius)
        radius = std::min(radius * t.grow_factor, t.max_radius);
      else if (ratio < t.shrink_ratio)
        radius = std::max(radius * t.shrink_factor, t.min_radius);
      x = std::move(trial);
      rec.objective = rec.objective_after_reset = x.f;
      if (!phase1 && model.IsFeasible(x)) TryReset(ctx, x, rec, x.f);
      if (!model.EvaluateDerivatives(x)) {
        outcome = {SolveStatus::kEvaluationFailure, "derivatives failed at an accepted iterate"};
        rec.lp_solves = lp.solves() - lp_before;
        (void)ctx.Record(rec, x);
        ++ctx.next_iteration;
        break;
      }
      ctx.OfferBest(x);
      if (!phase1 && t.restore_infeasible_iterates && !model.IsFeasible(x) && --restore_wait <= 0 &&
          time_for(restore_seconds)) {
        const double restore_start = ctx.Elapsed();
        lp.ReleaseWorkspace();
        EvaluatedPoint r = x;
        RestorationOptions ro;
        ro.hold_active_rows = true;
        ro.max_steps = 5;
        if (RestoreFeasibility(model, r, ro) &&
            (!ctx.has_best || r.f < ctx.best.f)) {
          const bool better_merit = merit(r) < merit(x);
          if (model.EvaluateDerivatives(r)) {
            ctx.OfferBest(r);
            if (better_merit) {
              x = std::move(r);
              rec.objective = rec.objective_after_reset = x.f;
              rec.note += rec.note.empty() ? "restored" : "; restored";
            }
          }
        }
        // Success or not, wait 1, 2, 4, ... 32 iterations before the next
        // try: each costs a sparse QR on the violated and tight rows (at 1e4
        // segments trying after every success took 25 % of the solve).
        restore_backoff = std::min(2 * restore_backoff, 32);
        restore_wait = restore_backoff;
        restore_seconds = ctx.Elapsed() - restore_start;
      }
      bool kkt_point = false;
      KktEstimate certificate;  // of x, when kkt_point
      // Once f no longer moves (an accepted step lowered it by at most
      // 1e-10 relative), SLP has nothing left to gain but the certificate:
      // the polish is then tried every 8 such iterations whatever the
      // failure backoff says (at 3e4 segments the backoff of 16 had put the
      // next attempt 25 iterations after the ET had settled to 1e-10).
      const double decrease = f_before - x.f;
      const bool stalled = t.polish_once_f_stops &&
                           decrease <= 1e-10 * std::max(1.0, std::abs(x.f)) && --stall_polish_wait <= 0;
      if (stalled) stall_polish_wait = 8;
      if (!phase1 && t.polish && t.early_polish &&
          decrease <= 1e-6 * std::max(1.0, std::abs(x.f)) &&
          (--polish_wait <= 0 || stalled) && time_for(polish_seconds)) {
        if (!EarlyPolish(rec, kkt_point, certificate)) {
          outcome = {SolveStatus::kLpFailure, "reloading the LP failed: " + lp.last_error()};
          break;
        }
      }
      if (!lp.Relinearize(x)) { outcome = {SolveStatus::kLpFailure, lp.last_error()}; break; }
      if (kkt_point) {
        rec.lp_solves = lp.solves() - lp_before;
        rec.lp_iterations = lp.total_iterations() - it_before;
        outcome = CertifiedEnd(rec, std::move(certificate));
        break;
      }
    } else {
      // Shrink below the rejected step; a zero-length step (a failed
      // evaluation at the LP point) still shrinks the radius itself.
      radius = t.shrink_factor * (step > 0.0 ? std::min(radius, step) : radius);
      if (settled_by_partial) {
        const bool widened = widen_kept();
        if (!widened) {
          reset_scales();
          scales_reset_since_step = false;
        }
        const char* what = widened ? "kept region widened" : "box scales reset";
        rec.note += rec.note.empty() ? what : std::string("; ") + what;
      }
    }
    rec.feasible = model.IsFeasible(x);
    rec.max_violation = model.MaxViolation(x);
    rec.lp_solves = lp.solves() - lp_before;
    rec.lp_iterations = lp.total_iterations() - it_before;
    if (!ctx.Record(rec, x)) {
      ++ctx.next_iteration;
      outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"};
      break;
    }
    ++ctx.next_iteration;
    if (phase1 && rec.feasible) { outcome = {SolveStatus::kConverged, "phase 1 found a feasible point"}; break; }
    if (small_step && rec.feasible) {
      if (can_reset_scales()) {
        reset_scales();
        continue;
      }
      outcome = {SolveStatus::kConverged, "", true};
      break;
    }
    if (radius < t.min_radius) {
      if (rec.feasible) {
        outcome = {SolveStatus::kConverged, "trust radius below its minimum", true};
      } else {
        outcome = {SolveStatus::kInfeasibleProblem,
                   "trust radius below its minimum at an infeasible point"};
      }
      break;
    }
  }
  ctx.CountLp(lp);
  lp.ReleaseWorkspace();  // the backend outlives this LP (Finish polishes next)
  return outcome;
}

}  // namespace slp::internal
