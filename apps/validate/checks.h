// checks.h — solve one path with one algorithm and check the answer
// independently of the solver.
//
// The checks, in order (the first that fails gives the failure kind):
//   - Plan() threw                                   -> kException
//   - no point of the right size, or result.feasible
//     false                                          -> kNoFeasibleSchedule
//   - a non-finite number in x, ET or the objective  -> kNonFinite
//   - any check below beyond 1e-9 relative           -> kLimitViolation, and
//     also kSuccessInfeasible when the status is kConverged
// with the checks
//   - PathProblem::MaxRelativeViolation of the returned point (every row and
//     bound of the model, form-free);
//   - our own recomputation from the spec alone, in long double: segment
//     velocities |p^i - p^{i-1}| / T_i <= K_v and theta_i / T_i <= K_omega,
//     blend accelerations |v^{j+1} - v^j| / (2 tau_j) <= K_a (angular
//     likewise), tau_j >= 0, tau_{i} <= T_i / K and tau_{i-1} <= T_i / K;
//   - slp::path::CheckLimits on the sampled trajectory (dt = ET / 400 plus
//     every breakpoint and the exact per-piece extremes). Its velocities
//     carry a rounding error of a few ulps of t times the acceleration
//     (t - blend start loses digits when a blend is short and ET long); the
//     velocity checks allow 1e-9 plus 8 eps ET max|a| / K_v (angular
//     likewise), and the report keeps the raw ratios;
//   - the final position against the last waypoint (1e-9 of the path's
//     size), and, when the rotations commute, the final orientation (1e-8 rad).
#pragma once

#include <array>
#include <optional>
#include <string>

#include "slp/path/path_problem.h"
#include "slp/path/path_spec.h"
#include "slp/solver.h"

namespace validate {

enum class FailureKind {
  kNone,
  kLimitViolation,
  kException,
  kSuccessInfeasible,
  kNonFinite,
  kNoFeasibleSchedule,
  kFinalPose,
  kSamplerRejected,  ///< Trajectory/CheckLimits refused the schedule.
};
inline constexpr int kNumFailureKinds = 8;
[[nodiscard]] const char* ToString(FailureKind kind);

inline constexpr double kRelativeTolerance = 1e-9;

struct CaseResult {
  FailureKind failure = FailureKind::kNone;
  bool also_success_infeasible = false;  ///< kLimitViolation with kConverged.
  std::string detail;                    ///< What failed, one line.
  slp::SolveStatus status = slp::SolveStatus::kInvalidProblem;
  /// Ratios to K_v, K_a, K_omega, K_alpha from CheckLimits.
  std::array<double, 4> sampled_ratio{};
  /// Rounding allowance of each sampled ratio (relative to the limit): the
  /// sampled check resolves a violation of 1e-9 only where it is below 1e-9.
  std::array<double, 4> sampled_allowance{};
  /// The same four from our own recomputation.
  std::array<double, 4> recomputed_ratio{};
  double model_violation = 0.0;        ///< MaxRelativeViolation.
  double final_position_error = 0.0;   ///< Relative to the path's size.
  double final_orientation_error = 0.0;  ///< rad.
  bool rotations_commute = false;
  double solve_seconds = 0.0;
  int iterations = 0;
  double objective = 0.0;  ///< ET of the returned schedule (s); 0 if none.
  std::string message;  ///< The solver's message.
};

struct CheckSettings {
  int max_iterations = 500;
  double time_limit = 60.0;
  /// Row form of the model; empty: pathplan's default (ratio).
  std::optional<slp::path::RowForm> row_form;
};

/// Solves `spec` with `algorithm` through pathplan::Plan (the code `pathplan
/// solve` runs) and checks the result. Never throws.
[[nodiscard]] CaseResult SolveAndCheck(const slp::path::PathSpec& spec, slp::Algorithm algorithm,
                                       const CheckSettings& settings = {});

/// The checks alone, for a schedule from anywhere (used by SolveAndCheck).
/// Fills the ratio fields and returns a one-line description of the first
/// problem found, or "" when everything holds.
[[nodiscard]] std::string CheckSchedule(const slp::path::PathSpec& spec,
                                        const slp::path::Schedule& schedule, CaseResult& out);

}  // namespace validate
