// slp/solver.h — options, iteration records, results and the Solve() call.
//
// Usage:
//
//     MyProblem problem;                       // derives from slp::Problem
//     slp::SolverOptions options;              // every field has a default
//     options.algorithm = slp::Algorithm::kDapa;
//     slp::SolveResult result = slp::Solve(problem, options);
//     std::cout << result.BriefReport() << "\n";
//
// Three algorithms share one loop of linearise -> LP -> check -> accept:
//  - kMap: Griffith & Stewart's method of approximate programming. The LP
//    lives inside per-variable, per-direction step bounds, which are halved
//    when the LP solution is infeasible for the original rows.
//  - kDapa: Luh & Lin's direct approximate programming. No step bounds; an
//    infeasible LP solution is contracted toward the last feasible iterate
//    by a factor lambda until it is feasible.
//  - kTrustRegion: l1 exact-penalty SLP in an l-infinity trust region
//    (Fletcher & Sainz de la Maza), globally convergent, any start point.
// See docs/algorithms.md for the methods and every option.
#pragma once

#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "slp/lp_backend.h"
#include "slp/problem.h"

namespace slp {

enum class Algorithm { kMap, kDapa, kTrustRegion };
[[nodiscard]] const char* ToString(Algorithm algorithm);

/// Which step bounds MAP shrinks when a trial point is infeasible.
enum class HalvingPolicy {
  kAllVariables,  ///< Every bound of every variable.
  kViolatedRows,  ///< Only variables in violated rows, in the direction each
                  ///< moved (the paper's Table 1).
};

/// Which termination test the feasible-point schemes use.
enum class StopRule {
  kPaper,      ///< Luh & Lin: improvement <= p % of the first improvement.
  kTolerance,  ///< Relative objective change and step size (and KKT).
};

/// Why a solve ended. Only kConverged is a success; every status but
/// kInvalidProblem / kInvalidOptions returns the best feasible point found
/// (if any) in SolveResult::x.
enum class SolveStatus {
  kConverged,            ///< Stop rule satisfied at a feasible point whose
                         ///< KKT residuals are within kkt_tolerance.
  kStalled,              ///< Stop rule satisfied at a feasible point that
                         ///< fails the KKT test (the paper's schemes stop
                         ///< short of the optimum like this).
  kIterationLimit,       ///< max_iterations reached.
  kTimeLimit,            ///< time_limit reached.
  kInfeasibleStart,      ///< MAP/DAPA start point not feasible (no phase 1).
  kInfeasibleProblem,    ///< Phase 1 / trust region found a local minimiser
                         ///< of infeasibility with positive violation.
  kStepBoundsCollapsed,  ///< MAP step bounds fell below their minimum.
  kContractionLimit,     ///< DAPA could not find a feasible contraction.
  kLpFailure,            ///< The LP backend reported an error.
  kEvaluationFailure,    ///< The problem failed to evaluate at an iterate.
  kStoppedByObserver,    ///< An observer returned kStop.
  kInvalidProblem,       ///< Wrong sizes, bad bounds, bad Jacobian structure.
  kInvalidOptions,       ///< SolverOptions::Validate() failed.
};
[[nodiscard]] const char* ToString(SolveStatus status);

/// Per-variable, per-direction step bounds for MAP: x_j may move at most
/// upper[j] up and lower[j] down from the current iterate.
struct StepBounds {
  std::vector<double> upper;  ///< Allowed increase per variable (> 0).
  std::vector<double> lower;  ///< Allowed decrease per variable (> 0).
};

struct MapOptions {
  /// Start bound for every variable and direction, used where
  /// initial_bounds is empty.
  double initial_step = 1.0;
  /// Start bounds per variable (both vectors length n), or empty.
  StepBounds initial_bounds;
  HalvingPolicy halving = HalvingPolicy::kViolatedRows;
  /// Factor applied to a bound that is shrunk (0 < factor < 1).
  double shrink_factor = 0.5;
  /// Factor applied to every bound after an accepted step (>= 1; 1 = none).
  double growth_factor = 1.0;
  /// A bound is never grown above this multiple of its start value.
  double max_growth = 1.0;
  /// When every bound is below this, MAP stops (kStepBoundsCollapsed, or
  /// kConverged if the stop rule already holds).
  double min_step = 1e-12;
};

struct DapaOptions {
  /// lambda in t <- lambda t + (1 - lambda) t_k (0 < lambda < 1).
  double contraction_factor = 2.0 / 3.0;
  /// Contractions tried per iteration before giving up.
  int max_contractions = 80;
  /// When the step-bound-free LP is unbounded, it is solved again inside an
  /// l-infinity box of this half-width around the iterate (logged).
  double fallback_box = 1e3;
};

struct TrustRegionOptions {
  double initial_radius = 1.0;        ///< Start l-infinity radius.
  double max_radius = 1e6;            ///< Radius never grows above this.
  double min_radius = 1e-12;          ///< Below this with no progress: stop.
  double initial_penalty = 10.0;      ///< Start l1 penalty parameter nu.
  double max_penalty = 1e12;          ///< nu never grows above this.
  double accept_ratio = 1e-8;         ///< rho above this accepts the step.
  double shrink_ratio = 0.25;         ///< rho below this shrinks the radius.
  double grow_ratio = 0.75;           ///< rho above this (at the box edge) grows it.
  double shrink_factor = 0.25;        ///< Radius multiplier on shrink.
  double grow_factor = 2.0;           ///< Radius multiplier on growth.
  double steering_fraction = 0.1;     ///< Required share of the achievable
                                      ///< linearised infeasibility reduction.
  /// A step covers at most this share of the distance from x_j to an open
  /// lower bound (Problem::lower_bound_is_open), as the fraction-to-the-
  /// boundary rule of interior-point methods does; in (0, 1). Measured on
  /// 300 random validation paths: the share of trust-region solves that end
  /// "converged" went from 55 % (no rule) to 82 %.
  double open_bound_step_fraction = 0.5;
  bool use_reset = false;             ///< Apply the problem's reset hook.
  /// Per-variable box scales: halve a variable's share of the box when its
  /// step changes sign at the box edge, double it (up to 1) when it keeps
  /// running into the edge in one direction. When the LP predicts no
  /// progress, is infeasible, or every component's step is small while some
  /// scale is below 1, the scales are reset to 1 once (until the next
  /// accepted step) before the solve stops. Off by default: on the AMPL set
  /// it reaches the same 34 of 37 references but mostly in more iterations
  /// (hairy 22 -> 76). The path planner turns it on: random 1e4-segment
  /// paths (seeds 1-3) converge in 61-67 iterations; seed 1 took 338 with
  /// the slow-step correction alone and 3000 (the limit) with neither
  /// (docs/benchmarks.md).
  bool adaptive_scaling = false;
  /// At a converged point whose KKT residual is above the tolerance, try
  /// Newton's method on the active set's KKT system (finite-difference
  /// Hessian) and keep the result only if it is feasible, not worse and
  /// better certified.
  bool polish = true;
  /// Also try that polish during the iteration, once the objective creeps
  /// (an accepted feasible iterate that lowered f by less than 1e-6
  /// relative): near a non-vertex optimum SLP converges only linearly, with
  /// the radius bounding every step, and Newton's method on the active set
  /// ends the tail. A polished point is taken only under the polish's own
  /// conditions (feasible, f not worse, better KKT certificate); the solve
  /// stops there if its certificate meets termination.kkt_tolerance.
  /// Failed attempts back off (wait 1, 2, 4, ... iterations); see also
  /// polish_once_f_stops.
  bool early_polish = true;
  /// Once f stops moving (an accepted step lowered it by at most 1e-10
  /// relative), try the early polish every 8 such iterations whatever its
  /// failure backoff says: SLP has nothing left to gain there but the
  /// certificate (3e4 segments: 48 -> 39 iterations; off: `pathplan solve
  /// --no-stall-polish`, `slp ... tr_stall_polish=0`).
  bool polish_once_f_stops = true;
  /// The early polish's active set also takes the rows the last LP held on
  /// a bound with a nonzero multiplier, not only the rows within 1e-6 of a
  /// bound: on a long path a few corners are still settling, their rows
  /// 1e-6..1e-4 off the bound, and without them the polish failed until
  /// the creep had closed that gap. On by default (off: `pathplan solve
  /// --no-lp-active-polish`, `slp ... tr_polish_lp_rows=0`); on six
  /// 1e3-1e4-segment files 0-50 % fewer iterations to the same ET
  /// (docs/algorithms.md, tenth session).
  bool polish_lp_active_rows = true;
  /// The early polish's Newton run starts from the last LP's row duals on
  /// the rows where they are nonzero, not from the least-squares multipliers
  /// of the rows within 1e-6 of a bound: those give the rows of corners
  /// still settling a multiplier of 0, so the first Newton step's Hessian
  /// lacks their curvature and the step runs straight out of a curved
  /// valley, through a column bound. On by default (off: `pathplan solve
  /// --no-lp-polish-multipliers`, `slp ... tr_polish_lp_y=0`); 1e4
  /// segments, seeds 1-3: 37 / 51 / 19 -> 21 / 20 / 17 iterations to the
  /// same ET (docs/algorithms.md, eleventh session).
  bool polish_lp_multipliers = true;
  /// When the early polish is blocked by a few corners still on their way
  /// (a Newton step through a column bound or an inactive row), freeze
  /// those corners at their values and polish the rest; a partial result
  /// that lowers the penalty function becomes the iterate, and the box
  /// scales of every column outside the frozen corners (and their
  /// neighbours) drop to settled_scale, so that the next LPs move only the
  /// corners still on their way, with a radius set by their own model
  /// agreement. Needs adaptive_scaling (the scales are its).
  bool partial_polish = true;
  /// Box scale of the columns a partial polish has settled (see
  /// partial_polish); in (0, 1].
  double settled_scale = 1e-6;
  /// Rings of neighbours (columns sharing a row) of the frozen columns that
  /// keep their box after a partial polish.
  int partial_polish_rings = 2;
  /// After a partial polish, the trust region on its frozen columns and
  /// this many rings of their neighbours alone (every other column held at
  /// the polished point: the LP is that small), when that is at most half
  /// of the columns; a feasible result with a lower penalty function is the
  /// iterate, and if it passes the KKT test (after a Newton polish if need
  /// be) it is the answer. On a 1e5-segment path the full solve had crept
  /// 60 more iterations until the frozen corners settled. 0 skips this.
  int frozen_corner_rings = 10;
  /// After an accepted infeasible iterate, try a Gauss-Newton projection
  /// onto the violated rows (the restoration of MAP/DAPA). A feasible result
  /// is offered as the best point so far and, if it lowers the penalty
  /// function, becomes the iterate. On a long path the iterates can stay
  /// infeasible (a few corners each violated by ~1e-8) for hundreds of
  /// iterations, and a time limit then returned the start point. Attempts
  /// back off (1, 2, 4, ... 32 iterations apart).
  bool restore_infeasible_iterates = true;
  /// Algorithm of the first LP (from CLP's slack basis; later LPs are warm
  /// dual simplex). kBarrier (with crossover) measured on random paths:
  /// first iteration at 1e5 segments 75 s -> 33 s, at 1e4 1.7 s -> 1.0 s;
  /// whole solves 3000 segments 1.38 s -> 0.92 s, 1e4 30.3 s -> 33.1 s
  /// (another path to the same ET). Default: the dual simplex (kAuto).
  LpAlgorithm first_lp_algorithm = LpAlgorithm::kAuto;
  /// Start the first LP (and the first after a restart) from a basis
  /// guessed from the point's active set instead of CLP's slack basis: the
  /// n rows with the smallest relative slack nonbasic at their nearer bound,
  /// every variable basic (skipped when fewer than n rows have a finite
  /// bound). Off by default; the path planner turns it on, because its
  /// start point holds every blend near its limit: the cold first LP took
  /// 25 860 -> 8 525 pivots at 1e4 segments and 77 130 -> 26 540 at 3e4
  /// (docs/benchmarks.md, eighth session).
  bool crash_first_lp = false;
  /// The first LP's starting basis from window LPs
  /// (docs/algorithms.md, "Window LPs for the first basis"): the columns
  /// in breadth-first order of the row graph cut into windows of this many,
  /// each window's LP (the rest held at the start point) solved alone with
  /// first_lp_window_margin columns of its neighbours, their bases joined
  /// and the full LP solved from there. For long chain-like problems,
  /// where a cold LP's pivots cost in proportion to its length. 0: off
  /// (the default; also when there would be fewer than two windows).
  int first_lp_windows = 0;
  /// Columns of each neighbour a window LP includes but takes no status
  /// from (see first_lp_windows).
  int first_lp_window_margin = 256;
  /// With first_lp_windows: an LP at a new point (after an accepted step,
  /// the Jacobian changed) also starts from window LPs, each started from
  /// the current basis restricted to it, when the last LP at a new point
  /// took at least this many pivots (its windows' included). Warm-started
  /// from the old basis, such an LP's pivots cost in proportion to its
  /// length (CLP's dual hands it to its primal, which prices every
  /// column), while in the windows they cost a few microseconds; the
  /// windows' fixed cost is about that of one full LP. Both grow with the
  /// LP's length, so the pivot count at which the windows pay is about the
  /// same at every length (the path LPs: ~6000). 0: off (the default).
  int relinearized_window_pivots = 0;
  /// Second-order (EQP) step, as in SLQP: the LP's active rows and bound
  /// columns form a working set, an equality-constrained QP with the
  /// finite-difference Hessian of the Lagrangian (LP duals as multipliers,
  /// shifted to be positive definite on the working set's null space)
  /// gives a Newton step, and the trial point LP step + alpha (EQP - LP)
  /// is judged by the ratio test against a quadratic penalty model; if it
  /// is rejected the LP step is tried as before. Skipped when the Hessian
  /// needs more than 200 derivative evaluations (colours; a nonlinear
  /// objective counts one per free column). Measured on the AMPL set: 23
  /// -> 32 of 37 models reach the reference with it on problems without
  /// nonlinear rows.
  bool second_order = true;
  /// Also use the second-order step when the problem has nonlinear rows.
  /// Off by default: on hs108 (nonconvex quadratic rows) it converged to a
  /// worse KKT point (f = -0.675 against -0.866); on the path example it
  /// saved 4 of 48 iterations (same ET) at 8x the solve time, and on 5
  /// random 100-segment paths no second-order step was accepted.
  bool second_order_nonlinear_rows = false;
  /// Also try the second-order correction after an accepted step at the
  /// box edge whose ratio is below grow_ratio, and keep it if its ratio is
  /// higher. Such a step removes one second-order violation of the rows and
  /// creates another as large, so the ratio stays near 0.5 however small
  /// the radius is, and the radius stops growing.
  bool correct_slow_steps = true;
  /// When the iterate stalls at an infeasible point after a feasible point
  /// has been seen, run the trust region once more from the best feasible
  /// point (initial radius and penalty; the iteration limit is shared).
  /// Not when that point is the start itself (the run would replay), nor
  /// when it already passes the KKT test (it is returned, converged).
  bool restart_from_best = true;
  /// After the stop rule holds, ask the problem up to this many times for
  /// a point on another branch of its feasible set
  /// (Problem::leave_local_minimum) and, when it offers a feasible one with
  /// a lower objective, solve again from there (the iteration and time
  /// limits are shared). That solve is kept only if the point it ends at
  /// passes the KKT test; otherwise the first point is returned as if the
  /// hook had not been asked. 0 turns this off.
  int max_local_minimum_escapes = 2;
  /// In the solve after such a move, the box scale of every column the
  /// move left alone (beyond two rings of neighbours of the moved ones)
  /// until those stop: the rest of x is at the KKT point the first solve
  /// ended on, and a full box there lets the LP slide it along directions
  /// the linear model cannot see (1e5 segments: every step rejected down
  /// to radius 6e-5). 1 gives the plain box; in (0, 1].
  double escape_settled_scale = 1e-2;
  /// Before that solve, the trust region on the moved columns and this many
  /// rings of their neighbours alone (every other column held; the LP is
  /// that small); a feasible lower result is where the solve starts, and
  /// if it already passes the KKT test (after a Newton polish if need be)
  /// it is the answer. 0 skips this.
  int escape_local_rings = 10;
  /// When the LP step (and its second-order correction) is rejected, try
  /// 1/2 and then 1/4 of the LP step before shrinking the radius and
  /// solving another LP: the first fraction whose actual reduction of the
  /// penalty is at least shrink_ratio * fraction * predicted reduction is
  /// accepted, and the radius becomes that step's length. On by default
  /// (off: `pathplan solve --no-backtracking`, `slp ... tr_backtrack=0`):
  /// fewer iterations on every AMPL model it changes and 8-11 % less time
  /// at 1e5 segments (docs/algorithms.md, ninth session).
  bool backtrack_rejected_steps = true;
};

struct FeasibilityTolerance {
  /// Row i (and column j) is feasible when its violation is at most
  /// absolute + relative * max(1, |bound|).
  double absolute = 1e-9;
  double relative = 1e-9;
};

struct TerminationOptions {
  StopRule rule = StopRule::kTolerance;
  /// Paper rule: stop after accepted iterate k >= 3 when
  /// f_{k-1} - f_k <= paper_percent/100 * (f_1 - f_2).
  double paper_percent = 1.0;
  /// Tolerance rule: relative objective change below this ...
  double objective_tolerance = 1e-10;
  /// ... and infinity-norm step (relative to 1 + |x|) below this.
  double step_tolerance = 1e-9;
  /// Tolerance on the scaled KKT residuals that kConverged requires.
  double kkt_tolerance = 1e-6;
  int max_iterations = 500;                  ///< Iteration limit.
  double time_limit = 1e30;                  ///< Wall seconds.
};

/// One record per iteration. Iteration 0 is the start point.
struct IterationRecord {
  int iteration = 0;            ///< 0 = start point.
  double objective = 0.0;       ///< f at the iterate accepted in this
                                ///< iteration, before any reset.
  double objective_after_reset = 0.0;  ///< f after the reset (= objective
                                       ///< when none).
  double max_violation = 0.0;   ///< Of the accepted iterate.
  double step_norm = 0.0;       ///< ||x_{k+1} - x_k||_inf (0 if rejected).
  double max_step_bound = 0.0;  ///< MAP: largest step bound; TR: radius.
  double penalty = 0.0;         ///< TR: penalty parameter nu.
  double ratio = 0.0;           ///< TR: actual/predicted reduction.
  int contractions = 0;         ///< DAPA: contractions this iteration.
  int bounds_shrunk = 0;        ///< MAP: bounds halved this iteration.
  bool accepted = true;         ///< Did the iterate move?
  bool feasible = true;         ///< MAP/DAPA: was the LP solution (after any
                                ///< contractions) feasible for the original
                                ///< rows? TR/phase 1: is the iterate feasible?
  bool reset_applied = false;   ///< Did a reset move the iterate?
  bool reset_rejected = false;  ///< Was a proposed reset rejected?
  bool phase1 = false;          ///< Part of a phase 1.
  LpStatus lp_status = LpStatus::kOptimal;  ///< Last LP of the iteration.
  int lp_solves = 0;            ///< LPs solved in this iteration.
  int lp_iterations = 0;        ///< Simplex iterations in this iteration.
  double seconds = 0.0;         ///< Wall time since the solve began.
  std::vector<double> x;        ///< Iterate (after reset) if
                                ///< SolverOptions::record_points.
  std::string note;             ///< Free text (fallback box, reset rejected).
};

/// What an observer tells the solver.
enum class ObserverAction {
  kContinue,  ///< Go on.
  kStop,      ///< Stop now; status kStoppedByObserver, best point returned.
};

/// Called once per iteration (including iteration 0).
class IterationObserver {
 public:
  virtual ~IterationObserver() = default;
  virtual ObserverAction OnIteration(const IterationRecord& record) = 0;
};

/// Prints an Ipopt-like table, one line per iteration.
class TableLogger final : public IterationObserver {
 public:
  explicit TableLogger(std::ostream& out, Algorithm algorithm);
  ObserverAction OnIteration(const IterationRecord& record) override;

 private:
  std::ostream& out_;
  Algorithm algorithm_;
};

/// A reset supplied by the user instead of the problem's own hook.
using ResetFunction = std::function<bool(std::span<double> x)>;

struct SolverOptions {
  Algorithm algorithm = Algorithm::kTrustRegion;
  /// MAP/DAPA: apply the reset hook after each accepted iterate.
  bool use_reset = false;
  /// If set, used instead of Problem::reset().
  ResetFunction user_reset;
  /// MAP/DAPA: run an l1 phase 1 when the start point is infeasible
  /// (otherwise the solve ends with kInfeasibleStart).
  bool phase1 = true;
  /// MAP/DAPA: accept a trial point only if f does not increase by more than
  /// this (relative to 1 + |f|). Linear objectives in the paper's schemes
  /// never increase, so this only matters for nonlinear objectives.
  double objective_increase_tolerance = 0.0;
  /// MAP/DAPA: before shrinking bounds or contracting, try a Gauss-Newton
  /// correction of a slightly infeasible trial point onto its violated rows
  /// (off in the paper's settings so its tables reproduce).
  bool restoration = false;
  MapOptions map;
  DapaOptions dapa;
  TrustRegionOptions trust_region;
  FeasibilityTolerance feasibility;
  TerminationOptions termination;
  LpSolveOptions lp;
  /// Store every iterate in IterationRecord::x.
  bool record_points = false;
  /// Observers called each iteration (not owned).
  std::vector<IterationObserver*> observers;

  /// Empty if valid, otherwise a message naming the offending field.
  [[nodiscard]] std::string Validate() const;
};

/// First-order optimality residuals at the final point (scaled; see
/// docs/algorithms.md). NaN when not computed.
struct KktResiduals {
  double stationarity = std::numeric_limits<double>::quiet_NaN();
  double complementarity = std::numeric_limits<double>::quiet_NaN();
  double feasibility = std::numeric_limits<double>::quiet_NaN();
  std::string multiplier_source;  ///< "lp-duals" or "least-squares".
  [[nodiscard]] bool computed() const { return stationarity == stationarity; }
};

struct SolveResult {
  SolveStatus status = SolveStatus::kInvalidProblem;
  std::string message;            ///< Human-readable reason.
  Algorithm algorithm = Algorithm::kTrustRegion;
  std::vector<double> x;          ///< Final (best feasible) point.
  double objective = 0.0;         ///< f(x).
  double max_violation = 0.0;     ///< Largest absolute row/column violation.
  bool feasible = false;          ///< x checked feasible to tolerance.
  int iterations = 0;             ///< Iterations (not counting 0).
  int lp_solves = 0;              ///< LPs solved.
  int lp_iterations = 0;          ///< Simplex iterations in total.
  int contractions = 0;           ///< DAPA contractions in total.
  int resets_applied = 0;         ///< Resets that moved the point.
  int resets_rejected = 0;        ///< Resets rejected as infeasible.
  int local_minima_left = 0;      ///< Points the problem moved to a better
                                  ///< branch (leave_local_minimum) whose
                                  ///< second solve was kept (certified).
  double solve_seconds = 0.0;     ///< Wall time of Solve().
  double lp_seconds = 0.0;        ///< Of which in the LP backend.
  double evaluation_seconds = 0.0;///< Of which in problem evaluations.
  /// Of which in KKT work: multiplier estimates (least squares) and the
  /// Newton polish, their sparse QR factorizations included and their
  /// problem evaluations not (those are in evaluation_seconds).
  double kkt_seconds = 0.0;
  std::vector<double> constraint_multipliers;  ///< y, length m (when known).
  std::vector<double> bound_multipliers;       ///< z, length n (when known).
  KktResiduals kkt;
  std::vector<IterationRecord> history;  ///< One record per iteration.

  [[nodiscard]] bool success() const {
    return status == SolveStatus::kConverged && feasible;
  }
  /// One line: status, objective, violation, iterations, time.
  [[nodiscard]] std::string BriefReport() const;
  /// Several lines with timings and the KKT residuals.
  [[nodiscard]] std::string FullReport() const;
};

/// Solves with a fresh CLP backend.
[[nodiscard]] SolveResult Solve(const Problem& problem,
                                const SolverOptions& options);
/// Solves with the given backend (which is reloaded).
[[nodiscard]] SolveResult Solve(const Problem& problem,
                                const SolverOptions& options,
                                LpBackend& backend);

}  // namespace slp
