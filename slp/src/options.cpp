// options.cpp — names of enums and the one place options are validated.
#include <cmath>
#include <sstream>

#include "slp/solver.h"

namespace slp {

const char* ToString(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kMap: return "map";
    case Algorithm::kDapa: return "dapa";
    case Algorithm::kTrustRegion: return "trust-region";
  }
  return "unknown";
}

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kStalled: return "stalled";
    case SolveStatus::kIterationLimit: return "iteration_limit";
    case SolveStatus::kTimeLimit: return "time_limit";
    case SolveStatus::kInfeasibleStart: return "infeasible_start";
    case SolveStatus::kInfeasibleProblem: return "infeasible_problem";
    case SolveStatus::kStepBoundsCollapsed: return "step_bounds_collapsed";
    case SolveStatus::kContractionLimit: return "contraction_limit";
    case SolveStatus::kLpFailure: return "lp_failure";
    case SolveStatus::kEvaluationFailure: return "evaluation_failure";
    case SolveStatus::kStoppedByObserver: return "stopped_by_observer";
    case SolveStatus::kInvalidProblem: return "invalid_problem";
    case SolveStatus::kInvalidOptions: return "invalid_options";
  }
  return "unknown";
}

namespace {

// Collects the first failed check as "field: reason".
class Checker {
 public:
  void Positive(const char* field, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) Fail(field, v, "must be positive and finite");
  }
  void NonNegative(const char* field, double v) {
    if (!(v >= 0.0) || std::isnan(v)) Fail(field, v, "must be >= 0");
  }
  void OpenUnit(const char* field, double v) {
    if (!(v > 0.0 && v < 1.0)) Fail(field, v, "must be in (0, 1)");
  }
  void AtLeastOne(const char* field, double v) {
    if (!(v >= 1.0) || !std::isfinite(v)) Fail(field, v, "must be >= 1 and finite");
  }
  void Require(bool ok, const std::string& message) {
    if (!ok && error_.empty()) error_ = message;
  }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  void Fail(const char* field, double v, const char* why) {
    if (!error_.empty()) return;
    std::ostringstream s;
    s << field << " = " << v << ": " << why;
    error_ = s.str();
  }
  std::string error_;
};

}  // namespace

std::string SolverOptions::Validate() const {
  Checker c;
  c.Positive("map.initial_step", map.initial_step);
  c.Require(map.initial_bounds.upper.size() == map.initial_bounds.lower.size(),
            "map.initial_bounds: upper and lower must have the same length");
  for (double v : map.initial_bounds.upper) c.Positive("map.initial_bounds.upper[]", v);
  for (double v : map.initial_bounds.lower) c.Positive("map.initial_bounds.lower[]", v);
  c.OpenUnit("map.shrink_factor", map.shrink_factor);
  c.AtLeastOne("map.growth_factor", map.growth_factor);
  c.AtLeastOne("map.max_growth", map.max_growth);
  c.Positive("map.min_step", map.min_step);
  c.OpenUnit("dapa.contraction_factor", dapa.contraction_factor);
  c.Require(dapa.max_contractions >= 1, "dapa.max_contractions must be >= 1");
  c.Positive("dapa.fallback_box", dapa.fallback_box);
  const auto& t = trust_region;
  c.Positive("trust_region.initial_radius", t.initial_radius);
  c.Positive("trust_region.max_radius", t.max_radius);
  c.Positive("trust_region.min_radius", t.min_radius);
  c.Require(t.min_radius <= t.initial_radius && t.initial_radius <= t.max_radius,
            "trust_region: need min_radius <= initial_radius <= max_radius");
  c.Require(t.max_local_minimum_escapes >= 0,
            "trust_region.max_local_minimum_escapes must be >= 0");
  c.Require(t.escape_settled_scale > 0.0 && t.escape_settled_scale <= 1.0,
            "trust_region.escape_settled_scale must be in (0, 1]");
  c.Require(t.escape_local_rings >= 0, "trust_region.escape_local_rings must be >= 0");
  c.Require(t.frozen_corner_rings >= 0, "trust_region.frozen_corner_rings must be >= 0");
  c.Require(t.first_lp_windows >= 0, "trust_region.first_lp_windows must be >= 0");
  c.Require(t.first_lp_window_margin >= 0, "trust_region.first_lp_window_margin must be >= 0");
  c.Require(t.relinearized_window_pivots >= 0,
            "trust_region.relinearized_window_pivots must be >= 0");
  c.Positive("trust_region.initial_penalty", t.initial_penalty);
  c.Positive("trust_region.max_penalty", t.max_penalty);
  c.Require(t.initial_penalty <= t.max_penalty,
            "trust_region: need initial_penalty <= max_penalty");
  c.NonNegative("trust_region.accept_ratio", t.accept_ratio);
  c.Require(t.accept_ratio < t.shrink_ratio && t.shrink_ratio < t.grow_ratio &&
                t.grow_ratio < 1.0,
            "trust_region: need accept_ratio < shrink_ratio < grow_ratio < 1");
  c.OpenUnit("trust_region.shrink_factor", t.shrink_factor);
  c.Require(t.grow_factor > 1.0 && std::isfinite(t.grow_factor),
            "trust_region.grow_factor must be > 1");
  c.OpenUnit("trust_region.steering_fraction", t.steering_fraction);
  c.OpenUnit("trust_region.open_bound_step_fraction", t.open_bound_step_fraction);
  c.Require(t.settled_scale > 0.0 && t.settled_scale <= 1.0,
            "trust_region.settled_scale must be in (0, 1]");
  c.Require(t.partial_polish_rings >= 0, "trust_region.partial_polish_rings must be >= 0");
  c.NonNegative("feasibility.absolute", feasibility.absolute);
  c.NonNegative("feasibility.relative", feasibility.relative);
  c.Require(feasibility.absolute + feasibility.relative > 0.0,
            "feasibility: absolute and relative tolerance cannot both be 0");
  c.Positive("termination.paper_percent", termination.paper_percent);
  c.Positive("termination.objective_tolerance", termination.objective_tolerance);
  c.Positive("termination.step_tolerance", termination.step_tolerance);
  c.Positive("termination.kkt_tolerance", termination.kkt_tolerance);
  c.Require(termination.max_iterations >= 0, "termination.max_iterations must be >= 0");
  c.Positive("termination.time_limit", termination.time_limit);
  c.NonNegative("objective_increase_tolerance", objective_increase_tolerance);
  for (const auto* o : observers) c.Require(o != nullptr, "observers: null observer");
  return c.error();
}

}  // namespace slp
