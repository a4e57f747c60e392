#include "checks.h"

#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

#include "plan.h"
#include "random_paths.h"
#include "slp/path/path_problem.h"
#include "slp/path/trajectory.h"

namespace validate {

const char* ToString(FailureKind kind) {
  switch (kind) {
    case FailureKind::kNone: return "none";
    case FailureKind::kLimitViolation: return "limit-violation";
    case FailureKind::kException: return "exception";
    case FailureKind::kSuccessInfeasible: return "success-infeasible";
    case FailureKind::kNonFinite: return "non-finite";
    case FailureKind::kNoFeasibleSchedule: return "no-feasible-schedule";
    case FailureKind::kFinalPose: return "final-pose";
    case FailureKind::kSamplerRejected: return "sampler-rejected";
  }
  return "?";
}

namespace {

using Vec = std::array<long double, 3>;

Vec Diff(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return {static_cast<long double>(a.x()) - b.x(), static_cast<long double>(a.y()) - b.y(),
          static_cast<long double>(a.z()) - b.z()};
}
long double Norm(const Vec& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/// value / limit, with "limit <= 0 means must be zero".
double Ratio(long double value, double limit) {
  if (limit > 0.0) return static_cast<double>(value / limit);
  return value == 0 ? 0.0 : INFINITY;
}

std::string Fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

std::string CheckSchedule(const slp::path::PathSpec& spec, const slp::path::Schedule& schedule,
                          CaseResult& out) {
  const int m = spec.num_segments();
  const auto& T = schedule.segment_times;
  const auto& tau = schedule.blend_half_times;
  if (static_cast<int>(T.size()) != m || static_cast<int>(tau.size()) != m + 1)
    return "schedule has the wrong size";
  for (double t : T)
    if (!std::isfinite(t)) return "non-finite segment time";
  for (double t : tau)
    if (!std::isfinite(t)) return "non-finite blend half-time";
  const double tol = kRelativeTolerance;
  const double K = spec.blend_ratio;
  std::string problem;
  int problems = 0;
  auto note = [&](const std::string& what) {  // the first three, "; "-separated
    if (++problems <= 3) problem += (problem.empty() ? "" : "; ") + what;
  };

  // ---- our own recomputation, from the spec alone -------------------------
  std::vector<Vec> v(m + 2, Vec{0, 0, 0}), w(m + 2, Vec{0, 0, 0});
  std::array<double, 4>& rr = out.recomputed_ratio;
  rr = {0, 0, 0, 0};
  for (int i = 1; i <= m; ++i) {
    const long double Ti = T[i - 1];
    if (!(Ti > 0)) {
      note("T" + std::to_string(i) + " <= 0");
      rr = {INFINITY, INFINITY, INFINITY, INFINITY};
      return problem;
    }
    const Vec d = Diff(spec.positions[i], spec.positions[i - 1]);
    for (int k = 0; k < 3; ++k) {
      v[i][k] = d[k] / Ti;
      w[i][k] = static_cast<long double>(spec.axes[i - 1][k]) * spec.angles[i - 1] / Ti;
    }
    rr[0] = std::max(rr[0], Ratio(Norm(v[i]), spec.limits.linear_velocity));
    rr[2] = std::max(rr[2], Ratio(Norm(w[i]), spec.limits.angular_velocity));
    // Blend ratio rows (19), (20): tau_{i-1}, tau_i <= T_i / K.
    const long double cap = Ti / K;
    if (tau[i] > cap * (1 + tol)) note("(19)[i=" + std::to_string(i) + "] tau_i > T_i/K");
    if (tau[i - 1] > cap * (1 + tol)) note("(20)[j=" + std::to_string(i - 1) + "] tau_j > T_{j+1}/K");
  }
  for (int j = 0; j <= m; ++j) {
    Vec dv, dw;
    for (int k = 0; k < 3; ++k) {
      dv[k] = v[j + 1][k] - v[j][k];
      dw[k] = w[j + 1][k] - w[j][k];
    }
    const long double t = tau[j];
    if (t < 0) note("tau" + std::to_string(j) + " < 0");
    const long double a = Norm(dv), alpha = Norm(dw);
    const long double lin = a == 0 ? 0.0L : (t > 0 ? a / (2 * t) : static_cast<long double>(INFINITY));
    const long double ang =
        alpha == 0 ? 0.0L : (t > 0 ? alpha / (2 * t) : static_cast<long double>(INFINITY));
    rr[1] = std::max(rr[1], Ratio(lin, spec.limits.linear_acceleration));
    rr[3] = std::max(rr[3], Ratio(ang, spec.limits.angular_acceleration));
  }
  static const char* kLimitName[4] = {"K_v", "K_a", "K_omega", "K_alpha"};
  for (int k = 0; k < 4; ++k)
    if (!(rr[k] <= 1 + tol)) note(std::string("recomputed ratio to ") + kLimitName[k] + " = " + Fmt(rr[k]));

  // ---- the model's own rows (form-free) -----------------------------------
  try {
    slp::path::PathProblem problem_model(spec);
    std::string where;
    out.model_violation =
        problem_model.MaxRelativeViolation(problem_model.FromSchedule(schedule), &where);
    if (!(out.model_violation <= tol))
      note("MaxRelativeViolation " + Fmt(out.model_violation) + " at " + where);
  } catch (const std::exception& e) {
    note(std::string("model check threw: ") + e.what());
  }

  // ---- the sampled trajectory ---------------------------------------------
  try {
    double et = tau.front() + tau.back();
    for (double t : T) et += t;
    // Trajectory integrates blend orientations in sub-steps of at most 2 ms
    // of absolute time, so a schedule of hours costs ~1e9 sub-steps (see
    // docs/reliability.md). Every ratio to a limit is invariant when time is
    // stretched by c and the limits by 1/c (velocities) and 1/c^2
    // (accelerations), so long schedules are checked at ET = 100 s.
    slp::path::PathSpec scaled_spec;
    slp::path::Schedule scaled_schedule;
    const slp::path::PathSpec* check_spec = &spec;
    const slp::path::Schedule* check_schedule = &schedule;
    double c_scale = 1.0;  // limits in check_spec are the spec's / c_scale^k
    if (et > 100.0) {
      const double c = 100.0 / et;
      c_scale = c;
      scaled_spec = spec;
      scaled_schedule = schedule;
      for (double& t : scaled_schedule.segment_times) t *= c;
      for (double& t : scaled_schedule.blend_half_times) t *= c;
      scaled_spec.limits.linear_velocity /= c;
      scaled_spec.limits.angular_velocity /= c;
      scaled_spec.limits.linear_acceleration /= c * c;
      scaled_spec.limits.angular_acceleration /= c * c;
      check_spec = &scaled_spec;
      check_schedule = &scaled_schedule;
      et = 100.0;
    }
    const slp::path::LimitReport rep =
        slp::path::CheckLimits(*check_spec, *check_schedule, et / 400.0);
    out.sampled_ratio = {rep.max_linear_velocity_ratio, rep.max_linear_acceleration_ratio,
                         rep.max_angular_velocity_ratio, rep.max_angular_acceleration_ratio};
    // Rounding allowance of the sampled velocities (see checks.h).
    const double eps = std::numeric_limits<double>::epsilon();
    // The sampler forms a blend's acceleration as (v_{j+1} - v_j) / (2 tau)
    // in double: at a nearly collinear corner the difference loses digits
    // (seen: sampled K_a ratio 1 + 1.9e-7 where the long-double
    // recomputation gives 1 + 1e-15). Its rounding error is at most a few
    // eps (|v_j| + |v_{j+1}|) / (2 tau K_a) of the limit; the recomputed
    // check above holds those blends to 1e-9.
    double acc_allowance[2] = {0.0, 0.0};
    {
      const auto& T = check_schedule->segment_times;
      const auto& tau = check_schedule->blend_half_times;
      const auto speed = [&](int i, bool angular) {  // segment i = 1..m, 0 outside
        if (i < 1 || i > m) return 0.0;
        const double d = angular ? std::abs(spec.angles[i - 1])
                                 : (spec.positions[i] - spec.positions[i - 1]).norm();
        return d / T[i - 1];
      };
      for (int j = 0; j <= m; ++j) {
        if (!(tau[j] > 0.0)) continue;
        for (int a = 0; a < 2; ++a) {
          const double limit = a == 0 ? check_spec->limits.linear_acceleration
                                      : check_spec->limits.angular_acceleration;
          const double bound =
              8 * eps * (speed(j, a == 1) + speed(j + 1, a == 1)) / (2.0 * tau[j] * limit);
          acc_allowance[a] = std::max(acc_allowance[a], bound);
        }
      }
    }
    const double allowance[4] = {
        8 * eps * rep.duration * rep.max_linear_acceleration / spec.limits.linear_velocity * c_scale,
        acc_allowance[0],
        8 * eps * rep.duration * rep.max_angular_acceleration / spec.limits.angular_velocity * c_scale,
        acc_allowance[1]};
    for (int k = 0; k < 4; ++k) out.sampled_allowance[k] = allowance[k];
    for (int k = 0; k < 4; ++k)
      if (!(out.sampled_ratio[k] <= 1 + tol + allowance[k]))
        note(std::string("sampled ratio to ") + kLimitName[k] + " = " + Fmt(out.sampled_ratio[k]));
    double size = 0.0;
    for (const auto& p : spec.positions) size = std::max(size, p.cwiseAbs().maxCoeff());
    for (int i = 1; i <= m; ++i) size = std::max(size, (spec.positions[i] - spec.positions[i - 1]).norm());
    out.final_position_error = rep.final_position_error / std::max(size, 1e-300);
    out.final_orientation_error = rep.final_orientation_error_rad;
    out.rotations_commute = RotationsCommute(spec);
    if (!(out.final_position_error <= 1e-9))
      note("final position error " + Fmt(rep.final_position_error));
    if (out.rotations_commute && !(out.final_orientation_error <= 1e-8))
      note("final orientation error " + Fmt(out.final_orientation_error) +
           " rad although the rotations commute");
  } catch (const std::exception& e) {
    note(std::string("sampler rejected the schedule: ") + e.what());
  }
  return problem;
}

CaseResult SolveAndCheck(const slp::path::PathSpec& spec, slp::Algorithm algorithm,
                         const CheckSettings& settings) {
  CaseResult out;
  pathplan::PlanOutcome o;
  try {
    pathplan::PlanSettings s;
    s.algorithm = algorithm;
    s.max_iterations = settings.max_iterations;
    s.row_form = settings.row_form;
    s.time_limit = settings.time_limit;
    o = pathplan::Plan(spec, s);
  } catch (const std::exception& e) {
    out.failure = FailureKind::kException;
    out.detail = std::string("Plan threw: ") + e.what();
    return out;
  } catch (...) {
    out.failure = FailureKind::kException;
    out.detail = "Plan threw a non-std exception";
    return out;
  }
  const slp::SolveResult& r = o.result;
  out.status = r.status;
  out.solve_seconds = r.solve_seconds;
  out.iterations = r.iterations;
  out.objective = r.objective;
  out.message = r.message;
  const int n = 2 * spec.num_segments() + 1;
  if (static_cast<int>(r.x.size()) != n || !r.feasible) {
    out.failure = FailureKind::kNoFeasibleSchedule;
    out.detail = std::string("status ") + slp::ToString(r.status) + ": " + r.message;
    return out;
  }
  for (double x : r.x)
    if (!std::isfinite(x)) {
      out.failure = FailureKind::kNonFinite;
      out.detail = "non-finite entry in x";
      return out;
    }
  if (!std::isfinite(r.objective) || !std::isfinite(o.total_time) || !std::isfinite(r.max_violation)) {
    out.failure = FailureKind::kNonFinite;
    out.detail = "non-finite objective, ET or max_violation";
    return out;
  }
  const std::string problem = CheckSchedule(spec, o.schedule, out);
  if (!problem.empty()) {
    const bool pose = problem.rfind("final ", 0) == 0;
    const bool sampler = problem.rfind("sampler ", 0) == 0;
    out.failure = pose      ? FailureKind::kFinalPose
                  : sampler ? FailureKind::kSamplerRejected
                            : FailureKind::kLimitViolation;
    out.also_success_infeasible = !pose && !sampler && r.status == slp::SolveStatus::kConverged;
    out.detail = problem + " (status " + slp::ToString(r.status) + ")";
  }
  return out;
}

}  // namespace validate
