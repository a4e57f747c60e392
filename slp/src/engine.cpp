// engine.cpp — Solve(): validation, start point, dispatch to an algorithm,
// optimality certificate and the result. Also the pieces every algorithm
// shares (context, reset, stop tests).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "engine_internal.h"
#include "kkt.h"
#include "polish.h"
#include "restricted_problem.h"
#include "sparse_kkt.h"

namespace slp {
namespace internal {

double InfNorm(const std::vector<double>& v) {
  double s = 0.0;
  for (double a : v) s = std::max(s, std::abs(a));
  return s;
}

double InfNormDiff(std::span<const double> a, std::span<const double> b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s = std::max(s, std::abs(a[i] - b[i]));
  return s;
}

SolveContext::SolveContext(const NlpModel& m, const SolverOptions& o, LpBackend& b,
                           SolveResult& r)
    : model(m), options(o), backend(b), result(r),
      start_(std::chrono::steady_clock::now()) {}

double SolveContext::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool SolveContext::TimeUp() const { return Elapsed() >= options.termination.time_limit; }

bool SolveContext::Record(IterationRecord record, const EvaluatedPoint& x) {
  record.seconds = Elapsed();
  if (options.record_points) record.x = x.x;
  result.history.push_back(std::move(record));
  bool keep_going = true;
  for (IterationObserver* o : options.observers) {
    if (o->OnIteration(result.history.back()) == ObserverAction::kStop) keep_going = false;
  }
  return keep_going;
}

void SolveContext::OfferBest(const EvaluatedPoint& p, double slack) {
  if (!p.has_values || !model.IsFeasible(p)) return;
  if (!has_best || p.f <= best.f + slack) {
    // Values only: the Jacobian is a point's largest part (10 entries per
    // path segment, 11 MB at 1e5 segments, held through every later LP) and
    // the best point is seldom used again; CertifiedBest and Finish evaluate
    // its derivatives once more (the same values: the same x).
    best.x = p.x;
    best.f = p.f;
    best.g = p.g;
    best.gradient.clear();
    best.jacobian.clear();
    best.has_values = true;
    best.has_derivatives = false;
    has_best = true;
  }
}

LpSolveOptions SolveContext::LpOptions() const {
  LpSolveOptions o = options.lp;
  const double left = options.termination.time_limit - Elapsed();
  o.time_limit = std::max(1e-3, std::min(o.time_limit, left));
  return o;
}

void SolveContext::CountLp(const LinearizedLp& lp) {
  result.lp_solves += lp.solves();
  result.lp_iterations += lp.total_iterations();
  result.lp_seconds += lp.seconds();
}

bool TryReset(SolveContext& ctx, EvaluatedPoint& p, IterationRecord& record,
              double max_objective) {
  const bool enabled = ctx.options.algorithm == Algorithm::kTrustRegion
                           ? ctx.options.trust_region.use_reset
                           : ctx.options.use_reset;
  if (!enabled) return false;
  EvaluatedPoint moved;
  moved.x = p.x;
  bool changed = false;
  try {
    changed = ctx.options.user_reset ? ctx.options.user_reset(moved.x)
                                     : ctx.model.problem().reset(moved.x);
  } catch (const std::exception& e) {
    record.reset_rejected = true;
    record.note = std::string("reset rejected: it threw: ") + e.what();
    ++ctx.result.resets_rejected;
    return false;
  }
  if (!changed) return false;
  const bool ok = moved.x.size() == p.x.size() && ctx.model.EvaluateValues(moved) &&
                  ctx.model.IsFeasible(moved) &&
                  !(std::isfinite(max_objective) && moved.f > max_objective);
  if (!ok) {
    record.reset_rejected = true;
    std::ostringstream s;
    s << "reset rejected: ";
    if (!moved.has_values) s << "moved point does not evaluate";
    else if (!ctx.model.IsFeasible(moved))
      s << "moved point infeasible (max violation " << ctx.model.MaxViolation(moved) << ")";
    else s << "moved point raises the merit function";
    record.note = s.str();
    ++ctx.result.resets_rejected;
    return false;
  }
  p = std::move(moved);
  record.reset_applied = true;
  record.objective_after_reset = p.f;
  ++ctx.result.resets_applied;
  return true;
}

StopTest::StopTest(const TerminationOptions& options, double f0) : options_(options) {
  accepted_.push_back(f0);
}

bool StopTest::Accept(double f, double step_norm, double x_norm) {
  const double previous = accepted_.back();
  accepted_.push_back(f);
  if (options_.rule == StopRule::kPaper) {
    // Luh & Lin, Section X: stop when the improvement over the preceding
    // accepted iterate is at most p % of the improvement between the first
    // two iterations that produced feasible solutions (f_1 - f_2).
    const std::size_t k = accepted_.size() - 1;
    if (k < 3) return false;
    const double first = accepted_[1] - accepted_[2];
    return accepted_[k - 1] - accepted_[k] <= options_.paper_percent / 100.0 * first;
  }
  const bool small_change =
      std::abs(previous - f) <= options_.objective_tolerance * (1.0 + std::abs(f));
  const bool small_step = step_norm <= options_.step_tolerance * (1.0 + x_norm);
  return small_change && small_step;
}

namespace {

// Fills the start record and returns false if an observer stops at once.
bool RecordStart(SolveContext& ctx, const EvaluatedPoint& x) {
  IterationRecord r;
  r.iteration = 0;
  r.objective = r.objective_after_reset = x.f;
  r.max_violation = ctx.model.MaxViolation(x);
  r.feasible = ctx.model.IsFeasible(x);
  return ctx.Record(r, x);
}

// Solves the LP linearised at x inside a small box: if x is stationary its
// duals are the multipliers; ComputeKkt checks them and otherwise falls
// back to a least-squares estimate.
KktEstimate CertifyInBox(SolveContext& ctx, const EvaluatedPoint& x, double box) {
  const NlpModel& model = ctx.model;
  std::vector<double> y, z;
  LinearizedLp lp(model, ctx.backend, /*elastic=*/false);
  if (lp.Load(x) && lp.SetObjective(x.gradient, 1.0, 0.0)) {
    std::vector<double> lo(model.n()), hi(model.n());
    for (int j = 0; j < model.n(); ++j) {
      const double r = box * (1.0 + std::abs(x.x[j]));
      lo[j] = std::max(model.x_lower()[j], x.x[j] - r);
      hi[j] = std::min(model.x_upper()[j], x.x[j] + r);
      if (lo[j] > hi[j]) lo[j] = hi[j] = x.x[j];
    }
    // A throwing backend must not escape Solve() from here (this runs after
    // the algorithm's try block): no duals, least squares is used instead.
    try {
      if (lp.SetBox(lo, hi) && lp.Solve(ctx.options.lp) == LpStatus::kOptimal) {
        y.assign(lp.row_duals().begin(), lp.row_duals().end());
        z.assign(lp.reduced_costs().begin(), lp.reduced_costs().end());
      }
    } catch (...) {
      y.clear();
      z.clear();
    }
  }
  ctx.CountLp(lp);
  return ComputeKkt(model, x, y, z, 1e-6);
}

// Rounding in an objective value f: the Newton polish may raise f by this
// much (PolishOptions' objective limit), and the engine counts two points
// within it of each other as equally low.
double ObjectiveRounding(double f) { return 1e-12 * (1.0 + std::abs(f)); }

bool KktBetter(const KktEstimate& a, const KktEstimate& b) {
  if (!b.residuals.computed()) return true;
  return std::max(a.residuals.stationarity, a.residuals.complementarity) <
         std::max(b.residuals.stationarity, b.residuals.complementarity);
}

// Every candidate is an honest multiplier vector with its own residuals, so
// the smallest residual is a valid certificate. True if k is kept.
bool Consider(KktEstimate k, KktEstimate& best) {
  if (std::getenv("SLP_DEBUG_KKT"))  // prints each certificate candidate
    std::fprintf(stderr, "kkt candidate %s: stationarity %g complementarity %g\n",
                 k.residuals.multiplier_source.c_str(), k.residuals.stationarity,
                 k.residuals.complementarity);
  if (!KktBetter(k, best)) return false;
  best = std::move(k);
  return true;
}

bool GoodCertificate(const SolveContext& ctx, const KktEstimate& k) {
  return MeetsTolerance(k.residuals, ctx.options.termination.kkt_tolerance);
}

// The cheap candidates, each tried only while the tolerance is not met:
// the certificate the algorithm brought, the final LP's duals, least
// squares (one sparse QR).
KktEstimate Certify(SolveContext& ctx, const EvaluatedPoint& x, const Outcome& outcome) {
  KktEstimate best;
  if (outcome.kkt.residuals.computed() && outcome.kkt_x == x.x) Consider(outcome.kkt, best);
  if (!GoodCertificate(ctx, best) && !outcome.lp_y.empty())
    Consider(ComputeKkt(ctx.model, x, outcome.lp_y, outcome.lp_z, 1e-6), best);
  if (!GoodCertificate(ctx, best)) Consider(ComputeKkt(ctx.model, x, {}, {}, 1e-6), best);
  return best;
}

// The dear candidates: duals of LPs in small boxes around x, each a cold
// solve of an LP as large as the problem's. Not once the time limit has
// passed. True if one of them replaced best.
bool CertifyInBoxes(SolveContext& ctx, const EvaluatedPoint& x, KktEstimate& best) {
  bool improved = false;
  for (double box : {1e-4, 1e-7}) {
    if (GoodCertificate(ctx, best) || ctx.TimeUp()) break;
    if (Consider(CertifyInBox(ctx, x, box), best)) improved = true;
  }
  return improved;
}

std::string StartViolationMessage(const NlpModel& model, const EvaluatedPoint& x) {
  int worst = -1;
  double v = 0.0;
  for (int i = 0; i < model.m(); ++i) {
    const double vi = model.RowViolation(i, x.g[i]);
    if (vi > v) v = vi, worst = i;
  }
  std::ostringstream s;
  s << "start point is infeasible (max violation " << model.MaxViolation(x);
  if (worst >= 0) s << ", worst row " << model.problem().constraint_name(worst);
  s << ") and phase 1 is off";
  return s.str();
}

// The cheap certificates of p (Certify), else a Newton polish of a copy: a
// polished point that meets the tolerance, is feasible and is no higher
// than p replaces p. Returns p's certificate then (the caller checks it).
KktEstimate CertifyOrPolish(SolveContext& ctx, EvaluatedPoint& p, const Outcome& outcome) {
  KktEstimate k = Certify(ctx, p, outcome);
  if (GoodCertificate(ctx, k) || !ctx.options.trust_region.polish) return k;
  EvaluatedPoint q = p;
  KktEstimate polished;
  // The polish allows its objective to exceed f by rounding (1e-12
  // relative), and so does this: a certified point is worth more than one
  // rounding lower but uncertified (the 1e5-segment seed-3 path: a frozen
  // corners' point polished to 6e-11 above itself, 2e-16 relative, was
  // refused, and SLP took six iterations, 4 s, to certify it otherwise).
  // CertifiedFinalPoint takes a certified iterate within that much of the
  // best point as the best point.
  if (PolishKkt(ctx.model, q, k, PolishOptions{}, &polished) && GoodCertificate(ctx, polished) &&
      ctx.model.IsFeasible(q) && q.f <= p.f + ObjectiveRounding(p.f)) {
    p = std::move(q);
    k = std::move(polished);
  }
  return k;
}

// Before a restart from the best feasible point: if that point already
// passes the KKT test (least-squares multipliers, else after a Newton
// polish), the restart can only come back to it. At 1e5 segments one did,
// after 9 rejected iterations and a cold LP of 229 000 pivots (~25 s).
// Returns kConverged with the certificate, else kIterationLimit.
Outcome CertifiedBest(SolveContext& ctx) {
  Outcome done{SolveStatus::kConverged,
               "the iterate stalled at an infeasible point; the best feasible point passes the "
               "KKT test",
               /*met=*/true};
  if (!ctx.best.has_derivatives && !ctx.model.EvaluateDerivatives(ctx.best))
    return {SolveStatus::kIterationLimit, ""};
  KktEstimate k = CertifyOrPolish(ctx, ctx.best, Outcome{});  // least squares
  if (!GoodCertificate(ctx, k)) return {SolveStatus::kIterationLimit, ""};
  done.kkt = std::move(k);
  done.kkt_x = ctx.best.x;
  return done;
}

// Finish's rule for the point a solve returns: the final iterate x, unless
// it is infeasible or the best feasible point is lower.
bool BestReplaces(const SolveContext& ctx, const EvaluatedPoint& x) {
  const bool x_feasible = x.has_values && ctx.model.IsFeasible(x);
  return ctx.has_best && (!x_feasible || ctx.best.f < x.f);
}

// If the point a solve that ended with outcome `out` returns
// (BestReplaces) passes the KKT test, possibly after a Newton polish
// (CertifyOrPolish): x becomes that point, out carries its certificate,
// and the result is true.
bool CertifiedFinalPoint(SolveContext& ctx, EvaluatedPoint& x, Outcome& out) {
  if (out.status != SolveStatus::kConverged || !out.stop_rule_met) return false;
  // A run that certified its own final iterate (the early polish) may end
  // up to 1e-12 (relative) above its best point: PolishKkt allows that
  // much, and OfferBest kept the older point. On a 1e5-segment path that
  // older point, the start of a solve after a hook's move, then failed
  // every certificate and the move's 2.3e-6 lower ET was dropped.
  if (out.kkt_x == x.x && GoodCertificate(ctx, out.kkt))
    ctx.OfferBest(x, ObjectiveRounding(x.f));
  EvaluatedPoint p = BestReplaces(ctx, x) ? ctx.best : x;
  if (!p.has_values || !ctx.model.IsFeasible(p)) return false;
  if (!p.has_derivatives && !ctx.model.EvaluateDerivatives(p)) return false;
  KktEstimate k = CertifyOrPolish(ctx, p, out);
  if (!GoodCertificate(ctx, k)) return false;
  ctx.OfferBest(p);
  out.kkt = std::move(k);
  out.kkt_x = p.x;
  x = std::move(p);
  return true;
}

// q evaluates (values and derivatives), is feasible and has an f below
// `than` by more than rounding: a point the hook's moves may go to.
bool EvaluatedFeasibleAndLower(SolveContext& ctx, EvaluatedPoint& q, double than) {
  return ctx.model.EvaluateValues(q) && ctx.model.IsFeasible(q) &&
         q.f < than - ObjectiveRounding(than) && ctx.model.EvaluateDerivatives(q);
}

// The columns where a and b differ.
std::vector<int> ChangedColumns(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<int> changed;
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j] != b[j]) changed.push_back(static_cast<int>(j));
  return changed;
}

// The iteration record of a move from `from` to the feasible point `to`.
IterationRecord MoveRecord(SolveContext& ctx, const EvaluatedPoint& to, std::span<const double> from,
                           std::string note) {
  IterationRecord rec;
  rec.iteration = ctx.next_iteration++;
  rec.objective = rec.objective_after_reset = to.f;
  rec.accepted = true;
  rec.feasible = true;
  rec.max_violation = ctx.model.MaxViolation(to);
  rec.step_norm = InfNormDiff(to.x, from);
  rec.note = std::move(note);
  return rec;
}

// The moved columns and escape_local_rings rings of their neighbours
// re-solved alone (SolveAround); a feasible lower result replaces p and is
// recorded as an iteration; returns true then.
bool ResolveAroundMove(SolveContext& ctx, EvaluatedPoint& p, const std::vector<int>& moved) {
  const std::vector<double> from = p.x;
  const LocalSolve s = SolveAround(ctx, p, moved, ctx.options.trust_region.escape_local_rings,
                                   ctx.model.n(), p.f);
  if (!s.replaced) return false;
  IterationRecord rec = MoveRecord(ctx, p, from,
                                   "re-solved around the move (" + std::to_string(s.columns) +
                                       " columns, " + std::to_string(s.iterations) + " iterations)");
  rec.lp_solves = s.lp_solves;
  rec.lp_iterations = s.lp_iterations;
  return ctx.Record(rec, p);
}

// After the trust region stopped at x by its stop rule (outcome out): the
// problem's leave_local_minimum hook may move x onto another branch of a
// feasible set that a local method cannot cross (the path problem: a
// short segment on its slow branch, 3.6e-4 above the optimum on a
// 1000-segment path). A feasible point with a lower f is recorded as an
// iteration; its moved part is re-solved alone (ResolveAroundMove) and, if
// the point is then not certified, the whole problem is solved from it.
// The result is kept only if it passes the KKT test, else x, out and the
// best point are the first ones again. Returns true if it was kept.
bool LeaveLocalMinimum(SolveContext& ctx, EvaluatedPoint& x, Outcome& out) {
  const SolverOptions& o = ctx.options;
  if (ctx.TimeUp() || ctx.next_iteration > o.termination.max_iterations || !x.has_values ||
      !ctx.model.IsFeasible(x))
    return false;
  EvaluatedPoint other;
  other.x = x.x;
  bool moved = false;
  try {
    moved = ctx.model.problem().leave_local_minimum(other.x);
  } catch (const std::exception&) {
    return false;  // a hook that throws offers nothing
  }
  if (!moved || other.x.size() != x.x.size() || !EvaluatedFeasibleAndLower(ctx, other, x.f))
    return false;
  const IterationRecord rec = MoveRecord(ctx, other, x.x, "left a local minimum (problem hook)");
  // An observer that stops the solve here gets the first point back.
  if (!ctx.Record(rec, other)) return false;
  // The first point, kept in case the solve from the other branch ends
  // without a certificate (then its lower but uncertified points are
  // dropped: a certified answer is worth more than a lower guess).
  EvaluatedPoint first = x, first_best = ctx.best;
  const bool first_has_best = ctx.has_best;
  Outcome first_out = out;
  ctx.OfferBest(other);
  std::vector<int> moved_columns = ChangedColumns(other.x, x.x);
  x = std::move(other);
  if (ResolveAroundMove(ctx, x, moved_columns)) {
    // The rest of x was at a KKT point: the re-solved point may be one.
    Outcome local{SolveStatus::kConverged, "", /*met=*/true};
    if (CertifiedFinalPoint(ctx, x, local)) {
      out = std::move(local);
      ++ctx.result.local_minima_left;
      return true;
    }
    moved_columns = ChangedColumns(x.x, first.x);
  }
  Outcome again = RunTrustRegion(ctx, x, /*phase1=*/false, &moved_columns);
  if (CertifiedFinalPoint(ctx, x, again)) {
    out = std::move(again);
    ++ctx.result.local_minima_left;
    return true;
  }
  // The first point is taken back: a certified answer is worth more than a
  // lower guess. If it is not certified yet, the lower point stays in
  // reserve for Finish (on 50 000 validation paths 244 solves took the
  // first point back so and then failed its KKT test, nearly every one with
  // a lower feasible point from the move dropped: median 0.3 %, up to 17 %).
  const bool first_certified = first_out.kkt_x == first.x && GoodCertificate(ctx, first_out.kkt);
  if (!first_certified && ctx.has_best &&
      ctx.best.f < first.f - ObjectiveRounding(first.f)) {
    ctx.fallback = ctx.best;
    ctx.has_fallback = true;
  }
  x = std::move(first);
  out = std::move(first_out);
  ctx.best = std::move(first_best);
  ctx.has_best = first_has_best;
  return false;
}

Outcome RunAlgorithm(SolveContext& ctx, EvaluatedPoint& x) {
  const SolverOptions& o = ctx.options;
  if (o.algorithm == Algorithm::kTrustRegion) {
    Outcome linear = SatisfyLinearRows(ctx, x);
    if (linear.status != SolveStatus::kConverged) return linear;
    const std::vector<double> start = x.x;
    Outcome out = RunTrustRegion(ctx, x, /*phase1=*/false);
    // The iterate wandered off and stalled at an infeasible point after a
    // feasible one had been seen: start once more from that point, with
    // the initial radius and penalty (on 1500 validation paths a quarter of
    // the stalls ended so, some of them 6 % above Ipopt's ET). The run is
    // deterministic, so when the best point is the start itself a restart
    // would replay it: at 1e5 segments one repeated 64 iterations (~10 min)
    // and stalled at the same point.
    if (out.status == SolveStatus::kInfeasibleProblem && ctx.has_best && ctx.best.x != start &&
        o.trust_region.restart_from_best && !ctx.TimeUp() &&
        ctx.next_iteration <= o.termination.max_iterations) {
      if (Outcome done = CertifiedBest(ctx); done.status == SolveStatus::kConverged) {
        x = ctx.best;
        return done;
      }
      x = ctx.best;
      // The best point keeps no derivatives; CertifiedBest evaluated them,
      // unless that failed (then no restart: its LP needs them).
      if (x.has_derivatives || ctx.model.EvaluateDerivatives(x))
        out = RunTrustRegion(ctx, x, /*phase1=*/false);
    }
    for (int escape = 0; escape < o.trust_region.max_local_minimum_escapes &&
                         out.status == SolveStatus::kConverged;
         ++escape) {
      if (!LeaveLocalMinimum(ctx, x, out)) break;
    }
    return out;
  }
  if (!ctx.model.IsFeasible(x)) {
    if (!o.phase1) return {SolveStatus::kInfeasibleStart, StartViolationMessage(ctx.model, x)};
    Outcome linear = SatisfyLinearRows(ctx, x);
    if (linear.status != SolveStatus::kConverged) return linear;
    Outcome p1 = RunTrustRegion(ctx, x, /*phase1=*/true);
    if (p1.status != SolveStatus::kConverged) return p1;
  }
  return o.algorithm == Algorithm::kMap ? RunMap(ctx, x) : RunDapa(ctx, x);
}

void Finish(SolveContext& ctx, EvaluatedPoint& x, const Outcome& outcome) {
  SolveResult& r = ctx.result;
  const NlpModel& model = ctx.model;
  // Return the final iterate if it is feasible, else the best feasible one.
  if (BestReplaces(ctx, x)) x = ctx.best;
  r.status = outcome.status;
  r.message = outcome.message;
  // The returned point's figures, from x.
  const auto describe = [&] {
    r.x = x.x;
    r.objective = x.has_values ? x.f : std::numeric_limits<double>::quiet_NaN();
    r.max_violation = x.has_values ? model.MaxViolation(x) : std::numeric_limits<double>::quiet_NaN();
    r.feasible = x.has_values && model.IsFeasible(x);
  };
  describe();
  // The certificate of x (the cheap candidates, the polish, the box LPs),
  // given what the algorithm knew of it (`known`).
  const auto certify = [&](const Outcome& known) {
    if (x.has_values && !x.has_derivatives) (void)model.EvaluateDerivatives(x);
    if (!x.has_values || !x.has_derivatives) return;
    const bool may_polish = outcome.stop_rule_met && r.feasible &&
                            ctx.options.algorithm == Algorithm::kTrustRegion &&
                            ctx.options.trust_region.polish;
    // The polish brings its own certificate and costs less than the box
    // LPs, so they come after it (at 1e5 segments, seed 1: the finish took
    // 30 s before, 3 s now).
    KktEstimate kkt = Certify(ctx, x, known);
    const auto polish = [&] {
      KktEstimate polished;
      if (!PolishKkt(model, x, kkt, PolishOptions{}, &polished)) return;
      kkt = std::move(polished);
      r.x = x.x;
      r.objective = x.f;
      r.max_violation = model.MaxViolation(x);
      r.feasible = model.IsFeasible(x);
      r.message = "KKT point polished by Newton's method on the active set";
    };
    if (may_polish && !GoodCertificate(ctx, kkt)) polish();
    if (!GoodCertificate(ctx, kkt)) {
      // The polish starts from the multipliers it is given and must beat
      // their residual. Given the box LPs' estimate it succeeds on other
      // points than given the cheap one (on 50 000 validation paths 35
      // converged only with the first, 22 only with the second), so a
      // better estimate from the box LPs gets the polish once more.
      const bool improved = CertifyInBoxes(ctx, x, kkt);
      if (may_polish && r.feasible && !GoodCertificate(ctx, kkt) && improved) polish();
    }
    r.kkt = kkt.residuals;
    r.constraint_multipliers = std::move(kkt.y);
    r.bound_multipliers = std::move(kkt.z);
  };
  certify(outcome);
  // A lower feasible point set aside for x's certificate (LeaveLocalMinimum),
  // which x has not got: the lower point is returned, with its own.
  if (outcome.stop_rule_met && ctx.has_fallback && r.feasible &&
      !MeetsTolerance(r.kkt, ctx.options.termination.kkt_tolerance) &&
      ctx.fallback.f < x.f - ObjectiveRounding(x.f)) {
    x = std::move(ctx.fallback);
    ctx.has_fallback = false;
    describe();
    r.message = "the point before the problem hook's move failed the KKT test; returning the lower "
                "feasible point found after it";
    certify(Outcome{});
  }
  if (outcome.stop_rule_met) {
    const double tol = ctx.options.termination.kkt_tolerance;
    const bool kkt_ok = MeetsTolerance(r.kkt, tol);
    if (!r.feasible) {
      r.status = SolveStatus::kInfeasibleProblem;
    } else {
      r.status = kkt_ok ? SolveStatus::kConverged : SolveStatus::kStalled;
      if (!kkt_ok) {
        std::ostringstream s;
        s << "stop rule met but the KKT test fails (stationarity "
          << r.kkt.stationarity << ", complementarity " << r.kkt.complementarity
          << ", tolerance " << tol << ")";
        if (!r.message.empty()) r.message.append("; ");
        r.message.append(s.str());
      }
    }
  }
  // "Infeasible" is a statement about the problem: once a feasible point
  // has been seen (and is returned), an iterate that wandered off and
  // stalled at a stationary point of the infeasibility is a stall.
  if (r.status == SolveStatus::kInfeasibleProblem && r.feasible) {
    r.status = SolveStatus::kStalled;
    r.message = "the iterate stalled at an infeasible point (" + r.message +
                "); returning the best feasible point found";
  }
  // Success is only ever reported for a point checked feasible.
  if (r.status == SolveStatus::kConverged && !r.feasible) r.status = SolveStatus::kStalled;
  r.evaluation_seconds = model.evaluation_seconds();
  r.kkt_seconds += model.kkt_seconds();  // after the local solves' own (SolveAround)
  r.solve_seconds = ctx.Elapsed();
}

}  // namespace

LocalSolve SolveAround(SolveContext& ctx, EvaluatedPoint& p, const std::vector<int>& seeds,
                       int rings, int max_columns, double than) {
  LocalSolve s;
  if (rings <= 0 || seeds.empty() || ctx.TimeUp() ||
      ctx.next_iteration > ctx.options.termination.max_iterations)
    return s;
  std::vector<int> columns = ColumnsWithin(ctx.model, seeds, rings);
  if (static_cast<int>(columns.size()) > max_columns) return s;
  RestrictedProblem local(ctx.model, p.x, std::move(columns));
  s.columns = local.num_variables();
  SolverOptions o = ctx.options;
  o.observers.clear();  // the caller's observers see this solve as one iteration
  o.trust_region.max_local_minimum_escapes = 0;
  o.trust_region.frozen_corner_rings = 0;
  o.termination.time_limit = std::max(0.0, o.termination.time_limit - ctx.Elapsed());
  SolveResult r;
  try {
    r = Solve(local, o, ctx.backend);
  } catch (const std::exception&) {
    return s;
  }
  s.iterations = r.iterations;
  s.lp_solves = r.lp_solves;
  s.lp_iterations = r.lp_iterations;
  ctx.result.lp_solves += r.lp_solves;
  ctx.result.lp_iterations += r.lp_iterations;
  ctx.result.lp_seconds += r.lp_seconds;
  ctx.result.kkt_seconds += r.kkt_seconds;
  if (!r.feasible || r.x.size() != static_cast<std::size_t>(local.num_variables())) return s;
  EvaluatedPoint q;
  q.x = local.Expand(r.x);
  if (!EvaluatedFeasibleAndLower(ctx, q, than)) return s;
  p = std::move(q);
  ctx.OfferBest(p);
  s.replaced = true;
  return s;
}

bool CertifiedAt(SolveContext& ctx, EvaluatedPoint& p, KktEstimate& certificate) {
  KktEstimate k = CertifyOrPolish(ctx, p, Outcome{});
  if (!GoodCertificate(ctx, k)) return false;
  certificate = std::move(k);
  return true;
}

}  // namespace internal

SolveResult Solve(const Problem& problem, const SolverOptions& options) {
  std::unique_ptr<LpBackend> backend = MakeClpBackend();
  return Solve(problem, options, *backend);
}

SolveResult Solve(const Problem& problem, const SolverOptions& options,
                  LpBackend& backend) {
  using namespace internal;
  SolveResult result;
  result.algorithm = options.algorithm;
  if (std::string e = options.Validate(); !e.empty()) {
    result.status = SolveStatus::kInvalidOptions;
    result.message = e;
    return result;
  }
  NlpModel model(problem, options.feasibility);
  if (!model.error().empty()) {
    result.status = SolveStatus::kInvalidProblem;
    result.message = model.error();
    return result;
  }
  SolveContext ctx(model, options, backend, result);
  EvaluatedPoint x;
  x.x = model.StartPoint();
  if (!model.EvaluateValues(x)) {
    result.status = SolveStatus::kEvaluationFailure;
    result.message = "the problem cannot be evaluated at the start point";
    result.x = x.x;
    return result;
  }
  // NaN sentinels reveal a jacobian_values() that writes fewer entries than
  // jacobian_structure() declared.
  x.jacobian.assign(model.pattern().size(), std::numeric_limits<double>::quiet_NaN());
  if (!model.EvaluateDerivatives(x)) {
    result.status = SolveStatus::kEvaluationFailure;
    std::ostringstream s;
    s << "derivatives at the start point failed, are non-finite, or jacobian_values() "
         "did not write all "
      << model.pattern().size() << " entries of jacobian_structure()";
    result.message = s.str();
    result.x = x.x;
    return result;
  }
  ctx.OfferBest(x);
  Outcome outcome;
  if (!RecordStart(ctx, x)) {
    outcome = {SolveStatus::kStoppedByObserver, "stopped by an observer"};
  } else {
    try {
      outcome = RunAlgorithm(ctx, x);
    } catch (const std::exception& e) {
      outcome = {SolveStatus::kLpFailure, std::string("exception in the solve: ") + e.what()};
    } catch (...) {
      // A backend or problem plug-in may throw anything (CLP's CoinError is
      // not a std::exception); the best point found so far is still returned.
      outcome = {SolveStatus::kLpFailure, "exception in the solve (not a std::exception)"};
    }
  }
  result.iterations = static_cast<int>(result.history.size()) - 1;
  for (const auto& rec : result.history) result.contractions += rec.contractions;
  Finish(ctx, x, outcome);
  return result;
}

}  // namespace slp
