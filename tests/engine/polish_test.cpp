// Tests of slp::internal::PolishKkt: Newton's method on the active set's KKT
// system with a finite-difference Hessian of the Lagrangian.
#include "polish.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "kkt.h"
#include "nlp_model.h"
#include "slp/problem.h"
#include "slp/solver.h"

namespace {

using slp::EvalStatus;
using slp::kInfinity;
using slp::internal::ComputeKkt;
using slp::internal::EvaluatedPoint;
using slp::internal::KktEstimate;
using slp::internal::NlpModel;
using slp::internal::PolishKkt;
using slp::internal::PolishOptions;

using Vec = std::vector<double>;
using Fn = std::function<double(std::span<const double>)>;
using VecFn = std::function<void(std::span<const double>, std::span<double>)>;

/// A row: its columns, value and gradient (dense over its columns).
struct Row {
  std::vector<int> cols;
  Fn value;
  VecFn gradient;  ///< Writes one entry per column of `cols`.
  double lower = -kInfinity, upper = kInfinity;
  bool linear = false;
};

/// A Problem from lambdas with a sparse Jacobian (one block per row); counts
/// derivative evaluations. `fail_after` makes jacobian_values() throw a
/// non-std exception after that many calls (to test that nothing escapes).
class PolishProblem : public slp::Problem {
 public:
  int n = 0;
  Vec xl, xu;
  std::vector<Row> rows;
  Fn f;
  VecFn grad;
  bool linear_objective = false;
  mutable long derivative_calls = 0;
  long fail_after = -1;

  int num_variables() const override { return n; }
  int num_constraints() const override { return static_cast<int>(rows.size()); }
  void variable_bounds(std::span<double> l, std::span<double> u) const override {
    for (int j = 0; j < n; ++j) l[j] = xl[j], u[j] = xu[j];
  }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override {
    for (std::size_t i = 0; i < rows.size(); ++i) l[i] = rows[i].lower, u[i] = rows[i].upper;
  }
  bool constraint_is_linear(int i) const override { return rows[i].linear; }
  bool objective_is_linear() const override { return linear_objective; }
  EvalStatus objective(std::span<const double> x, double& v) const override {
    v = f(x);
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double> x, std::span<double> g) const override {
    grad(x, g);
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    for (std::size_t i = 0; i < rows.size(); ++i) g[i] = rows[i].value(x);
    return EvalStatus::kOk;
  }
  slp::SparsityPattern jacobian_structure() const override {
    slp::SparsityPattern p;
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (int c : rows[i].cols) {
        p.rows.push_back(static_cast<int>(i));
        p.cols.push_back(c);
      }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    if (fail_after >= 0 && derivative_calls >= fail_after) throw 42;  // not a std::exception
    ++derivative_calls;
    std::size_t k = 0;
    for (const Row& r : rows) {
      r.gradient(x, v.subspan(k, r.cols.size()));
      k += r.cols.size();
    }
    return EvalStatus::kOk;
  }
};

EvaluatedPoint At(const NlpModel& model, Vec x) {
  EvaluatedPoint p;
  p.x = std::move(x);
  EXPECT_TRUE(model.EvaluateValues(p));
  EXPECT_TRUE(model.EvaluateDerivatives(p));
  return p;
}

double Res(const KktEstimate& k) {
  return std::max(k.residuals.stationarity, k.residuals.complementarity);
}

constexpr double kActive = 1e-6;  // PolishOptions' default, used by the engine

/// Certificate of p as the engine computes it (least squares).
KktEstimate Certificate(const NlpModel& model, const EvaluatedPoint& p) {
  return ComputeKkt(model, p, {}, {}, kActive);
}

Row Hyperbola(int a, int b, double scale = 1.0) {  // scale * x_a * x_b >= scale
  Row r;
  r.cols = {a, b};
  r.value = [=](auto x) { return scale * x[a] * x[b]; };
  r.gradient = [=](auto x, auto g) {
    g[0] = scale * x[b];
    g[1] = scale * x[a];
  };
  r.lower = scale;
  return r;
}

/// x_col <= upper (linear).
Row UpperCap(int col, double upper) {
  Row cap;
  cap.cols = {col};
  cap.value = [=](auto x) { return x[col]; };
  cap.gradient = [](auto, auto g) { g[0] = 1.0; };
  cap.upper = upper;
  cap.linear = true;
  return cap;
}

/// x2 + 4 x3 >= 4.2 (linear): inactive at (3, 1/3) but in the way of the
/// Newton step that takes x2 below its bound 1.5 (the blocking corner of
/// the partial-polish tests).
Row BlockersLine() {
  Row line;
  line.cols = {2, 3};
  line.value = [](auto x) { return x[2] + 4.0 * x[3]; };
  line.gradient = [](auto, auto g) {
    g[0] = 1.0;
    g[1] = 4.0;
  };
  line.lower = 4.2;
  line.linear = true;
  return line;
}

/// min x + y  s.t.  x y >= 1, 0.1 <= x, y <= 10: optimum (1, 1), y = 1,
/// not a vertex of any linearisation.
PolishProblem HyperbolaProblem() {
  PolishProblem p;
  p.n = 2;
  p.xl = {0.1, 0.1};
  p.xu = {10, 10};
  p.linear_objective = true;
  p.f = [](auto x) { return x[0] + x[1]; };
  p.grad = [](auto, auto g) { g[0] = g[1] = 1.0; };
  p.rows = {Hyperbola(0, 1)};
  return p;
}

TEST(Polish, CurvedConstraintNonVertexOptimum) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  EvaluatedPoint x = At(model, {a, 1.0 / a});
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  EXPECT_GT(before.residuals.stationarity, 1e-5);
  const double f0 = x.f;
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  EXPECT_LT(after.residuals.complementarity, 1e-12);
  EXPECT_LE(after.residuals.feasibility, 1e-12);
  EXPECT_NEAR(after.y[0], 1.0, 1e-10);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LE(x.f, f0);
  EXPECT_TRUE(x.has_values && x.has_derivatives);
  // The returned point's data belong to its x.
  EvaluatedPoint check = At(model, x.x);
  EXPECT_EQ(check.f, x.f);
  EXPECT_EQ(check.g, x.g);
}

// min x^2 + 2y^2 + 3w^2 + x y  s.t.  x + y + w = 1 (linear), from a far
// feasible point: a quadratic, so Newton lands on the solution at once. The
// objective is nonlinear, so its Hessian is taken column by column.
TEST(Polish, EqualityConstrainedQuadratic) {
  PolishProblem prob;
  prob.n = 3;
  prob.xl.assign(3, -10.0);
  prob.xu.assign(3, 10.0);
  prob.f = [](auto x) { return x[0] * x[0] + 2 * x[1] * x[1] + 3 * x[2] * x[2] + x[0] * x[1]; };
  prob.grad = [](auto x, auto g) {
    g[0] = 2 * x[0] + x[1];
    g[1] = 4 * x[1] + x[0];
    g[2] = 6 * x[2];
  };
  Row r;
  r.cols = {0, 1, 2};
  r.value = [](auto x) { return x[0] + x[1] + x[2]; };
  r.gradient = [](auto, auto g) { g[0] = g[1] = g[2] = 1.0; };
  r.lower = r.upper = 1.0;
  r.linear = true;
  prob.rows = {r};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");

  // Exact solution: [Q -1; 1^T 0] [x; y] = [0; 1], Q = [[2,1,0],[1,4,0],[0,0,6]].
  Eigen::Matrix4d k;
  k << 2, 1, 0, -1, 1, 4, 0, -1, 0, 0, 6, -1, 1, 1, 1, 0;
  const Eigen::Vector4d sol = k.fullPivLu().solve(Eigen::Vector4d(0, 0, 0, 1));

  EvaluatedPoint x = At(model, {0.3, 0.3, 0.4});
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(x.x[j], sol[j], 1e-9);
  EXPECT_NEAR(after.y[0], sol[3], 1e-8);
  EXPECT_LT(after.residuals.stationarity, 1e-10);
  EXPECT_LE(after.residuals.feasibility, 1e-12);

  // With max_colors below the number of free columns the dense objective's
  // Hessian is not attempted.
  EvaluatedPoint y = At(model, {0.3, 0.3, 0.4});
  PolishOptions few;
  few.max_colors = 2;
  EXPECT_FALSE(PolishKkt(model, y, before, few, &after));
  EXPECT_EQ(y.x, (Vec{0.3, 0.3, 0.4}));
}

// min (x-2)^2 + (y-2)^2 + (w-2)^2  s.t.  x^2 + y^2 + w^2 <= 4, y <= 1:
// optimum (sqrt 1.5, 1, sqrt 1.5) with the row and y's upper bound active
// (both multipliers <= 0) and one degree of freedom left.
TEST(Polish, ActiveBound) {
  PolishProblem prob;
  prob.n = 3;
  prob.xl = {-5, -5, -5};
  prob.xu = {5, 1, 5};
  prob.f = [](auto x) {
    return (x[0] - 2) * (x[0] - 2) + (x[1] - 2) * (x[1] - 2) + (x[2] - 2) * (x[2] - 2);
  };
  prob.grad = [](auto x, auto g) {
    for (int j = 0; j < 3; ++j) g[j] = 2 * (x[j] - 2);
  };
  Row r;
  r.cols = {0, 1, 2};
  r.value = [](auto x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2]; };
  r.gradient = [](auto x, auto g) {
    for (int j = 0; j < 3; ++j) g[j] = 2 * x[j];
  };
  r.upper = 4.0;
  prob.rows = {r};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double s = std::sqrt(1.5);
  const double x0 = s + 1e-3, y0 = 1.0 - 1e-7;  // y within the active tolerance
  EvaluatedPoint x = At(model, {x0, y0, std::sqrt(4.0 - x0 * x0 - y0 * y0)});
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], s, 1e-12);
  EXPECT_EQ(x.x[1], 1.0);  // snapped onto its bound
  EXPECT_NEAR(x.x[2], s, 1e-12);
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  EXPECT_LT(after.residuals.complementarity, 1e-12);
  // grad f = y J + z: -2(2 - s) = 2 s y  =>  y = (s - 2)/s; z = -2 - 2y.
  const double yr = (s - 2) / s;
  EXPECT_NEAR(after.y[0], yr, 1e-10);
  EXPECT_NEAR(after.z[1], -2.0 - 2.0 * yr, 1e-10);
  EXPECT_LT(after.z[1], 0.0);
}

// The hyperbola with an extra column w that appears in no objective and only
// in an inactive (nonlinear) row: its KKT column is zero, the system singular.
TEST(Polish, DegenerateFreeVariable) {
  PolishProblem prob = HyperbolaProblem();
  prob.n = 3;
  prob.xl.push_back(0.0);
  prob.xu.push_back(5.0);
  Row r;
  r.cols = {0, 2};
  r.value = [](auto x) { return x[0] + x[2] * x[2]; };
  r.gradient = [](auto x, auto g) {
    g[0] = 1.0;
    g[1] = 2 * x[2];
  };
  r.upper = 10.0;
  prob.rows.push_back(r);
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  EvaluatedPoint x = At(model, {a, 1.0 / a, 2.5});
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_NEAR(x.x[2], 2.5, 1e-12);  // the free direction is not moved
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  EXPECT_EQ(after.y[1], 0.0);
}

// Two copies of the active row (one scaled): J_A has rank 1, the multipliers
// are not unique, the KKT matrix is singular but consistent.
TEST(Polish, DependentActiveRows) {
  PolishProblem prob = HyperbolaProblem();
  prob.rows.push_back(Hyperbola(0, 1, 2.0));
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  EvaluatedPoint x = At(model, {a, 1.0 / a});
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  EXPECT_NEAR(after.y[0] + 2.0 * after.y[1], 1.0, 1e-10);
}

// min (x-1)^2 + (y-2)^2  s.t.  x + y <= 2 (active), x^2 <= 0.2601 (x <= 0.51,
// inactive at the optimum (0.5, 1.5) but close to the start point).
TEST(Polish, RowStaysInactive) {
  PolishProblem prob;
  prob.n = 2;
  prob.xl = {-10, -10};
  prob.xu = {10, 10};
  prob.f = [](auto x) { return (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2); };
  prob.grad = [](auto x, auto g) {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 2);
  };
  Row lin;
  lin.cols = {0, 1};
  lin.value = [](auto x) { return x[0] + x[1]; };
  lin.gradient = [](auto, auto g) { g[0] = g[1] = 1.0; };
  lin.upper = 2.0;
  lin.linear = true;
  Row sq;
  sq.cols = {0};
  sq.value = [](auto x) { return x[0] * x[0]; };
  sq.gradient = [](auto x, auto g) { g[0] = 2 * x[0]; };
  sq.upper = 0.2601;
  prob.rows = {lin, sq};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  for (double x0 : {0.509, 0.45}) {
    EvaluatedPoint x = At(model, {x0, 2.0 - x0});
    const KktEstimate before = Certificate(model, x);
    KktEstimate after;
    ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after)) << x0;
    EXPECT_NEAR(x.x[0], 0.5, 1e-12);
    EXPECT_NEAR(x.x[1], 1.5, 1e-12);
    EXPECT_LT(x.g[1], 0.2601);
    EXPECT_EQ(after.y[1], 0.0);
    EXPECT_NEAR(after.y[0], -1.0, 1e-10);
    EXPECT_LT(after.residuals.stationarity, 1e-12);
  }
}

// At a KKT point (residual 0 or at rounding level) the polish either
// declines, leaving x as it was, or returns a point no worse and no further
// than rounding from it.
TEST(Polish, AlreadyKktPoint) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  for (double e : {0.0, 1e-15}) {
    EvaluatedPoint x = At(model, {1.0 + e, 1.0 / (1.0 + e)});
    const KktEstimate before = Certificate(model, x);
    ASSERT_LT(Res(before), 1e-14);
    const Vec x0 = x.x;
    const double f0 = x.f;
    KktEstimate after;
    if (PolishKkt(model, x, before, PolishOptions{}, &after)) {
      EXPECT_LT(Res(after), Res(before));
      EXPECT_LE(x.f, f0 + 1e-12 * (1.0 + std::abs(f0)));
      EXPECT_NEAR(x.x[0], 1.0, 1e-14);
      EXPECT_NEAR(x.x[1], 1.0, 1e-14);
    } else {
      EXPECT_EQ(x.x, x0);
    }
  }
  // A zero residual cannot be improved on.
  EvaluatedPoint x = At(model, {1.0, 1.0});
  KktEstimate zero = Certificate(model, x);
  zero.residuals.stationarity = zero.residuals.complementarity = 0.0;
  KktEstimate after;
  EXPECT_FALSE(PolishKkt(model, x, zero, PolishOptions{}, &after));
  EXPECT_EQ(x.x, (Vec{1.0, 1.0}));
}

// min -x - y  s.t.  x^2 + y^2 <= 1,  -2 <= x <= 2,  -2 <= y <= y_upper.
PolishProblem DiscProblem(double y_upper) {
  PolishProblem prob;
  prob.n = 2;
  prob.xl = {-2, -2};
  prob.xu = {2, y_upper};
  prob.linear_objective = true;
  prob.f = [](auto x) { return -x[0] - x[1]; };
  prob.grad = [](auto, auto g) { g[0] = g[1] = -1.0; };
  Row c;
  c.cols = {0, 1};
  c.value = [](auto x) { return x[0] * x[0] + x[1] * x[1]; };
  c.gradient = [](auto x, auto g) {
    g[0] = 2 * x[0];
    g[1] = 2 * x[1];
  };
  c.upper = 1.0;
  prob.rows = {c};
  return prob;
}

// min x + y  s.t.  x y >= 1 from (1.5, (1 + 1e-4) / 1.5): the row's slack
// (5e-5 relative) is beyond the active tolerance, so by the slack rule no
// row is active, nothing holds x and y, and the polish fails. The caller's
// LP held the row active (PolishOptions::lp_active_rows): with that hint
// Newton runs on {x y = 1} and ends at (1, 1). Hints that name no row are
// ignored.
TEST(Polish, RowTheLpHeldActiveJoinsTheActiveSet) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const EvaluatedPoint start = At(model, {1.5, (1.0 + 1e-4) / 1.5});
  ASSERT_TRUE(model.IsFeasible(start));
  ASSERT_GT(start.g[0] - 1.0, 2.0 * kActive * 2.0);  // outside the slack rule
  const KktEstimate before = Certificate(model, start);
  KktEstimate after;
  EvaluatedPoint plain = start;
  EXPECT_FALSE(PolishKkt(model, plain, before, PolishOptions{}, &after));
  PolishOptions no_row;
  no_row.lp_active_rows = {-1, 1, 7};
  EXPECT_FALSE(PolishKkt(model, plain, before, no_row, &after));
  EXPECT_EQ(plain.x, start.x);
  PolishOptions hinted;
  hinted.lp_active_rows = {0};
  EvaluatedPoint x = start;
  ASSERT_TRUE(PolishKkt(model, x, before, hinted, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_LT(x.f, start.f);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  EXPECT_NEAR(after.y[0], 1.0, 1e-10);
}

// min -x - y  s.t.  x^2 + y^2 <= 1, y <= 0.5 (linear). From (0.99, 0.141)
// on the circle the Newton step on {circle} heads for (0.707, 0.707) and
// crosses y <= 0.5: the polish adds that row to the active set and runs
// again, which ends at the optimum (sqrt(3)/2, 1/2) with both rows active.
TEST(Polish, BlockingRowJoinsTheActiveSet) {
  PolishProblem prob = DiscProblem(2.0);
  prob.rows.push_back(UpperCap(1, 0.5));
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  EvaluatedPoint x = At(model, {0.99, std::sqrt(1.0 - 0.99 * 0.99) - 1e-12});
  ASSERT_TRUE(model.IsFeasible(x));
  const EvaluatedPoint copy = x;
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_NEAR(x.x[1], 0.5, 1e-12);
  EXPECT_LT(x.f, copy.f);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LE(std::max(after.residuals.stationarity, after.residuals.complementarity), 1e-10);
  // Multipliers (L = f - y^T g): both rows at their upper bounds, y <= 0.
  ASSERT_EQ(after.y.size(), 2u);
  EXPECT_LT(after.y[0], 0.0);
  EXPECT_LT(after.y[1], 0.0);
}

// The same problem with the cap as a column bound (y <= 0.5): the blocking
// column is fixed at its bound and the polish ends at the same optimum.
TEST(Polish, BlockingColumnIsFixedAtItsBound) {
  PolishProblem prob = DiscProblem(0.5);
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  EvaluatedPoint x = At(model, {0.99, std::sqrt(1.0 - 0.99 * 0.99) - 1e-12});
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], std::sqrt(3.0) / 2.0, 1e-12);
  EXPECT_EQ(x.x[1], 0.5);
  EXPECT_LE(std::max(after.residuals.stationarity, after.residuals.complementarity), 1e-10);
}

// From an infeasible start (the circle row violated by 1e-7) with
// restore_violated_rows, the polish pulls the row onto its bound and ends
// feasible; without it the start is refused.
TEST(Polish, RestoresASlightlyViolatedRowWhenAsked) {
  PolishProblem prob = DiscProblem(2.0);
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double r = std::sqrt(1.0 + 1e-7);
  EvaluatedPoint x = At(model, {r * std::cos(0.7), r * std::sin(0.7)});
  ASSERT_FALSE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  EvaluatedPoint refused = x;
  EXPECT_FALSE(PolishKkt(model, refused, before, PolishOptions{}, &after));
  PolishOptions restore;
  restore.restore_violated_rows = true;
  ASSERT_TRUE(PolishKkt(model, x, before, restore, &after));
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_NEAR(x.x[0], std::sqrt(0.5), 1e-10);
  EXPECT_NEAR(x.x[1], std::sqrt(0.5), 1e-10);
}

// min (x-1)^2 + (y-1)^2  s.t.  x + y >= 2 - 1e-7: the row is within the
// active tolerance, but holding it active gives a negative multiplier; it is
// released and the retry reaches the unconstrained minimum (1, 1).
TEST(Polish, WrongSignedRowIsReleased) {
  PolishProblem prob;
  prob.n = 2;
  prob.xl = {-10, -10};
  prob.xu = {10, 10};
  prob.f = [](auto x) { return (x[0] - 1) * (x[0] - 1) + (x[1] - 1) * (x[1] - 1); };
  prob.grad = [](auto x, auto g) {
    g[0] = 2 * (x[0] - 1);
    g[1] = 2 * (x[1] - 1);
  };
  Row r;
  r.cols = {0, 1};
  r.value = [](auto x) { return x[0] + x[1]; };
  r.gradient = [](auto, auto g) { g[0] = g[1] = 1.0; };
  r.lower = 2.0 - 1e-7;
  r.linear = true;
  prob.rows = {r};
  NlpModel model(prob, {});
  EvaluatedPoint x = At(model, {1.0 + 1e-3, 1.0 - 1e-3 - 1e-7});
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_EQ(after.y[0], 0.0);
  EXPECT_LT(after.residuals.stationarity, 1e-12);
}

// min (x - 2)^2 + (y + 1)^2  s.t.  A: x >= 0,  B: x + y >= 0, from the
// vertex (0, 0) where both rows are active. There the multipliers are
// y_A = -6 (wrong) and y_B = 2; without A, Newton's method goes along B to
// (1.5, -1.5), where y_B = -1 is wrong in turn; without both, to the
// optimum (2, -1), where neither row is active. The polish keeps releasing
// the rows of the wrong sign while its runs converge (one release retry
// alone ended at (1.5, -1.5) and failed).
TEST(Polish, RowsOfTheWrongSignAreReleasedUntilTheSignsAreRight) {
  PolishProblem prob;
  prob.n = 2;
  prob.xl = {-10, -10};
  prob.xu = {10, 10};
  prob.f = [](auto x) { return (x[0] - 2) * (x[0] - 2) + (x[1] + 1) * (x[1] + 1); };
  prob.grad = [](auto x, auto g) {
    g[0] = 2 * (x[0] - 2);
    g[1] = 2 * (x[1] + 1);
  };
  Row a;
  a.cols = {0};
  a.value = [](auto x) { return x[0]; };
  a.gradient = [](auto, auto g) { g[0] = 1.0; };
  a.lower = 0.0;
  a.linear = true;
  Row b;
  b.cols = {0, 1};
  b.value = [](auto x) { return x[0] + x[1]; };
  b.gradient = [](auto, auto g) { g[0] = g[1] = 1.0; };
  b.lower = 0.0;
  b.linear = true;
  prob.rows = {a, b};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  EvaluatedPoint x = At(model, {0.0, 0.0});
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);
  ASSERT_GT(Res(before), 0.1);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 2.0, 1e-12);
  EXPECT_NEAR(x.x[1], -1.0, 1e-12);
  EXPECT_EQ(after.y[0], 0.0);
  EXPECT_EQ(after.y[1], 0.0);
  EXPECT_LT(Res(after), 1e-12);
}

// A row violated within the feasibility tolerance is held at its value: the
// polish does not buy feasibility with objective.
TEST(Polish, SlightlyViolatedActiveRowIsHeld) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  const double a = 1.0 + 1e-4, shrink = std::sqrt(1.0 - 5e-10);  // x y = 1 - 5e-10
  EvaluatedPoint x = At(model, {a * shrink, shrink / a});
  ASSERT_TRUE(model.IsFeasible(x));
  ASSERT_LT(x.g[0], 1.0);
  const double f0 = x.f, g0 = x.g[0];
  const KktEstimate before = Certificate(model, x);
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_LE(x.f, f0);
  EXPECT_NEAR(x.g[0], g0, 1e-15);
  EXPECT_NEAR(x.x[0], x.x[1], 1e-12);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LT(after.residuals.stationarity, 1e-12);
}

// min -x + (y - 1/2)^2  s.t.  x <= 1 (on its bound) and a dependent row
// c x <= c (1 + 1e-9) (weakly active: slack 1e-9). Both within the active
// tolerance, their equations contradict each other; a least-squares
// compromise would violate x <= 1 by ~5e-10 (inside the feasibility
// tolerance, but worse than the start). The polish must not return that:
// it releases the weakly active row and lands on (1, 1/2).
TEST(Polish, InconsistentWeaklyActiveRowIsReleased) {
  for (bool nonlinear : {false, true}) {
    PolishProblem prob;
    prob.n = 2;
    prob.xl = {-10, -10};
    prob.xu = {10, 10};
    prob.f = [](auto x) { return -x[0] + (x[1] - 0.5) * (x[1] - 0.5); };
    prob.grad = [](auto x, auto g) {
      g[0] = -1.0;
      g[1] = 2 * (x[1] - 0.5);
    };
    Row a;
    a.cols = {0};
    a.value = [](auto x) { return x[0]; };
    a.gradient = [](auto, auto g) { g[0] = 1.0; };
    a.upper = 1.0;
    a.linear = true;
    Row b;
    b.cols = {0};
    if (nonlinear) {  // x^2 <= (1 + 1e-9)^2
      b.value = [](auto x) { return x[0] * x[0]; };
      b.gradient = [](auto x, auto g) { g[0] = 2 * x[0]; };
      b.upper = (1 + 1e-9) * (1 + 1e-9);
    } else {  // 2 x <= 2 (1 + 1e-9)
      b.value = [](auto x) { return 2 * x[0]; };
      b.gradient = [](auto, auto g) { g[0] = 2.0; };
      b.upper = 2 * (1 + 1e-9);
      b.linear = true;
    }
    prob.rows = {a, b};
    NlpModel model(prob, {});
    ASSERT_EQ(model.error(), "");
    EvaluatedPoint x = At(model, {1.0, 0.5 + 1e-3});
    const KktEstimate before = Certificate(model, x);
    KktEstimate after;
    ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after)) << nonlinear;
    EXPECT_EQ(x.x[0], 1.0) << nonlinear;
    EXPECT_NEAR(x.x[1], 0.5, 1e-12) << nonlinear;
    EXPECT_EQ(model.MaxViolation(x), 0.0) << nonlinear;
    EXPECT_NEAR(after.y[0], -1.0, 1e-10) << nonlinear;
    EXPECT_EQ(after.y[1], 0.0) << nonlinear;
    EXPECT_LT(after.residuals.stationarity, 1e-12) << nonlinear;
  }
}

TEST(Polish, InputsItCannotUse) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  const double a = 1.0 + 1e-4;
  KktEstimate after;
  // No derivatives.
  EvaluatedPoint x;
  x.x = {a, 1.0 / a};
  ASSERT_TRUE(model.EvaluateValues(x));
  EXPECT_FALSE(PolishKkt(model, x, KktEstimate{}, PolishOptions{}, &after));
  // Infeasible point.
  EvaluatedPoint bad = At(model, {0.5, 0.5});
  EXPECT_FALSE(PolishKkt(model, bad, Certificate(model, bad), PolishOptions{}, &after));
  EXPECT_EQ(bad.x, (Vec{0.5, 0.5}));
  // An uncomputed certificate and a null output are accepted.
  EvaluatedPoint p = At(model, {a, 1.0 / a});
  EXPECT_TRUE(PolishKkt(model, p, KktEstimate{}, PolishOptions{}, nullptr));
  EXPECT_NEAR(p.x[0], 1.0, 1e-12);
}

TEST(Polish, NothingEscapesFromTheProblem) {
  PolishProblem prob = HyperbolaProblem();
  NlpModel model(prob, {});
  const double a = 1.0 + 1e-4;
  EvaluatedPoint x = At(model, {a, 1.0 / a});
  const KktEstimate before = Certificate(model, x);
  prob.fail_after = prob.derivative_calls;  // every further Jacobian throws 42
  const Vec x0 = x.x;
  KktEstimate after;
  bool result = true;
  EXPECT_NO_THROW(result = PolishKkt(model, x, before, PolishOptions{}, &after));
  EXPECT_FALSE(result);
  EXPECT_EQ(x.x, x0);
}

// 10^5 independent hyperbola pairs (n = 2e5): two colours, a sparse KKT
// matrix; the cost is a few derivative evaluations per Newton step.
TEST(Polish, LargeSparseProblem) {
  const int pairs = 100000;
  PolishProblem prob;
  prob.n = 2 * pairs;
  prob.xl.assign(prob.n, 0.1);
  prob.xu.assign(prob.n, 10.0);
  prob.linear_objective = true;
  prob.f = [](auto x) {
    double s = 0.0;
    for (double v : x) s += v;
    return s;
  };
  prob.grad = [](auto, auto g) { std::fill(g.begin(), g.end(), 1.0); };
  for (int k = 0; k < pairs; ++k) prob.rows.push_back(Hyperbola(2 * k, 2 * k + 1));
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  Vec x0(prob.n);
  for (int k = 0; k < pairs; ++k) {
    const double a = 1.0 + 1e-4 * (1 + k % 7);
    x0[2 * k] = a;
    x0[2 * k + 1] = 1.0 / a;
  }
  EvaluatedPoint x = At(model, x0);
  const KktEstimate before = Certificate(model, x);
  const long calls0 = prob.derivative_calls;
  const auto t0 = std::chrono::steady_clock::now();
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, before, PolishOptions{}, &after));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long calls = prob.derivative_calls - calls0;
  RecordProperty("derivative_evaluations", static_cast<int>(calls));
  RecordProperty("milliseconds", static_cast<int>(seconds * 1000));
  std::printf("large polish: %ld derivative evaluations, %.3f s\n", calls, seconds);
  EXPECT_LT(after.residuals.stationarity, 1e-12);
  double err = 0.0;
  for (double v : x.x) err = std::max(err, std::abs(v - 1.0));
  EXPECT_LT(err, 1e-12);
  // <= 8 Newton steps x (2 colours + 1 evaluation of the new point).
  EXPECT_LE(calls, 8 * 3);
  EXPECT_LT(seconds, 30.0);  // generous: shared machines, sanitizers
}

}  // namespace

// Two independent corners. A: min x0 + x1 s.t. x0 x1 >= 1 from (1 + 1e-4,
// 1 / (1 + 1e-4)), which Newton's method settles. B: min x2 + x3 s.t.
// x2 x3 >= 1, x2 + 4 x3 >= 4.2 (inactive), x2 >= 1.5, from (3, 1/3): the
// Newton step of the hyperbola's active set runs x2 below its bound, and
// fixing x2 there moves the start through the linear row, so the polish
// has no certified point. With freeze_blockers it freezes x2 where it is,
// settles A exactly and returns that partial point with x2 listed; without
// it (or without a list to fill) it returns nothing, as before.
TEST(Polish, PartialResultFreezesTheCornerThatBlocks) {
  PolishProblem prob;
  prob.n = 4;
  prob.xl = {0.1, 0.1, 1.5, 0.1};
  prob.xu = {10, 10, 10, 10};
  prob.linear_objective = true;
  prob.f = [](auto x) { return x[0] + x[1] + x[2] + x[3]; };
  prob.grad = [](auto, auto g) { g[0] = g[1] = g[2] = g[3] = 1.0; };
  const Row line = BlockersLine();
  prob.rows = {Hyperbola(0, 1), Hyperbola(2, 3), line};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  const Vec start = {a, 1.0 / a, 3.0, 1.0 / 3.0};
  EvaluatedPoint x = At(model, start);
  ASSERT_TRUE(model.IsFeasible(x));
  const KktEstimate before = Certificate(model, x);

  PolishOptions po;
  KktEstimate after;
  EvaluatedPoint plain = x;
  EXPECT_FALSE(PolishKkt(model, plain, before, po, &after));
  po.freeze_blockers = true;
  EXPECT_FALSE(PolishKkt(model, plain, before, po, &after));  // no list: no partial result
  EXPECT_EQ(plain.x, start);

  po.max_frozen_share = 0.25;  // one of four columns
  std::vector<int> frozen;
  ASSERT_TRUE(PolishKkt(model, x, before, po, &after, &frozen));
  ASSERT_FALSE(frozen.empty());
  EXPECT_NE(std::find(frozen.begin(), frozen.end(), 2), frozen.end());
  EXPECT_EQ(std::find(frozen.begin(), frozen.end(), 0), frozen.end());
  EXPECT_EQ(std::find(frozen.begin(), frozen.end(), 1), frozen.end());
  EXPECT_NEAR(x.x[0], 1.0, 1e-12);
  EXPECT_NEAR(x.x[1], 1.0, 1e-12);
  EXPECT_EQ(x.x[2], 3.0);
  EXPECT_NEAR(x.x[3], 1.0 / 3.0, 1e-12);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LT(x.f, At(model, start).f);

  // A share that allows no frozen column: no partial result.
  EvaluatedPoint y = At(model, start);
  po.max_frozen_share = 0.1;
  EXPECT_FALSE(PolishKkt(model, y, before, po, &after, &frozen));
  EXPECT_TRUE(frozen.empty());
}

// The corners of PartialResultFreezesTheCornerThatBlocks plus a third, C:
// min x4 + x5 s.t. x4 x5 >= 1 (bounds -10..10), from (2, 1/2) or (1.5,
// 1/1.5). B's column x2 blocks the first Newton step and is frozen. From
// (1.5, ...) the frozen run converges (C's residual falls at every step)
// and a partial point comes back with A and C settled. From (2, ...)
// Newton's first step on C overshoots to (-0.55, 1.14), raising the
// residual from 0.71 to 1.69: the frozen run ends there and so does the
// polish, with nothing (on a 1e5-segment path such runs went on to a
// residual of 2e2; this one would have recovered, which is the price).
static PolishProblem ThreeCorners() {
  PolishProblem prob;
  prob.n = 6;
  prob.xl = {0.1, 0.1, 1.5, 0.1, -10, -10};
  prob.xu = {10, 10, 10, 10, 10, 10};
  prob.linear_objective = true;
  prob.f = [](auto x) { return x[0] + x[1] + x[2] + x[3] + x[4] + x[5]; };
  prob.grad = [](auto, auto g) { std::fill(g.begin(), g.end(), 1.0); };
  prob.rows = {Hyperbola(0, 1), Hyperbola(2, 3), BlockersLine(), Hyperbola(4, 5)};
  return prob;
}

TEST(Polish, FrozenRunWhoseFirstStepRaisesTheResidualEndsThePolish) {
  PolishProblem prob = ThreeCorners();
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  PolishOptions po;
  po.freeze_blockers = true;
  po.max_frozen_share = 1.0 / 6.0;  // one column
  const double a = 1.0 + 1e-4;

  for (const double c : {1.5, 2.0}) {
    const Vec start = {a, 1.0 / a, 3.0, 1.0 / 3.0, c, 1.0 / c};
    EvaluatedPoint x = At(model, start);
    ASSERT_TRUE(model.IsFeasible(x));
    KktEstimate after;
    std::vector<int> frozen;
    const long calls0 = prob.derivative_calls;
    const bool partial = PolishKkt(model, x, Certificate(model, x), po, &after, &frozen);
    const long calls = prob.derivative_calls - calls0;
    if (c == 1.5) {
      ASSERT_TRUE(partial);
      EXPECT_EQ(frozen, (std::vector<int>{2}));
      EXPECT_NEAR(x.x[4], 1.0, 1e-10);
      EXPECT_NEAR(x.x[5], 1.0, 1e-10);
      EXPECT_NEAR(x.x[0], 1.0, 1e-10);
    } else {
      EXPECT_FALSE(partial);
      EXPECT_TRUE(frozen.empty());
      EXPECT_EQ(x.x, start);
      // The blocked run (start point, one step) and the frozen run (start
      // point, one step), each step two colours and the new point: the old
      // rule went on for five more steps and a release retry.
      EXPECT_LE(calls, 8) << calls;
    }
  }
}

// The same three corners from C at (2, 1/2), with room for three frozen
// columns: the frozen run's first step on C overshoots and leaves C's row
// far over its allowance (1.6; every other row below 1e-8), so C's columns
// are frozen too, and the run after that settles A: a partial point with
// B and C held where they were (on a 1e5-segment path five polishes had
// failed so, always on the same corner, while SLP crept 60 iterations).
TEST(Polish, RowsADivergingStepLeavesFarOverAreFrozen) {
  PolishProblem prob = ThreeCorners();
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  PolishOptions po;
  po.freeze_blockers = true;
  po.max_frozen_share = 0.5;  // three columns
  const double a = 1.0 + 1e-4;
  const Vec start = {a, 1.0 / a, 3.0, 1.0 / 3.0, 2.0, 0.5};
  EvaluatedPoint x = At(model, start);
  ASSERT_TRUE(model.IsFeasible(x));
  KktEstimate after;
  std::vector<int> frozen;
  ASSERT_TRUE(PolishKkt(model, x, Certificate(model, x), po, &after, &frozen));
  std::sort(frozen.begin(), frozen.end());
  EXPECT_EQ(frozen, (std::vector<int>{2, 4, 5}));
  EXPECT_NEAR(x.x[0], 1.0, 1e-10);
  EXPECT_NEAR(x.x[1], 1.0, 1e-10);
  EXPECT_EQ(x.x[2], 3.0);
  EXPECT_EQ(x.x[4], 2.0);
  EXPECT_EQ(x.x[5], 0.5);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LT(x.f, At(model, start).f);
}

// Corner A (1e-4 off its optimum) beside x2 on its way to its bound 0:
// min x0 + x1 + x2 s.t. x0 x1 >= 1, x2 <= 100 (inactive), from x2 = 5. No
// active row reaches x2, so no multiplier balances its gradient and the
// Newton residual stays at 1; x2 is frozen where it is and A is settled:
// a partial point (on a 1e5-segment path such a segment time, whose only
// active row had a zero entry in it, had kept the residual at exactly 1).
TEST(Polish, ColumnsNoActiveRowReachesAreFrozen) {
  PolishProblem prob;
  prob.n = 3;
  prob.xl = {0.1, 0.1, 0.0};
  prob.xu = {10, 10, 10};
  prob.linear_objective = true;
  prob.f = [](auto x) { return x[0] + x[1] + x[2]; };
  prob.grad = [](auto, auto g) { std::fill(g.begin(), g.end(), 1.0); };
  prob.rows = {Hyperbola(0, 1), UpperCap(2, 100.0)};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  const Vec start = {a, 1.0 / a, 5.0};
  EvaluatedPoint x = At(model, start);
  ASSERT_TRUE(model.IsFeasible(x));
  PolishOptions po;
  po.freeze_blockers = true;
  po.max_frozen_share = 0.34;  // one column
  KktEstimate after;
  std::vector<int> frozen;
  ASSERT_TRUE(PolishKkt(model, x, Certificate(model, x), po, &after, &frozen));
  EXPECT_EQ(frozen, (std::vector<int>{2}));
  EXPECT_NEAR(x.x[0], 1.0, 1e-10);
  EXPECT_NEAR(x.x[1], 1.0, 1e-10);
  EXPECT_EQ(x.x[2], 5.0);
  EXPECT_LT(x.f, At(model, start).f);
}

// Corner A (1e-4 off its optimum) beside a corner whose active set is
// wrong: min x0 + x1 + x3 s.t. x0 x1 >= 1, x2 + 4 x3 >= 5 (linear), from
// x2 = x3 = 1. The linear row reaches x2 and x3, but x2 has no gradient
// and x3 one of 1: no multiplier balances both (the corner ends with x2 at
// its bound), and Newton's method leaves the stationarity residual where
// it is, at 0.5 in one of the two (the least-squares solve's choice: x3).
// That column is frozen where it is and A is settled: a partial point.
// Before, only columns that no active row reached were frozen, and the
// polish returned nothing (on the 1e5-segment seed-6 path four polishes
// failed so, the residual held at exactly 2 by a blend time with one
// active row, while SLP crept 34 iterations).
TEST(Polish, ColumnsThatHoldTheResidualUpAreFrozen) {
  PolishProblem prob;
  prob.n = 4;
  prob.xl = {0.1, 0.1, 0.0, 0.0};
  prob.xu = {10, 10, 10, 10};
  prob.linear_objective = true;
  prob.f = [](auto x) { return x[0] + x[1] + x[3]; };
  prob.grad = [](auto, auto g) {
    g[0] = g[1] = g[3] = 1.0;
    g[2] = 0.0;
  };
  Row line = BlockersLine();  // x2 + 4 x3, here active
  line.lower = 5.0;
  prob.rows = {Hyperbola(0, 1), line};
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  const Vec start = {a, 1.0 / a, 1.0, 1.0};
  EvaluatedPoint x = At(model, start);
  ASSERT_TRUE(model.IsFeasible(x));
  PolishOptions po;
  po.freeze_blockers = true;
  po.max_frozen_share = 0.25;  // one column
  KktEstimate after;
  std::vector<int> frozen;
  ASSERT_TRUE(PolishKkt(model, x, Certificate(model, x), po, &after, &frozen));
  ASSERT_EQ(frozen.size(), 1u);
  EXPECT_TRUE(frozen[0] == 2 || frozen[0] == 3) << frozen[0];
  EXPECT_NEAR(x.x[0], 1.0, 1e-10);
  EXPECT_NEAR(x.x[1], 1.0, 1e-10);
  EXPECT_NEAR(x.x[2], 1.0, 1e-12);  // the linear row holds the other one
  EXPECT_NEAR(x.x[3], 1.0, 1e-12);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_LT(x.f, At(model, start).f);

  // Without room for a frozen column: nothing.
  EvaluatedPoint y = At(model, start);
  po.max_frozen_share = 0.1;
  EXPECT_FALSE(PolishKkt(model, y, Certificate(model, y), po, &after, &frozen));
}

// min x0 + x1 s.t. x0 x1 >= 1 whose value drifts by -3e-12 at each
// evaluation: a row that cannot be computed closer than a few 1e-12, as on
// a 1e5-segment path where Newton's method stalled at a residual of 2.3e-12
// with two active rows 2.2e-12 off their bound. Every Newton iterate then
// misses the bound by 3e-12 on the infeasible side, over the allowance of
// 1e-12 (1 + |bound|); once the residual is below 1e-10 an active row may be
// off by the residual beyond its allowance, so the polish still finds the
// optimum (with the allowance alone it found nothing).
TEST(Polish, ActiveRowMayMissItsBoundByRoundingOnceConverged) {
  PolishProblem prob = HyperbolaProblem();
  auto evaluations = std::make_shared<int>(0);
  prob.rows[0].value = [evaluations](auto x) { return x[0] * x[1] - 3e-12 * ++*evaluations; };
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  const double a = 1.0 + 1e-4;
  EvaluatedPoint x = At(model, {a, 1.0 / a + 1e-9});
  ASSERT_TRUE(model.IsFeasible(x));
  KktEstimate after;
  ASSERT_TRUE(PolishKkt(model, x, Certificate(model, x), PolishOptions{}, &after));
  EXPECT_NEAR(x.x[0], 1.0, 1e-10);
  EXPECT_NEAR(x.x[1], 1.0, 1e-10);
  EXPECT_TRUE(model.IsFeasible(x));
  EXPECT_GT(model.MaxViolation(x), 2e-12);  // the row did miss by more than the allowance
  EXPECT_LT(model.MaxViolation(x), 1e-10);
  EXPECT_LT(after.residuals.stationarity, 1e-10);
}
