// Tests of slp::internal::ComputeKkt: LP-dual and least-squares multipliers,
// active bounds, equality rows, rank deficiency, edge cases, a large problem.
#include "kkt.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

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

using Vec = std::vector<double>;
using Fn = std::function<double(std::span<const double>)>;
using VecFn = std::function<void(std::span<const double>, std::span<double>)>;

/// A Problem assembled from lambdas.
class LambdaProblem : public slp::Problem {
 public:
  int n = 0, m = 0;
  Vec xl, xu, gl, gu;
  slp::SparsityPattern pattern;
  Fn f;
  VecFn grad, cons, jac;

  int num_variables() const override { return n; }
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
    v = f(x);
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double> x,
                                std::span<double> g) const override {
    grad(x, g);
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    cons(x, g);
    return EvalStatus::kOk;
  }
  slp::SparsityPattern jacobian_structure() const override { return pattern; }
  EvalStatus jacobian_values(std::span<const double> x,
                             std::span<double> v) const override {
    jac(x, v);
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

constexpr double kTol = 1e-7;  // active tolerance used throughout
const double kS = 1.0 / std::sqrt(2.0);

/// min sign*(x + y)  s.t.  x^2 + y^2 <= 1 (rows copies of the same row).
LambdaProblem Circle(double sign = 1.0, int copies = 1) {
  LambdaProblem p;
  p.n = 2;
  p.m = copies;
  p.xl = {-kInfinity, -kInfinity};
  p.xu = {kInfinity, kInfinity};
  p.gl.assign(copies, -kInfinity);
  p.gu.assign(copies, 1.0);
  for (int r = 0; r < copies; ++r) {
    p.pattern.rows.insert(p.pattern.rows.end(), {r, r});
    p.pattern.cols.insert(p.pattern.cols.end(), {0, 1});
  }
  p.f = [sign](std::span<const double> x) { return sign * (x[0] + x[1]); };
  p.grad = [sign](std::span<const double>, std::span<double> g) { g[0] = g[1] = sign; };
  p.cons = [copies](std::span<const double> x, std::span<double> g) {
    for (int r = 0; r < copies; ++r) g[r] = x[0] * x[0] + x[1] * x[1];
  };
  p.jac = [copies](std::span<const double> x, std::span<double> v) {
    for (int r = 0; r < copies; ++r) {
      v[2 * r] = 2 * x[0];
      v[2 * r + 1] = 2 * x[1];
    }
  };
  return p;
}

void ExpectFinite(const KktEstimate& e) {
  EXPECT_TRUE(std::isfinite(e.residuals.stationarity));
  EXPECT_TRUE(std::isfinite(e.residuals.complementarity));
  EXPECT_TRUE(std::isfinite(e.residuals.feasibility));
  EXPECT_TRUE(e.residuals.computed());
}

TEST(Kkt, CircleOptimumLeastSquares) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  EvaluatedPoint p = At(model, {-kS, -kS});
  KktEstimate e = ComputeKkt(model, p, {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  ASSERT_EQ(e.y.size(), 1u);
  ASSERT_EQ(e.z.size(), 2u);
  // grad f = J^T y: 1 = 2 x y  =>  y = -1/sqrt(2) (row at its upper bound).
  EXPECT_NEAR(e.y[0], -kS, 1e-12);
  EXPECT_EQ(e.z[0], 0.0);
  EXPECT_EQ(e.z[1], 0.0);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  EXPECT_LT(e.residuals.complementarity, 1e-12);
  EXPECT_LT(e.residuals.feasibility, 1e-12);
}

TEST(Kkt, CircleOptimumLpDuals) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {-kS, -kS});
  const Vec y = {-kS}, z = {0.0, 0.0};
  KktEstimate e = ComputeKkt(model, p, y, z, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.multiplier_source, "lp-duals");
  EXPECT_EQ(e.y[0], -kS);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  EXPECT_LT(e.residuals.complementarity, 1e-12);
  // lp_z may be left out: z then comes from the residual on active columns.
  KktEstimate e2 = ComputeKkt(model, p, y, {}, kTol);
  EXPECT_EQ(e2.residuals.multiplier_source, "lp-duals");
  EXPECT_LT(e2.residuals.stationarity, 1e-12);
}

TEST(Kkt, LpDualsWithWrongSignAreReplaced) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {-kS, -kS});
  const Vec y = {+kS}, z = {0.0, 0.0};  // > 0 on a row at its upper bound
  KktEstimate e = ComputeKkt(model, p, y, z, kTol);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  EXPECT_NEAR(e.y[0], -kS, 1e-12);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
}

TEST(Kkt, LpDualsOnInactiveRowAreReplaced) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {-0.5, -0.5});  // interior
  KktEstimate e = ComputeKkt(model, p, Vec{-1.0}, Vec{0.0, 0.0}, kTol);
  // The dual on the inactive row is dropped (either source then gives y = 0).
  EXPECT_EQ(e.y[0], 0.0);
  EXPECT_NEAR(e.residuals.stationarity, 1.0, 1e-12);  // ||grad||/max(1,1)
  // Tiny multipliers count as zero and do not invalidate the duals.
  KktEstimate e2 = ComputeKkt(model, p, Vec{-1e-17}, Vec{1e-16, 0.0}, kTol);
  EXPECT_EQ(e2.residuals.multiplier_source, "lp-duals");
  EXPECT_EQ(e2.y[0], 0.0);
  EXPECT_EQ(e2.z[0], 0.0);
  EXPECT_NEAR(e2.residuals.stationarity, 1.0, 1e-12);
}

TEST(Kkt, LpDualsOfWrongSizeAreIgnored) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {-kS, -kS});
  KktEstimate e = ComputeKkt(model, p, Vec{-kS, 0.0}, Vec{0.0, 0.0}, kTol);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  EXPECT_LT(e.residuals.stationarity, 1e-12);
}

TEST(Kkt, FeasibleNonKktPoints) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  // On the circle but not optimal: grad (1,1) is orthogonal to J = (sqrt2, -sqrt2).
  KktEstimate e = ComputeKkt(model, At(model, {kS, -kS}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_GT(e.residuals.stationarity, 0.1);
  // On the circle at (-1, 0): y = -1/2 fits the x part, the y part is left.
  e = ComputeKkt(model, At(model, {-1.0, 0.0}), {}, {}, kTol);
  EXPECT_NEAR(e.y[0], -0.5, 1e-12);
  EXPECT_NEAR(e.residuals.stationarity, 1.0, 1e-12);
  // Interior point: nothing active, the whole gradient is the residual.
  e = ComputeKkt(model, At(model, {0.0, 0.0}), {}, {}, kTol);
  EXPECT_EQ(e.y[0], 0.0);
  EXPECT_NEAR(e.residuals.stationarity, 1.0, 1e-12);
  EXPECT_EQ(e.residuals.complementarity, 0.0);
}

TEST(Kkt, WrongSignedLeastSquaresMultiplierIsDualInfeasible) {
  // max x + y on the disc: at (-1/sqrt2, -1/sqrt2) the fitted y is +1/sqrt2,
  // wrong for a row at its upper bound.
  LambdaProblem prob = Circle(-1.0);
  NlpModel model(prob, {});
  KktEstimate e = ComputeKkt(model, At(model, {-kS, -kS}), {}, {}, kTol);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  EXPECT_NEAR(e.y[0], kS, 1e-12);
  EXPECT_NEAR(e.residuals.stationarity, kS, 1e-12);
}

/// min (x-2)^2 + y  s.t.  x + y <= 1,  y >= 0. Optimum (1, 0), y = -2, z = (0, 3).
LambdaProblem BoundProblem() {
  LambdaProblem p;
  p.n = 2;
  p.m = 1;
  p.xl = {-kInfinity, 0.0};
  p.xu = {kInfinity, kInfinity};
  p.gl = {-kInfinity};
  p.gu = {1.0};
  p.pattern.rows = {0, 0};
  p.pattern.cols = {0, 1};
  p.f = [](std::span<const double> x) { return (x[0] - 2) * (x[0] - 2) + x[1]; };
  p.grad = [](std::span<const double> x, std::span<double> g) {
    g[0] = 2 * (x[0] - 2);
    g[1] = 1.0;
  };
  p.cons = [](std::span<const double> x, std::span<double> g) { g[0] = x[0] + x[1]; };
  p.jac = [](std::span<const double>, std::span<double> v) { v[0] = v[1] = 1.0; };
  return p;
}

TEST(Kkt, ActiveLowerBoundLeastSquares) {
  LambdaProblem prob = BoundProblem();
  NlpModel model(prob, {});
  KktEstimate e = ComputeKkt(model, At(model, {1.0, 0.0}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  EXPECT_NEAR(e.y[0], -2.0, 1e-12);
  EXPECT_EQ(e.z[0], 0.0);
  EXPECT_NEAR(e.z[1], 3.0, 1e-12);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  EXPECT_LT(e.residuals.complementarity, 1e-12);
}

TEST(Kkt, ActiveLowerBoundLpDuals) {
  LambdaProblem prob = BoundProblem();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {1.0, 0.0});
  KktEstimate e = ComputeKkt(model, p, Vec{-2.0}, Vec{0.0, 3.0}, kTol);
  EXPECT_EQ(e.residuals.multiplier_source, "lp-duals");
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  // A reduced cost on the free column x is not a valid NLP multiplier.
  // It is dropped; the remaining duals still certify the point.
  e = ComputeKkt(model, p, Vec{-2.0}, Vec{0.5, 3.0}, kTol);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  // A negative multiplier on a column at its lower bound is wrong-signed:
  // dropped, and z is recomputed from the residual.
  e = ComputeKkt(model, p, Vec{-2.0}, Vec{0.0, -3.0}, kTol);
  EXPECT_LT(e.residuals.stationarity, 1e-12);
  EXPECT_NEAR(e.z[1], 3.0, 1e-12);
}

TEST(Kkt, WrongSignedBoundMultiplier) {
  // Same problem with objective (x-2)^2 - 4y: at (1, 0) the bound y >= 0
  // would need z_y = -4 - (-2) = -2 < 0: not a KKT point.
  LambdaProblem prob = BoundProblem();
  prob.f = [](std::span<const double> x) { return (x[0] - 2) * (x[0] - 2) - 4 * x[1]; };
  prob.grad = [](std::span<const double> x, std::span<double> g) {
    g[0] = 2 * (x[0] - 2);
    g[1] = -4.0;
  };
  NlpModel model(prob, {});
  KktEstimate e = ComputeKkt(model, At(model, {1.0, 0.0}), {}, {}, kTol);
  EXPECT_NEAR(e.z[1], -2.0, 1e-12);
  EXPECT_NEAR(e.residuals.stationarity, 2.0 / 4.0, 1e-12);  // |z| / ||grad||
}

TEST(Kkt, ComplementarityOfNearlyActiveRow) {
  // Row slack 1e-9 (inside the active tolerance) with multiplier -2.
  LambdaProblem prob = BoundProblem();
  NlpModel model(prob, {});
  EvaluatedPoint p = At(model, {1.0 - 1e-9, 0.0});
  KktEstimate e = ComputeKkt(model, p, Vec{-2.0}, Vec{0.0, 3.0}, kTol);
  // The LP duals give complementarity 2e-9 / ||grad||_inf = ~1e-9; the
  // least-squares estimate on the same active set is compared and kept if
  // its residuals are smaller. Either way the residuals are at most the
  // LP duals' and both stay at the 1e-9 level.
  EXPECT_LE(std::max(e.residuals.complementarity, e.residuals.stationarity), 1e-9 + 1e-15);
}

/// min x^2 + y^2 + z^2  s.t.  x + 2y + 3z = rhs. Optimum rhs/14 * (1,2,3).
LambdaProblem EqualityProblem(double rhs) {
  LambdaProblem p;
  p.n = 3;
  p.m = 1;
  p.xl.assign(3, -kInfinity);
  p.xu.assign(3, kInfinity);
  p.gl = {rhs};
  p.gu = {rhs};
  p.pattern.rows = {0, 0, 0};
  p.pattern.cols = {0, 1, 2};
  p.f = [](std::span<const double> x) { return x[0] * x[0] + x[1] * x[1] + x[2] * x[2]; };
  p.grad = [](std::span<const double> x, std::span<double> g) {
    for (int j = 0; j < 3; ++j) g[j] = 2 * x[j];
  };
  p.cons = [](std::span<const double> x, std::span<double> g) {
    g[0] = x[0] + 2 * x[1] + 3 * x[2];
  };
  p.jac = [](std::span<const double>, std::span<double> v) {
    v[0] = 1;
    v[1] = 2;
    v[2] = 3;
  };
  return p;
}

TEST(Kkt, EqualityRowHasFreeSign) {
  for (double rhs : {14.0, -14.0}) {
    LambdaProblem prob = EqualityProblem(rhs);
    NlpModel model(prob, {});
    const double t = rhs / 14.0;
    EvaluatedPoint p = At(model, {t, 2 * t, 3 * t});
    KktEstimate e = ComputeKkt(model, p, {}, {}, kTol);
    ExpectFinite(e);
    EXPECT_NEAR(e.y[0], 2 * t, 1e-12) << rhs;
    EXPECT_LT(e.residuals.stationarity, 1e-12) << rhs;
    EXPECT_LT(e.residuals.complementarity, 1e-12) << rhs;
    // LP duals of either sign are valid on an equality row.
    KktEstimate e2 = ComputeKkt(model, p, Vec{2 * t}, Vec{0, 0, 0}, kTol);
    EXPECT_EQ(e2.residuals.multiplier_source, "lp-duals") << rhs;
    EXPECT_LT(e2.residuals.stationarity, 1e-12) << rhs;
  }
  // Off the optimum on the constraint: stationarity is large.
  LambdaProblem prob = EqualityProblem(14.0);
  NlpModel model(prob, {});
  KktEstimate e = ComputeKkt(model, At(model, {14.0, 0.0, 0.0}), {}, {}, kTol);
  EXPECT_GT(e.residuals.stationarity, 0.1);
}

TEST(Kkt, RankDeficientActiveSet) {
  // The circle row three times: the multipliers are not unique, but their
  // sum is, and the residual is zero.
  LambdaProblem prob = Circle(1.0, 3);
  NlpModel model(prob, {});
  ASSERT_EQ(model.error(), "");
  KktEstimate e = ComputeKkt(model, At(model, {-kS, -kS}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  for (double v : e.y) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(e.y[0] + e.y[1] + e.y[2], -kS, 1e-10);
  EXPECT_LT(e.residuals.stationarity, 1e-10);
}

TEST(Kkt, AllColumnsAtBounds) {
  // min x + y, x, y >= 0, row x + y >= 0: at the origin every column is at a
  // bound, so F is empty; y = 0 and z = grad.
  LambdaProblem p;
  p.n = 2;
  p.m = 1;
  p.xl = {0.0, 0.0};
  p.xu = {kInfinity, kInfinity};
  p.gl = {0.0};
  p.gu = {kInfinity};
  p.pattern.rows = {0, 0};
  p.pattern.cols = {0, 1};
  p.f = [](std::span<const double> x) { return x[0] + x[1]; };
  p.grad = [](std::span<const double>, std::span<double> g) { g[0] = g[1] = 1.0; };
  p.cons = [](std::span<const double> x, std::span<double> g) { g[0] = x[0] + x[1]; };
  p.jac = [](std::span<const double>, std::span<double> v) { v[0] = v[1] = 1.0; };
  NlpModel model(p, {});
  KktEstimate e = ComputeKkt(model, At(model, {0.0, 0.0}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.y[0], 0.0);
  EXPECT_EQ(e.z[0], 1.0);
  EXPECT_EQ(e.z[1], 1.0);
  EXPECT_EQ(e.residuals.stationarity, 0.0);
}

TEST(Kkt, NoConstraints) {
  LambdaProblem p;
  p.n = 1;
  p.m = 0;
  p.xl = {-kInfinity};
  p.xu = {kInfinity};
  p.f = [](std::span<const double> x) { return (x[0] - 1) * (x[0] - 1); };
  p.grad = [](std::span<const double> x, std::span<double> g) { g[0] = 2 * (x[0] - 1); };
  p.cons = [](std::span<const double>, std::span<double>) {};
  p.jac = [](std::span<const double>, std::span<double>) {};
  NlpModel model(p, {});
  ASSERT_EQ(model.error(), "");
  KktEstimate e = ComputeKkt(model, At(model, {1.0}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.stationarity, 0.0);
  e = ComputeKkt(model, At(model, {3.0}), {}, {}, kTol);
  EXPECT_NEAR(e.residuals.stationarity, 1.0, 1e-15);  // 4 / max(1, 4)
  e = ComputeKkt(model, At(model, {1.0}), {}, Vec{0.0}, kTol);
  EXPECT_EQ(e.residuals.multiplier_source, "lp-duals");
}

TEST(Kkt, ActiveRowTouchingOnlyBoundColumns) {
  // Row x0 >= 0 with x0 at its bound too: the row has no free column, so it
  // gets no multiplier and the bound multiplier takes the gradient.
  LambdaProblem p;
  p.n = 2;
  p.m = 1;
  p.xl = {0.0, -kInfinity};
  p.xu = {kInfinity, kInfinity};
  p.gl = {0.0};
  p.gu = {kInfinity};
  p.pattern.rows = {0};
  p.pattern.cols = {0};
  p.f = [](std::span<const double> x) { return x[0] + x[1] * x[1]; };
  p.grad = [](std::span<const double> x, std::span<double> g) {
    g[0] = 1.0;
    g[1] = 2 * x[1];
  };
  p.cons = [](std::span<const double> x, std::span<double> g) { g[0] = x[0]; };
  p.jac = [](std::span<const double>, std::span<double> v) { v[0] = 1.0; };
  NlpModel model(p, {});
  KktEstimate e = ComputeKkt(model, At(model, {0.0, 0.0}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.y[0], 0.0);
  EXPECT_EQ(e.z[0], 1.0);
  EXPECT_EQ(e.residuals.stationarity, 0.0);
}

TEST(Kkt, MissingDerivativesAreNotComputed) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  EvaluatedPoint p;
  p.x = {-kS, -kS};
  ASSERT_TRUE(model.EvaluateValues(p));
  KktEstimate e = ComputeKkt(model, p, {}, {}, kTol);
  EXPECT_FALSE(e.residuals.computed());
  EXPECT_EQ(e.y.size(), 1u);
  EXPECT_EQ(e.z.size(), 2u);
}

TEST(Kkt, InfeasiblePointReportsViolation) {
  LambdaProblem prob = Circle();
  NlpModel model(prob, {});
  KktEstimate e = ComputeKkt(model, At(model, {1.0, 1.0}), {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_NEAR(e.residuals.feasibility, 1.0, 1e-15);
}

TEST(Kkt, LargeBandedProblem) {
  // n = 200000 columns, m = 100000 linear rows of 10 entries (nnz = 1e6),
  // every row active at its lower bound and c = J^T y* with y* > 0, plus a
  // tenth of the columns at an active lower bound with z* > 0. The
  // least-squares estimate must recover y* and z*.
  const int n = 200000, m = 100000, w = 10;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  auto vals = std::make_shared<Vec>();
  LambdaProblem p;
  p.n = n;
  p.m = m;
  p.xl.assign(n, -kInfinity);
  p.xu.assign(n, kInfinity);
  for (int j = 0; j < n; j += 10) p.xl[j] = 0.0;
  for (int i = 0; i < m; ++i)
    for (int t = 0; t < w; ++t) {
      const int j = 2 * i + t;
      if (j >= n) break;
      p.pattern.rows.push_back(i);
      p.pattern.cols.push_back(j);
      vals->push_back(u(rng) * (i % 7 == 0 ? 1e3 : 1.0));  // uneven row scales
    }
  Vec x0(n, 0.0);  // columns with a bound sit at it; others at 0 too
  Vec ystar(m), zstar(n, 0.0), c(n, 0.0);
  for (int i = 0; i < m; ++i) ystar[i] = u(rng) / (i % 7 == 0 ? 1e3 : 1.0);
  for (int j = 0; j < n; j += 10) zstar[j] = u(rng);
  for (std::size_t k = 0; k < vals->size(); ++k)
    c[p.pattern.cols[k]] += (*vals)[k] * ystar[p.pattern.rows[k]];
  for (int j = 0; j < n; ++j) c[j] += zstar[j];
  p.gl.assign(m, 0.0);  // J x0 = 0
  p.gu.assign(m, kInfinity);
  auto cp = std::make_shared<Vec>(c);
  const auto pat = p.pattern;
  p.f = [cp](std::span<const double> x) {
    return std::inner_product(x.begin(), x.end(), cp->begin(), 0.0);
  };
  p.grad = [cp](std::span<const double>, std::span<double> g) {
    std::copy(cp->begin(), cp->end(), g.begin());
  };
  p.cons = [vals, pat, m](std::span<const double> x, std::span<double> g) {
    std::fill(g.begin(), g.begin() + m, 0.0);
    for (std::size_t k = 0; k < vals->size(); ++k) g[pat.rows[k]] += (*vals)[k] * x[pat.cols[k]];
  };
  p.jac = [vals](std::span<const double>, std::span<double> v) {
    std::copy(vals->begin(), vals->end(), v.begin());
  };
  NlpModel model(p, {});
  ASSERT_EQ(model.error(), "");
  EvaluatedPoint pt = At(model, x0);
  KktEstimate e = ComputeKkt(model, pt, {}, {}, kTol);
  ExpectFinite(e);
  EXPECT_EQ(e.residuals.multiplier_source, "least-squares");
  EXPECT_LT(e.residuals.stationarity, 1e-9);
  EXPECT_LT(e.residuals.complementarity, 1e-12);
  double yerr = 0.0, zerr = 0.0;
  for (int i = 0; i < m; ++i) yerr = std::max(yerr, std::abs(e.y[i] - ystar[i]) / ystar[i]);
  for (int j = 0; j < n; ++j) zerr = std::max(zerr, std::abs(e.z[j] - zstar[j]));
  EXPECT_LT(yerr, 1e-6);
  EXPECT_LT(zerr, 1e-6);
}

// The KKT share of a solve's time (SolveResult::kkt_seconds) must not
// count a second twice: a timer inside another (the polish's own
// estimates) adds nothing, and the problem evaluations made under a timer
// stay in evaluation_seconds only. With busy waits of known length: the
// outer timer lives 10 + 20 (evaluation) + 10 ms and more.
TEST(Kkt, TimeCountsNestedWorkOnceAndLeavesEvaluationsOut) {
  using Clock = std::chrono::steady_clock;
  const auto spin = [](double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
    }
  };
  LambdaProblem p = Circle();
  p.f = [spin](std::span<const double> x) {
    spin(0.02);
    return x[0] + x[1];
  };
  NlpModel model(p, {});
  ASSERT_EQ(model.error(), "");
  EXPECT_EQ(model.kkt_seconds(), 0.0);
  EvaluatedPoint pt;
  pt.x = {0.5, 0.5};
  const double eval_before = model.evaluation_seconds();
  const auto t0 = Clock::now();
  {
    const NlpModel::KktTimer outer(model);
    {
      const NlpModel::KktTimer inner(model);
      spin(0.01);
      ASSERT_TRUE(model.EvaluateValues(pt));
    }
    EXPECT_EQ(model.kkt_seconds(), 0.0);  // counted when the outermost ends
    spin(0.01);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double eval = model.evaluation_seconds() - eval_before;
  EXPECT_GE(eval, 0.02);
  EXPECT_GE(model.kkt_seconds(), 0.02 - 1e-6);
  EXPECT_LE(model.kkt_seconds() + eval, wall + 1e-6);
  // ComputeKkt times itself.
  ASSERT_TRUE(model.EvaluateDerivatives(pt));
  const double before = model.kkt_seconds();
  (void)ComputeKkt(model, pt, {}, {}, kTol);
  EXPECT_GT(model.kkt_seconds(), before);
}

}  // namespace
