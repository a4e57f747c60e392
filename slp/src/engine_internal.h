// engine_internal.h (internal) — what the algorithms share: the solve
// context (timing, limits, history, observers, best point), the reset step,
// and the stop tests.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "kkt.h"
#include "lp_subproblem.h"
#include "nlp_model.h"
#include "slp/solver.h"

namespace slp::internal {

/// How an algorithm ended. The engine turns this into SolveResult fields.
struct Outcome {
  Outcome(SolveStatus s = SolveStatus::kIterationLimit, std::string m = "", bool met = false)
      : status(s), message(std::move(m)), stop_rule_met(met) {}
  SolveStatus status = SolveStatus::kIterationLimit;
  std::string message;
  /// The algorithm's own stop rule held (status is then decided by the KKT
  /// certificate: kConverged or kStalled).
  bool stop_rule_met = false;
  /// Row duals and x reduced costs of an LP solved at the final point with
  /// weight 1 on grad f (empty if none): a candidate for the certificate.
  std::vector<double> lp_y, lp_z;
  /// A KKT estimate the algorithm already computed at kkt_x (the early
  /// polish), or residuals not computed. Finish uses it only if the point it
  /// returns is kkt_x, and then needs no certificate LP (19 % of the
  /// example's solve time went into re-certifying such points).
  KktEstimate kkt;
  std::vector<double> kkt_x;
};

class SolveContext {
 public:
  SolveContext(const NlpModel& model, const SolverOptions& options,
               LpBackend& backend, SolveResult& result);

  [[nodiscard]] double Elapsed() const;
  [[nodiscard]] bool TimeUp() const;
  /// Appends the record to the history (stamping time and point) and calls
  /// the observers. Returns false if one asked to stop.
  [[nodiscard]] bool Record(IterationRecord record, const EvaluatedPoint& x);
  /// Remembers p if it is feasible and its f is at most the best's + slack.
  void OfferBest(const EvaluatedPoint& p, double slack = 0.0);
  /// options.lp with its time limit cut to what is left of the solve's, so
  /// a long LP cannot overrun termination.time_limit.
  [[nodiscard]] LpSolveOptions LpOptions() const;
  /// Adds an LP's counters to the result.
  void CountLp(const LinearizedLp& lp);

  const NlpModel& model;
  const SolverOptions& options;
  LpBackend& backend;
  SolveResult& result;
  EvaluatedPoint best;
  bool has_best = false;
  /// A feasible point below the one the solve goes on to return, set aside
  /// because that one may still pass the KKT test (the first point, taken
  /// back after a problem hook's move whose solve ended uncertified). If
  /// it fails the test, Finish returns this one instead.
  EvaluatedPoint fallback;
  bool has_fallback = false;
  int next_iteration = 1;  ///< Number the next record gets.

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Applies the reset (user's or problem's) to p if enabled. The reset is
/// kept only if the moved point evaluates and is feasible; if
/// `max_objective` is finite it must also not raise f above it. Updates the
/// record and the result counters. p keeps values; derivatives are stale
/// if the reset was applied (caller re-evaluates).
bool TryReset(SolveContext& ctx, EvaluatedPoint& p, IterationRecord& record,
              double max_objective);

/// The paper's rule and the tolerance rule, fed with accepted iterates.
class StopTest {
 public:
  StopTest(const TerminationOptions& options, double f0);
  /// f = objective of the accepted iterate before reset; step and x norms
  /// in the infinity norm. Returns true when the rule holds.
  bool Accept(double f, double step_norm, double x_norm);

 private:
  const TerminationOptions& options_;
  std::vector<double> accepted_;
};

[[nodiscard]] double InfNorm(const std::vector<double>& v);
[[nodiscard]] double InfNormDiff(std::span<const double> a, std::span<const double> b);

/// Algorithms. x enters as an evaluated start point with derivatives and
/// leaves as the final iterate (evaluated with derivatives when possible).
Outcome RunMap(SolveContext& ctx, EvaluatedPoint& x);
Outcome RunDapa(SolveContext& ctx, EvaluatedPoint& x);
/// objective_weight 1: the trust-region SLP; 0: phase 1 (minimise the l1
/// infeasibility, stop as soon as the point is feasible).
/// `moved` (LeaveLocalMinimum): the columns a problem hook has just changed;
/// the run starts with every other column's box at escape_settled_scale,
/// as after a partial polish, so that its first LPs move only those and
/// their neighbours.
Outcome RunTrustRegion(SolveContext& ctx, EvaluatedPoint& x, bool phase1,
                       const std::vector<int>* moved = nullptr);
/// What SolveAround did.
struct LocalSolve {
  int columns = 0;        ///< Columns of the restricted problem; 0: not run.
  int iterations = 0;     ///< Its iterations.
  int lp_solves = 0;      ///< Its LP solves.
  long lp_iterations = 0; ///< Its simplex iterations.
  bool replaced = false;  ///< p is its result.
};
/// The trust region on `seeds` and `rings` rings of their neighbours alone
/// (RestrictedProblem: every other column held at p), on ctx.backend, so a
/// caller with an LP loaded there loads it again. Not run when rings <= 0,
/// seeds is empty, the limits are spent or the columns would be more than
/// max_columns. A feasible result with f below `than` replaces p
/// (evaluated with derivatives, offered as the best point).
LocalSolve SolveAround(SolveContext& ctx, EvaluatedPoint& p, const std::vector<int>& seeds,
                       int rings, int max_columns, double than);
/// p passes the KKT test (the cheap certificates, else after a Newton
/// polish, which may move p): true, with its certificate.
bool CertifiedAt(SolveContext& ctx, EvaluatedPoint& p, KktEstimate& certificate);

/// Moves x onto the linear rows if it violates them (a box-growing LP).
Outcome SatisfyLinearRows(SolveContext& ctx, EvaluatedPoint& x);

}  // namespace slp::internal
