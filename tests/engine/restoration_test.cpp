// Tests of slp::internal::RestoreFeasibility (Gauss-Newton restoration).
#include "restoration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "nlp_model.h"
#include "slp/problem.h"
#include "slp/solver.h"

namespace {

using slp::EvalStatus;
using slp::kInfinity;
using slp::internal::EvaluatedPoint;
using slp::internal::NlpModel;
using slp::internal::RestorationOptions;
using slp::internal::RestoreFeasibility;

using Vec = std::vector<double>;
using VecFn = std::function<void(std::span<const double>, std::span<double>)>;

/// Two variables, rows given as lambdas; every row is dense in (x0, x1).
class RowsProblem : public slp::Problem {
 public:
  int m = 0;
  Vec xl = {-kInfinity, -kInfinity}, xu = {kInfinity, kInfinity}, gl, gu;
  VecFn cons, jac;  // jac writes 2 values per row (d/dx0, d/dx1)
  mutable int evaluations = 0;

  int num_variables() const override { return 2; }
  int num_constraints() const override { return m; }
  void variable_bounds(std::span<double> l, std::span<double> u) const override {
    std::copy(xl.begin(), xl.end(), l.begin());
    std::copy(xu.begin(), xu.end(), u.begin());
  }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override {
    std::copy(gl.begin(), gl.end(), l.begin());
    std::copy(gu.begin(), gu.end(), u.begin());
  }
  EvalStatus objective(std::span<const double> x, double& v) const override {
    v = x[0] + x[1];
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double>,
                                std::span<double> g) const override {
    g[0] = g[1] = 1.0;
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    ++evaluations;
    cons(x, g);
    return EvalStatus::kOk;
  }
  slp::SparsityPattern jacobian_structure() const override {
    slp::SparsityPattern p;
    for (int i = 0; i < m; ++i) {
      p.rows.insert(p.rows.end(), {i, i});
      p.cols.insert(p.cols.end(), {0, 1});
    }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x,
                             std::span<double> v) const override {
    jac(x, v);
    return EvalStatus::kOk;
  }
};

void Circle(std::span<const double> x, std::span<double> g) { g[0] = x[0] * x[0] + x[1] * x[1]; }
void CircleJac(std::span<const double> x, std::span<double> v) {
  v[0] = 2 * x[0];
  v[1] = 2 * x[1];
}

/// x0^2 + x1^2 with bounds [lo, up].
RowsProblem CircleProblem(double lo, double up) {
  RowsProblem p;
  p.m = 1;
  p.gl = {lo};
  p.gu = {up};
  p.cons = Circle;
  p.jac = CircleJac;
  return p;
}

EvaluatedPoint Values(const NlpModel& model, Vec x) {
  EvaluatedPoint p;
  p.x = std::move(x);
  EXPECT_TRUE(model.EvaluateValues(p));
  return p;
}

double Dist(const Vec& a, const Vec& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

TEST(Restoration, SlightlyOutsideDiscLandsFeasibleAndNear) {
  RowsProblem prob = CircleProblem(-kInfinity, 1.0);
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const Vec x0 = {0.8, 0.61};  // g = 1.0121
  EvaluatedPoint trial = Values(model, x0);
  ASSERT_FALSE(model.IsFeasible(trial));
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_TRUE(model.IsFeasible(trial));
  EXPECT_TRUE(trial.has_values);
  EXPECT_NEAR(trial.g[0], 1.0, 1e-8);
  // The minimum-norm step is radial: close to the projection onto the circle.
  const double r = std::hypot(x0[0], x0[1]);
  const Vec proj = {x0[0] / r, x0[1] / r};
  EXPECT_LT(Dist(trial.x, proj), 1e-6);
  EXPECT_LT(Dist(trial.x, x0), 0.01);
}

TEST(Restoration, EqualityRow) {
  RowsProblem prob = CircleProblem(1.0, 1.0);
  NlpModel model(prob, {});
  // Restoration stops at the first point within the model's tolerance
  // (1e-9 + 1e-9 * max(1, |bound|) = 2e-9 here), not at the exact bound.
  EvaluatedPoint trial = Values(model, {1.001, 0.002});
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_NEAR(trial.g[0], 1.0, 2e-9);
  // From inside as well.
  trial = Values(model, {0.6, 0.79});
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_NEAR(trial.g[0], 1.0, 2e-9);
}

TEST(Restoration, FarInfeasiblePointIsRefused) {
  RowsProblem prob = CircleProblem(-kInfinity, 1.0);
  NlpModel model(prob, {});
  const Vec x0 = {3.0, 3.0};  // violation 17
  EvaluatedPoint trial = Values(model, x0);
  const int before = prob.evaluations;
  EXPECT_FALSE(RestoreFeasibility(model, trial, {}));
  EXPECT_EQ(trial.x, x0);
  EXPECT_EQ(trial.g[0], 18.0);
  EXPECT_TRUE(trial.has_values);
  EXPECT_EQ(prob.evaluations, before);  // refused without evaluating
  // A looser limit lets Gauss-Newton try (and it gets there in 8 steps).
  RestorationOptions loose;
  loose.max_violation = 10.0;
  loose.max_steps = 8;
  EXPECT_TRUE(RestoreFeasibility(model, trial, loose));
  EXPECT_TRUE(model.IsFeasible(trial));
}

TEST(Restoration, NothingViolatedOrTooManyRows) {
  RowsProblem prob = CircleProblem(-kInfinity, 1.0);
  NlpModel model(prob, {});
  EvaluatedPoint feasible = Values(model, {0.1, 0.1});
  EXPECT_FALSE(RestoreFeasibility(model, feasible, {}));
  EXPECT_EQ(feasible.x, (Vec{0.1, 0.1}));

  RestorationOptions none;
  none.max_rows = 0;
  EvaluatedPoint trial = Values(model, {0.8, 0.61});
  EXPECT_FALSE(RestoreFeasibility(model, trial, none));
  EXPECT_EQ(trial.x, (Vec{0.8, 0.61}));
}

TEST(Restoration, ColumnAtBoundIsKeptFixed) {
  // Outside of the unit disc (g >= 1) with x0 <= 0.5: from (0.5, 0.85) the
  // minimum-norm step would push x0 above 0.5; x0 is fixed and x1 moves.
  RowsProblem prob = CircleProblem(1.0, kInfinity);
  prob.xl = {0.0, -kInfinity};
  prob.xu = {0.5, kInfinity};
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.5, 0.85});  // g = 0.9725
  RestorationOptions options;
  options.max_violation = 0.05;
  ASSERT_TRUE(RestoreFeasibility(model, trial, options));
  EXPECT_TRUE(model.IsFeasible(trial));
  EXPECT_EQ(trial.x[0], 0.5);
  // One linearised step on the convex row overshoots outward by O(d^2).
  EXPECT_GE(trial.x[1], std::sqrt(0.75) - 1e-9);
  EXPECT_NEAR(trial.x[1], std::sqrt(0.75), 1e-3);
}

TEST(Restoration, StepCrossingABoundIsCutAtIt) {
  // Same row, x0 <= 0.45 and start (0.44, 0.86): the step would carry x0 past
  // 0.45, so it stops there and x1 makes up the rest.
  RowsProblem prob = CircleProblem(1.0, kInfinity);
  prob.xu = {0.45, kInfinity};
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.44, 0.86});  // g = 0.9332
  RestorationOptions options;
  options.max_violation = 0.05;
  ASSERT_TRUE(RestoreFeasibility(model, trial, options));
  EXPECT_TRUE(model.IsFeasible(trial));
  EXPECT_LE(trial.x[0], 0.45);
  EXPECT_GE(trial.g[0], 1.0 - 1e-8);
}

TEST(Restoration, TwoViolatedRows) {
  // Disc x0^2 + x1^2 <= 1 and the line x0 - x1 = 0, both violated.
  RowsProblem prob;
  prob.m = 2;
  prob.gl = {-kInfinity, 0.0};
  prob.gu = {1.0, 0.0};
  prob.cons = [](std::span<const double> x, std::span<double> g) {
    g[0] = x[0] * x[0] + x[1] * x[1];
    g[1] = x[0] - x[1];
  };
  prob.jac = [](std::span<const double> x, std::span<double> v) {
    v[0] = 2 * x[0];
    v[1] = 2 * x[1];
    v[2] = 1.0;
    v[3] = -1.0;
  };
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.71, 0.705});
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_TRUE(model.IsFeasible(trial));
  EXPECT_NEAR(trial.x[0], trial.x[1], 1e-9);
  EXPECT_LE(trial.g[0], 1.0 + 1e-8);
}

TEST(Restoration, ZeroGradientFailsAndLeavesTrial) {
  // x0^2 + x1^2 >= 1e-3 at the origin: the row's gradient vanishes.
  RowsProblem prob = CircleProblem(1e-3, kInfinity);
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.0, 0.0});
  EXPECT_FALSE(RestoreFeasibility(model, trial, {}));
  EXPECT_EQ(trial.x, (Vec{0.0, 0.0}));
  EXPECT_EQ(trial.g[0], 0.0);
  EXPECT_TRUE(trial.has_values);
}

TEST(Restoration, DuplicateRowsAreRankDeficientButFine) {
  RowsProblem prob;
  prob.m = 2;
  prob.gl = {-kInfinity, -kInfinity};
  prob.gu = {1.0, 1.0};
  prob.cons = [](std::span<const double> x, std::span<double> g) {
    g[0] = g[1] = x[0] * x[0] + x[1] * x[1];
  };
  prob.jac = [](std::span<const double> x, std::span<double> v) {
    v[0] = v[2] = 2 * x[0];
    v[1] = v[3] = 2 * x[1];
  };
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.8, 0.61});
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_TRUE(model.IsFeasible(trial));
}

TEST(Restoration, DerivativesPresentAreReused) {
  RowsProblem prob = CircleProblem(-kInfinity, 1.0);
  NlpModel model(prob, {});
  EvaluatedPoint trial = Values(model, {0.8, 0.61});
  ASSERT_TRUE(model.EvaluateDerivatives(trial));
  ASSERT_TRUE(RestoreFeasibility(model, trial, {}));
  EXPECT_TRUE(model.IsFeasible(trial));
  EXPECT_FALSE(trial.has_derivatives);
}

}  // namespace

namespace {

// Row 0: x0 - x1 <= 0, tight at x0 = x1 = 0.999; row 1: x0 >= 1, violated.
// The minimum-norm step onto row 1 alone is (1e-3, 0) and pushes row 0 out;
// holding row 0 (J_0 d = 0) gives (1e-3, 1e-3), feasible in one step.
TEST(Restoration, HoldingTightRowsKeepsThemFeasible) {
  RowsProblem prob;
  prob.m = 2;
  prob.gl = {-kInfinity, 1.0};
  prob.gu = {0.0, kInfinity};
  prob.cons = [](std::span<const double> x, std::span<double> g) {
    g[0] = x[0] - x[1];
    g[1] = x[0];
  };
  prob.jac = [](std::span<const double>, std::span<double> v) {
    v[0] = 1.0;
    v[1] = -1.0;
    v[2] = 1.0;
    v[3] = 0.0;
  };
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  RestorationOptions one_step;
  one_step.max_steps = 1;
  EvaluatedPoint plain = Values(model, {0.999, 0.999});
  EXPECT_FALSE(RestoreFeasibility(model, plain, one_step));
  RestorationOptions hold = one_step;
  hold.hold_active_rows = true;
  EvaluatedPoint held = Values(model, {0.999, 0.999});
  ASSERT_TRUE(RestoreFeasibility(model, held, hold));
  EXPECT_TRUE(model.IsFeasible(held));
  EXPECT_NEAR(held.x[0], 1.0, 1e-12);
  EXPECT_NEAR(held.x[1], 1.0, 1e-12);
}

}  // namespace
