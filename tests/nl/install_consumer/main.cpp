// Uses the installed slp package: solves a small inline problem and, if a
// .nl file is given, that model.
#include <cmath>
#include <cstdio>
#include <span>

#include "slp/derivatives.h"
#include "slp/nl/nl_problem.h"
#include "slp/solver.h"

namespace {
// min (x - 2)^2 s.t. x <= 1, values only (finite differences).
class Tiny final : public slp::Problem {
 public:
  int num_variables() const override { return 1; }
  int num_constraints() const override { return 1; }
  void variable_bounds(std::span<double> l, std::span<double> u) const override {
    l[0] = -10;
    u[0] = 10;
  }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override {
    l[0] = -slp::kInfinity;
    u[0] = 1;
  }
  slp::EvalStatus objective(std::span<const double> x, double& f) const override {
    f = (x[0] - 2) * (x[0] - 2);
    return slp::EvalStatus::kOk;
  }
  slp::EvalStatus objective_gradient(std::span<const double>, std::span<double>) const override {
    return slp::EvalStatus::kFailed;
  }
  slp::EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = x[0];
    return slp::EvalStatus::kOk;
  }
  slp::SparsityPattern jacobian_structure() const override { return {{0}, {0}}; }
  slp::EvalStatus jacobian_values(std::span<const double>, std::span<double>) const override {
    return slp::EvalStatus::kFailed;
  }
};
}  // namespace

int main(int argc, char** argv) {
  Tiny tiny;
  slp::FiniteDifferenceProblem problem(tiny);
  slp::SolveResult r = slp::Solve(problem, slp::SolverOptions{});
  std::printf("tiny: %s f=%g x=%g\n", slp::ToString(r.status), r.objective,
              r.x.empty() ? 0.0 : r.x[0]);
  if (!r.success() || std::abs(r.x[0] - 1.0) > 1e-6) return 1;
  if (argc > 1) {
    slp::nl::NlProblem nl(argv[1]);
    slp::SolveResult s = slp::Solve(nl, slp::SolverOptions{});
    std::printf("%s: %s f=%g\n", nl.name().c_str(), slp::ToString(s.status), s.objective);
    if (!s.success()) return 1;
  }
  return 0;
}
