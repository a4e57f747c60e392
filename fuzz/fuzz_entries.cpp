#include "fuzz_entries.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "plan.h"
#include "slp/nl/nl_problem.h"
#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "slp/solver.h"

namespace slp_fuzz {
namespace {

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

}  // namespace

int FuzzPathJson(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  slp::path::PathSpec spec;
  try {
    spec = slp::path::ParsePathText(text, "fuzz");
  } catch (const slp::path::PathError&) {
    return 0;
  }
  try {
    slp::path::PathProblem problem(spec, slp::path::RowForm::kScaled);
    const slp::path::Schedule start = problem.FeasibleStart();
    (void)problem.MaxRelativeViolation(problem.FromSchedule(start));
  } catch (const slp::path::PathError&) {
    // A spec ParsePathText accepted but PathProblem refuses is a
    // contradiction: both run ValidatePathSpec.
    Fail("ParsePathText accepted a spec that PathProblem rejects");
  }
  if (spec.num_segments() > 64) return 0;
  pathplan::PlanSettings settings;
  settings.algorithm = slp::Algorithm::kTrustRegion;
  settings.max_iterations = 5;
  settings.time_limit = 1.0;
  const pathplan::PlanOutcome o = pathplan::Plan(spec, settings);
  if (o.result.feasible && !(o.relative_violation <= 1e-6))
    Fail("solve returned feasible=true but MaxRelativeViolation = " +
         std::to_string(o.relative_violation));
  return 0;
}

int FuzzNlFile(const std::uint8_t* data, std::size_t size) {
  static const std::string file =
      "/tmp/slp-fuzz-nl-" + std::to_string(static_cast<long>(getpid())) + ".nl";
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) Fail("cannot write " + file);
  }
  try {
    slp::nl::NlProblem problem(file);
    const int n = problem.num_variables();
    const int m = problem.num_constraints();
    if (n > 200 || m > 200) return 0;
    std::vector<double> x(n), xl(n), xu(n), gl(m), gu(m), grad(n), g(m);
    problem.variable_bounds(xl, xu);
    problem.constraint_bounds(gl, gu);
    (void)problem.start_point(x);
    const slp::SparsityPattern pattern = problem.jacobian_structure();
    for (std::size_t k = 0; k < pattern.size(); ++k)
      if (pattern.rows[k] < 0 || pattern.rows[k] >= m || pattern.cols[k] < 0 ||
          pattern.cols[k] >= n)
        Fail("Jacobian structure entry out of range");
    std::vector<double> values(pattern.size());
    double f = 0.0;
    (void)problem.objective(x, f);
    (void)problem.objective_gradient(x, grad);
    (void)problem.constraints(x, g);
    (void)problem.jacobian_values(x, values);
    slp::SolverOptions options;
    options.termination.max_iterations = 3;
    options.termination.time_limit = 1.0;
    const slp::SolveResult r = slp::Solve(problem, options);
    if (r.feasible && r.x.size() != static_cast<std::size_t>(n))
      Fail("feasible result without a point of size n");
  } catch (const slp::nl::NlError&) {
  }
  return 0;
}

}  // namespace slp_fuzz
