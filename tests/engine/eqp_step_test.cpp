// eqp_step_test.cpp — the trust region's second-order (EQP) step.
#include <gtest/gtest.h>

#include <cmath>

#include "eqp_step.h"
#include "nlp_model.h"
#include "slp/solver.h"
#include "test_problems.h"

namespace slp {
namespace {

using testing::SmallProblem;

SolverOptions Tr(bool second_order) {
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  o.termination.max_iterations = 500;
  o.trust_region.second_order = second_order;
  return o;
}

SmallProblem Rosenbrock() {
  SmallProblem p;
  p.n = 2;
  p.xl = {-10, -10};
  p.xu = {10, 10};
  p.x0 = {-1.2, 1.0};
  p.f = [](auto x) {
    return 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1 - x[0]) * (1 - x[0]);
  };
  p.df = [](auto x, auto d) {
    d[0] = -400 * x[0] * (x[1] - x[0] * x[0]) - 2 * (1 - x[0]);
    d[1] = 200 * (x[1] - x[0] * x[0]);
  };
  return p;
}

TEST(EqpStep, RosenbrockConvergesInFewIterations) {
  SmallProblem p = Rosenbrock();
  SolveResult r = Solve(p, Tr(true));
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_LT(r.iterations, 100);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 1.0, 1e-6);
  EXPECT_LE(r.objective, 1e-12);
  // Without it, first-order SLP is far from done after 500 iterations.
  SolveResult off = Solve(p, Tr(false));
  EXPECT_GT(off.iterations, r.iterations);
}

TEST(EqpStep, NonlinearObjectiveWithCurvedConstraint) {
  // min (x-2)^2 + (y-1)^2 s.t. x^2 + y^2 <= 1: optimum (2, 1)/sqrt5 on the
  // circle, not a vertex of any linearisation; f* = (sqrt5 - 1)^2.
  SmallProblem p;
  p.n = 2;
  p.xl = {-3, -3};
  p.xu = {3, 3};
  p.x0 = {-0.5, 0.5};
  p.f = [](auto x) { return (x[0] - 2) * (x[0] - 2) + (x[1] - 1) * (x[1] - 1); };
  p.df = [](auto x, auto d) { d[0] = 2 * (x[0] - 2); d[1] = 2 * (x[1] - 1); };
  p.g = {[](auto x) { return x[0] * x[0] + x[1] * x[1]; }};
  p.dg = {[](auto x, auto d) { d[0] = 2 * x[0]; d[1] = 2 * x[1]; }};
  p.gl = {-kInfinity};
  p.gu = {1.0};
  SolverOptions o = Tr(true);
  o.trust_region.second_order_nonlinear_rows = true;  // off by default
  // The EQP step's own effect: without the in-loop Newton polish and the
  // restoration of infeasible iterates (both on by default), which change
  // the first-order method's path and end its tail too.
  o.trust_region.early_polish = false;
  o.trust_region.restore_infeasible_iterates = false;
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.x[0], 2 / std::sqrt(5.0), 1e-7);
  EXPECT_NEAR(r.x[1], 1 / std::sqrt(5.0), 1e-7);
  const double fstar = (std::sqrt(5.0) - 1) * (std::sqrt(5.0) - 1);
  // Feasible means x^2 + y^2 <= 1 + 2e-9 (absolute + relative tolerance),
  // and the multiplier is sqrt5 - 1: f may sit up to 2.5e-9 below f*.
  EXPECT_NEAR(r.objective, fstar, 2.5e-9);
  EXPECT_TRUE(r.feasible);
  int second = 0;
  for (const IterationRecord& rec : r.history) second += rec.note == "second-order step";
  EXPECT_GT(second, 0);
  SolverOptions first_order = Tr(false);
  first_order.trust_region.early_polish = false;
  first_order.trust_region.restore_infeasible_iterates = false;
  SolveResult off = Solve(p, first_order);
  EXPECT_LE(r.iterations, off.iterations);
}

// min x^2 - y^2 + y^4 / 4 ... an indefinite Hessian at the start: at
// (0.5, 0.1) the y-curvature is -2 + 3 y^2 < 0. Minima at (0, +-sqrt2),
// f* = -1.
SmallProblem Indefinite() {
  SmallProblem p;
  p.n = 2;
  p.xl = {-5, -5};
  p.xu = {5, 5};
  p.x0 = {0.5, 0.1};
  p.f = [](auto x) { return x[0] * x[0] - x[1] * x[1] + 0.25 * std::pow(x[1], 4); };
  p.df = [](auto x, auto d) { d[0] = 2 * x[0]; d[1] = -2 * x[1] + std::pow(x[1], 3); };
  return p;
}

TEST(EqpStep, IndefiniteHessianIsShiftedToADescentStep) {
  SmallProblem p = Indefinite();
  internal::NlpModel model(p, FeasibilityTolerance{});
  ASSERT_TRUE(model.error().empty());
  internal::EvaluatedPoint x;
  x.x = model.StartPoint();
  ASSERT_TRUE(model.EvaluateValues(x) && model.EvaluateDerivatives(x));
  // An LP step to the corner of the box along -sign(grad f) (radius 1).
  const double r = 1.0;
  std::vector<double> lo = {x.x[0] - r, x.x[1] - r}, hi = {x.x[0] + r, x.x[1] + r};
  std::vector<double> lp_x = {x.x[0] - r, x.x[1] + r};
  std::vector<double> y;  // no rows
  internal::EqpStep step;
  ASSERT_TRUE(internal::ComputeEqpStep(model, x, lp_x, y, lo, hi, 1.0, 10.0, {}, &step))
      << step.why;
  EXPECT_GT(step.sigma, 0.0);  // the shift was needed
  EXPECT_GT(step.predicted, 0.0);
  ASSERT_EQ(step.x.size(), 2u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_GE(step.x[j], lo[j] - 1e-15);
    EXPECT_LE(step.x[j], hi[j] + 1e-15);
  }
  // A descent direction despite the negative curvature.
  EXPECT_LT(x.gradient[0] * (step.x[0] - x.x[0]) + x.gradient[1] * (step.x[1] - x.x[1]), 0.0);
  // And the full solve finds a minimiser, not the saddle at the origin.
  SolveResult res = Solve(p, Tr(true));
  EXPECT_EQ(res.status, SolveStatus::kConverged) << res.FullReport();
  EXPECT_NEAR(res.objective, -1.0, 1e-9);
  EXPECT_NEAR(std::abs(res.x[1]), std::sqrt(2.0), 1e-6);
}

TEST(EqpStep, OffReproducesTheFirstOrderIterates) {
  // Linear objective on the disk: with second_order off no iteration takes
  // a second-order step, and two runs agree exactly (the old path).
  SmallProblem p = testing::Disk();
  SolverOptions o = Tr(false);
  o.record_points = true;
  SolveResult a = Solve(p, o);
  SolveResult b = Solve(p, o);
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    EXPECT_EQ(a.history[k].x, b.history[k].x);
    EXPECT_NE(a.history[k].note, "second-order step");
  }
  EXPECT_EQ(a.status, SolveStatus::kConverged);
  EXPECT_NEAR(a.objective, -std::sqrt(2.0), 1e-7);
  // Off on a nonlinear objective: the first-order behaviour (many more
  // iterations on Rosenbrock than with the step).
  SolveResult off = Solve(Rosenbrock(), Tr(false));
  for (const IterationRecord& rec : off.history) EXPECT_NE(rec.note, "second-order step");
}

}  // namespace
}  // namespace slp
