// ipopt_path.h — Ipopt on the path NLP (built only when CMake finds Ipopt;
// SLP_BENCH_HAVE_IPOPT).
//
// The TNLP is PathProblem in the scaled row form: f, grad f, g and the
// Jacobian come from PathProblem itself, the Hessian of the Lagrangian from
// ScaledPathHessian. Same variables, column bounds (T_i >= max(D_i/K_v,
// theta_i/K_omega), tau_j >= 0), rows (g <= 0) and start point
// (PathProblem::start_point) as our solvers, so both solve the same feasible
// set from the same point. bound_relax_factor is 0, so Ipopt's bounds are
// never relaxed.
#pragma once

#include <vector>

#include "bench.h"
#include "slp/path/path_spec.h"

namespace pathbench {

struct IpoptOutcome {
  Measurement measurement;
  std::vector<double> x;
};

/// Solves with Ipopt (print_level 0). Wall time covers building the TNLP,
/// the application and the solve.
[[nodiscard]] IpoptOutcome SolveWithIpopt(const slp::path::PathSpec& spec,
                                          const SolveSettings& settings);

}  // namespace pathbench
