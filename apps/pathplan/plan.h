// plan.h — what the `pathplan` commands share: settings -> SolverOptions,
// one solve of a path, the JSON result, the paper's reference numbers.
//
// Kept out of main.cpp so that the tests, the benchmark and the validator
// call exactly the code the command line runs.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "slp/path/path_problem.h"
#include "slp/path/path_spec.h"
#include "slp/solver.h"

namespace pathplan {

/// Wall-time limit of a plan unless one is given, s. Long enough for the
/// issue's longest paths: a 1e5-segment path takes 60-120 s on the 2-core
/// machine of docs/benchmarks.md, and the former 60 s stopped it before its
/// certificate (status time_limit, ET 6.7e-7 above the optimum).
inline constexpr double kDefaultTimeLimit = 600.0;

/// How to plan. Fields left unset take the algorithm's best default.
struct PlanSettings {
  slp::Algorithm algorithm = slp::Algorithm::kTrustRegion;
  /// Lines-of-indifference reset; unset: on for MAP/DAPA, off for TR.
  std::optional<bool> reset;
  double lambda = 2.0 / 3.0;         ///< DAPA contraction factor.
  double step_bound_T = 8.0;         ///< MAP start bound for every T, s.
  double step_bound_tau = 1.0;       ///< MAP start bound for every tau, s.
  /// Stop rule; unset: the paper's for MAP/DAPA, tolerance for TR.
  std::optional<slp::StopRule> stop;
  /// Row form; unset: ratio for every algorithm (`pathplan paper` sets the paper's).
  std::optional<slp::path::RowForm> row_form;
  bool restoration = false;          ///< MAP/DAPA Gauss-Newton restoration.
  bool first_lp_barrier = false;     ///< TR: first LP by barrier (crossover).
  /// TR: first LP from CLP's slack basis instead of the start point's
  /// active set (TrustRegionOptions::crash_first_lp, on by default).
  bool first_lp_slack_basis = false;
  /// TR: no window LPs for the first LP's basis on long paths
  /// (TrustRegionOptions::first_lp_windows, on by default).
  bool no_first_lp_windows = false;
  /// TR: no window LPs for the LPs after the first steps, which need many
  /// pivots (TrustRegionOptions::relinearized_window_pivot_fraction, on by
  /// default where the first LP's windows are).
  bool no_relinearized_lp_windows = false;
  /// TR: shrink the radius and solve a new LP after every rejected step,
  /// without first trying 1/2 and 1/4 of the LP step
  /// (TrustRegionOptions::backtrack_rejected_steps, on by default).
  bool no_backtracking = false;
  /// TR: the early Newton polish takes its active set from the slacks alone,
  /// not also from the last LP's active rows
  /// (TrustRegionOptions::polish_lp_active_rows, on by default).
  bool no_lp_active_polish = false;
  /// TR: no early polish every 8 iterations once the ET stops moving
  /// (TrustRegionOptions::polish_once_f_stops, on by default).
  bool no_stall_polish = false;
  /// TR: the early polish starts from the least-squares multipliers, not
  /// the last LP's row duals
  /// (TrustRegionOptions::polish_lp_multipliers, on by default).
  bool no_lp_polish_multipliers = false;
  /// TR: a blocked early polish is not finished on the corners that did not
  /// block it (TrustRegionOptions::partial_polish, on by default).
  bool no_partial_polish = false;
  /// No jumps of short segments off their slow branch, neither in the start
  /// nor after converging (PathProblem::set_branch_jumps(false);
  /// TrustRegionOptions::max_local_minimum_escapes = 0).
  bool no_branch_jumps = false;
  int max_iterations = 500;          ///< Iteration limit.
  double time_limit = kDefaultTimeLimit;  ///< Wall seconds.
  bool record_points = false;        ///< Keep every iterate in the history.
};

[[nodiscard]] bool ResetEnabled(const PlanSettings& s);
[[nodiscard]] slp::StopRule StopRuleOf(const PlanSettings& s);
[[nodiscard]] slp::path::RowForm RowFormOf(const PlanSettings& s);
/// "paper", "scaled" or "ratio".
[[nodiscard]] const char* RowFormName(slp::path::RowForm f);

/// Solver options for a path problem.
[[nodiscard]] slp::SolverOptions MakeOptions(const slp::path::PathProblem& problem,
                                             const PlanSettings& settings);

struct PlanOutcome {
  slp::SolveResult result;
  slp::path::Schedule schedule;  ///< From result.x (empty if no point).
  double total_time = 0.0;       ///< ET of the schedule.
  /// Independent check of the returned schedule (form-free relative
  /// violation of every bound and row); +inf if there is no schedule.
  double relative_violation = 0.0;
};

/// Builds the problem in the settings' row form and solves it.
[[nodiscard]] PlanOutcome Plan(const slp::path::PathSpec& spec, const PlanSettings& settings,
                               std::vector<slp::IterationObserver*> observers = {});

/// The `--output` JSON of `pathplan solve`; non-finite numbers become null.
[[nodiscard]] nlohmann::json ResultJson(const PlanOutcome& outcome, const PlanSettings& settings);

/// Parses "map" | "dapa" | "trust-region"; throws std::invalid_argument.
[[nodiscard]] slp::Algorithm ParseAlgorithm(const std::string& name);

/// A finite double or JSON null.
[[nodiscard]] nlohmann::json Number(double v);

// ---- the paper's reported numbers (Luh & Lin 1981, Tables 1-4) ----------
struct PaperScheme {
  std::string name;                 ///< "modified MAP", ...
  slp::Algorithm algorithm;
  bool reset;
  std::vector<double> et;           ///< ET per iteration k = 0.. (NaN = "-")
  std::vector<int> contractions;    ///< Per iteration 1.. (DAPA), else empty.
  int iterations;                   ///< Table 4.
  double final_et;                  ///< Table 4.
  double cdc6500_seconds;           ///< Table 4.
};
[[nodiscard]] const std::vector<PaperScheme>& PaperSchemes();
/// The paper's settings for one of its schemes.
[[nodiscard]] PlanSettings PaperSettings(const PaperScheme& scheme);

}  // namespace pathplan
