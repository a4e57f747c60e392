// plan.cpp — settings, one solve of a path, JSON, the paper's numbers.
#include "plan.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace pathplan {

using slp::Algorithm;

bool ResetEnabled(const PlanSettings& s) {
  return s.reset.value_or(s.algorithm != Algorithm::kTrustRegion);
}

slp::StopRule StopRuleOf(const PlanSettings& s) {
  return s.stop.value_or(s.algorithm == Algorithm::kTrustRegion ? slp::StopRule::kTolerance
                                                                : slp::StopRule::kPaper);
}

slp::path::RowForm RowFormOf(const PlanSettings& s) {
  return s.row_form.value_or(slp::path::RowForm::kRatio);
}

slp::SolverOptions MakeOptions(const slp::path::PathProblem& problem, const PlanSettings& s) {
  slp::SolverOptions o;
  o.algorithm = s.algorithm;
  o.use_reset = ResetEnabled(s);
  o.trust_region.use_reset = o.use_reset && s.algorithm == Algorithm::kTrustRegion;
  o.dapa.contraction_factor = s.lambda;
  o.restoration = s.restoration;
  if (s.first_lp_barrier) o.trust_region.first_lp_algorithm = slp::LpAlgorithm::kBarrier;
  o.termination.rule = StopRuleOf(s);
  o.termination.max_iterations = s.max_iterations;
  o.termination.time_limit = s.time_limit;
  o.termination.kkt_tolerance = 1e-8;
  o.record_points = s.record_points;
  // The paper's strict test: every row holds to 1e-9 in its own units. In
  // the scaled and ratio forms the rows are relative limits; the engine
  // works to 0.9e-9 there so that an independent recomputation of a limit
  // (other rounding) cannot find it beyond 1e-9 (seen once in 35 000
  // validation paths: MAP at 1e-9 + 4e-17 on (39)).
  o.feasibility.absolute = problem.row_form() == slp::path::RowForm::kPaper ? 1e-9 : 0.9e-9;
  o.feasibility.relative = 0.0;
  // MAP's per-variable step bounds, for MAP only: two doubles per variable
  // held through the solve (3.2 MB at 1e5 segments). Invalid ones still go
  // in, whatever the algorithm, so that the options check reports them.
  const bool bounds_valid = s.step_bound_T > 0.0 && s.step_bound_tau > 0.0 &&
                            std::isfinite(s.step_bound_T) && std::isfinite(s.step_bound_tau);
  if (s.algorithm == Algorithm::kMap || !bounds_valid) {
    const int m = problem.num_segments();
    o.map.initial_bounds.upper.assign(2 * m + 1, s.step_bound_tau);
    o.map.initial_bounds.lower.assign(2 * m + 1, s.step_bound_tau);
    for (int i = 1; i <= m; ++i) {
      o.map.initial_bounds.upper[problem.segment_time_index(i)] = s.step_bound_T;
      o.map.initial_bounds.lower[problem.segment_time_index(i)] = s.step_bound_T;
    }
  }
  o.map.halving = slp::HalvingPolicy::kViolatedRows;
  // Trust region: times are seconds; start with a box of a second.
  o.trust_region.initial_radius = 1.0;
  // Per-variable box scales: near the optimum of a long path hundreds of
  // segment times zig-zag at the edge of one common box, which holds every
  // other variable to the same small step (docs/benchmarks.md, fifth
  // session: 1e4 segments, seeds 1-3, in 61-67 iterations; seed 1 took
  // 338 without the scales).
  o.trust_region.adaptive_scaling = true;
  // The first LP starts from the start point's active set: FeasibleStart
  // leaves every blend near its acceleration limit and every tau on its
  // shorter segment's T/K, so the guess is close to the LP's optimal basis
  // (the cold LP took a third of the slack start's pivots from 1e3 to 1e5
  // segments; docs/benchmarks.md, eighth session).
  o.trust_region.crash_first_lp = !s.first_lp_slack_basis;
  // On a long path the first LP starts from window LPs' bases (the 1e5
  // seed-6 path: its first LP 5.2 s -> 2.4 s, windows included; whole
  // solves in docs/benchmarks.md, twenty-fifth session). Paths of fewer
  // than two windows (4000 segments) are unaffected.
  if (!s.first_lp_slack_basis && !s.no_first_lp_windows) o.trust_region.first_lp_windows = 4000;
  // And so do the LPs after the first steps while they need many pivots
  // (at 1e5 segments the early ones take 10 000-30 000, at 85 us each in
  // CLP's primal; 8000 is where the windows began to pay there). The 1e5
  // seeds 1-8: 336.3 -> 295.7 s; 1e4 no LP that large, 3e4 neutral
  // (docs/benchmarks.md, twenty-sixth session).
  if (o.trust_region.first_lp_windows > 0 && !s.no_relinearized_lp_windows)
    o.trust_region.relinearized_window_pivots = 8000;
  o.trust_region.backtrack_rejected_steps = !s.no_backtracking;
  o.trust_region.polish_lp_active_rows = !s.no_lp_active_polish;
  o.trust_region.polish_once_f_stops = !s.no_stall_polish;
  o.trust_region.polish_lp_multipliers = !s.no_lp_polish_multipliers;
  o.trust_region.partial_polish = !s.no_partial_polish;
  if (s.no_branch_jumps) o.trust_region.max_local_minimum_escapes = 0;
  return o;
}

PlanOutcome Plan(const slp::path::PathSpec& spec, const PlanSettings& settings,
                 std::vector<slp::IterationObserver*> observers) {
  slp::path::PathProblem problem(spec, RowFormOf(settings));
  problem.set_branch_jumps(!settings.no_branch_jumps);
  slp::SolverOptions options = MakeOptions(problem, settings);
  options.observers = std::move(observers);
  PlanOutcome out;
  out.result = slp::Solve(problem, options);
  out.relative_violation = std::numeric_limits<double>::infinity();
  if (static_cast<int>(out.result.x.size()) == problem.num_variables()) {
    out.schedule = problem.ToSchedule(out.result.x);
    out.relative_violation = problem.MaxRelativeViolation(out.result.x);
    const auto& T = out.schedule.segment_times;
    const auto& tau = out.schedule.blend_half_times;
    out.total_time = tau.front() + tau.back();
    for (double t : T) out.total_time += t;
  }
  return out;
}

nlohmann::json Number(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

namespace {
nlohmann::json Numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(Number(x));
  return a;
}
}  // namespace

const char* RowFormName(slp::path::RowForm f) {
  switch (f) {
    case slp::path::RowForm::kPaper: return "paper";
    case slp::path::RowForm::kScaled: return "scaled";
    case slp::path::RowForm::kRatio: return "ratio";
  }
  return "?";
}

nlohmann::json ResultJson(const PlanOutcome& o, const PlanSettings& s) {
  const slp::SolveResult& r = o.result;
  nlohmann::json j;
  j["status"] = slp::ToString(r.status);
  j["message"] = r.message;
  j["algorithm"] = slp::ToString(r.algorithm);
  j["reset"] = ResetEnabled(s) ? "indifference" : "none";
  j["row_form"] = RowFormName(RowFormOf(s));
  j["stop"] = StopRuleOf(s) == slp::StopRule::kPaper ? "paper" : "tolerance";
  j["feasible"] = r.feasible;
  j["total_time"] = Number(o.total_time);
  j["segment_times"] = Numbers(o.schedule.segment_times);
  j["blend_half_times"] = Numbers(o.schedule.blend_half_times);
  j["iterations"] = r.iterations;
  j["lp_solves"] = r.lp_solves;
  j["max_violation"] = Number(r.max_violation);
  j["max_relative_violation"] = Number(o.relative_violation);
  j["solve_seconds"] = Number(r.solve_seconds);
  // Of which (disjoint): the LP backend, problem evaluations, KKT work.
  j["lp_seconds"] = Number(r.lp_seconds);
  j["evaluation_seconds"] = Number(r.evaluation_seconds);
  j["kkt_seconds"] = Number(r.kkt_seconds);
  j["kkt"] = {{"stationarity", Number(r.kkt.stationarity)},
              {"complementarity", Number(r.kkt.complementarity)},
              {"feasibility", Number(r.kkt.feasibility)},
              {"multipliers", r.kkt.multiplier_source}};
  nlohmann::json history = nlohmann::json::array();
  for (const auto& h : r.history) {
    nlohmann::json e;
    e["iteration"] = h.iteration;
    e["total_time"] = Number(h.objective);
    e["total_time_after_reset"] = Number(h.objective_after_reset);
    e["contractions"] = h.contractions;
    e["feasible"] = h.feasible;
    e["accepted"] = h.accepted;
    e["reset"] = h.reset_applied;
    e["max_violation"] = Number(h.max_violation);
    e["step"] = Number(h.step_norm);
    e["lp_solves"] = h.lp_solves;
    e["lp_iterations"] = h.lp_iterations;
    e["seconds"] = Number(h.seconds);  // wall time since the solve began
    if (r.algorithm == Algorithm::kMap) e["max_step_bound"] = Number(h.max_step_bound);
    if (r.algorithm == Algorithm::kTrustRegion) {
      e["radius"] = Number(h.max_step_bound);
      e["penalty"] = Number(h.penalty);
      e["phase1"] = h.phase1;
    }
    if (!h.note.empty()) e["note"] = h.note;
    history.push_back(std::move(e));
  }
  j["history"] = std::move(history);
  return j;
}

Algorithm ParseAlgorithm(const std::string& name) {
  if (name == "map") return Algorithm::kMap;
  if (name == "dapa") return Algorithm::kDapa;
  if (name == "trust-region" || name == "tr") return Algorithm::kTrustRegion;
  throw std::invalid_argument("unknown algorithm '" + name + "' (map, dapa, trust-region)");
}

const std::vector<PaperScheme>& PaperSchemes() {
  constexpr double kDash = std::numeric_limits<double>::quiet_NaN();
  static const std::vector<PaperScheme> schemes = {
      {"modified MAP (Table 1)", Algorithm::kMap, true,
       {42, 26.495, 22.832, 20.254, 18.703, kDash, kDash, kDash, kDash, 18.085, kDash, 17.991, 17.985},
       {}, 12, 17.985, 9.925},
      {"DAPA, no reset (Table 2)", Algorithm::kDapa, false,
       {42, 26.495, 22.666, 21.540, 20.598, 20.258, 19.950, 19.895, 19.859, 19.835},
       {0, 0, 2, 2, 4, 4, 8, 9, 10}, 9, 19.835, 6.554},
      {"DAPA with reset (Table 3)", Algorithm::kDapa, true,
       {42, 26.495, 22.832, 20.254, 18.703, 18.627, 18.556, 18.543},
       {0, 0, 0, 0, 2, 2, 4}, 7, 18.543, 5.114},
  };
  return schemes;
}

PlanSettings PaperSettings(const PaperScheme& scheme) {
  PlanSettings s;
  s.algorithm = scheme.algorithm;
  s.reset = scheme.reset;
  s.lambda = 2.0 / 3.0;
  s.step_bound_T = 8.0;
  s.step_bound_tau = 1.0;
  s.stop = slp::StopRule::kPaper;
  s.row_form = slp::path::RowForm::kPaper;
  return s;
}

}  // namespace pathplan
