// engine_test.cpp — MAP, DAPA and the shared machinery on small NLPs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "../support/forwarding_backend.h"
#include "engine_internal.h"
#include "lp_subproblem.h"
#include "nlp_model.h"
#include "slp/lp_backend.h"
#include "slp/solver.h"
#include "test_problems.h"

namespace slp {
namespace {

using testing::SmallProblem;

SolverOptions Options(Algorithm a) {
  SolverOptions o;
  o.algorithm = a;
  o.termination.rule = StopRule::kTolerance;
  o.termination.max_iterations = 300;
  return o;
}

// A feasible-point scheme that lands on a convex curved boundary can only
// crawl along it: every point of the tangent beyond x_k is infeasible. The
// paper's remedy is its reset; the general one is Gauss-Newton restoration.
TEST(Map, StallsOnCurvedConstraintWithoutRestoration) {
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 0.5;
  o.termination.max_iterations = 100;
  SolveResult r = Solve(p, o);
  EXPECT_TRUE(r.feasible);
  EXPECT_NE(r.status, SolveStatus::kConverged);
  EXPECT_GT(r.objective, -std::sqrt(2.0) + 1e-4);
  EXPECT_GT(r.kkt.stationarity, 1e-3);
}

TEST(Map, ConvergesOnCurvedConstraint) {
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 0.5;
  o.restoration = true;
  SolveResult r = Solve(p, o);
  ASSERT_TRUE(r.feasible) << r.FullReport();
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-6) << r.FullReport();
  EXPECT_NEAR(r.x[0], 1 / std::sqrt(2.0), 1e-4);
  EXPECT_LE(r.max_violation, 2e-9);  // 1e-9 absolute + 1e-9 relative
}

TEST(Dapa, ConvergesOnCurvedConstraint) {
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kDapa);
  o.restoration = true;
  SolveResult r = Solve(p, o);
  ASSERT_TRUE(r.feasible) << r.FullReport();
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-6) << r.FullReport();
  EXPECT_GT(r.contractions, 0);
}

// (1, 1) is a tangent point of the hyperbola, not a vertex: first-order
// methods reach it with stationarity ~ sqrt(objective gap).
TEST(Map, ConvergesToTangentPointOfCurvedRow) {
  SmallProblem p = testing::Hyperbola();
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 1.0;
  o.restoration = true;
  o.termination.kkt_tolerance = 1e-4;
  SolveResult r = Solve(p, o);
  ASSERT_TRUE(r.feasible) << r.FullReport();
  EXPECT_NEAR(r.objective, 2.0, 1e-6) << r.FullReport();
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_LE(r.kkt.stationarity, 1e-4);
}


// CLP, but every primal value on a column bound is reported `leak` beyond
// it, as CLP may do within its primal tolerance (seen: 3.2e-6 in scaled
// space on a path problem).
class LeakyBackend final : public testing::ForwardingBackend {
 public:
  explicit LeakyBackend(double leak) : leak_(leak) {}
  bool Load(const LpModel& m) override {
    lower_ = m.col_lower;
    upper_ = m.col_upper;
    return testing::ForwardingBackend::Load(m);
  }
  bool SetColumnBounds(std::span<const double> l, std::span<const double> u) override {
    lower_.assign(l.begin(), l.end());
    upper_.assign(u.begin(), u.end());
    return testing::ForwardingBackend::SetColumnBounds(l, u);
  }
  LpStatus Solve(const LpSolveOptions& options) override {
    const LpStatus status = testing::ForwardingBackend::Solve(options);
    const auto x = testing::ForwardingBackend::primal();
    primal_.assign(x.begin(), x.end());
    for (std::size_t j = 0; j < primal_.size(); ++j) {
      if (primal_[j] <= lower_[j]) primal_[j] = lower_[j] - leak_;
      else if (primal_[j] >= upper_[j]) primal_[j] = upper_[j] + leak_;
    }
    return status;
  }
  std::span<const double> primal() const override { return primal_; }
  std::string name() const override { return "leaky-clp"; }

 private:
  double leak_;
  std::vector<double> lower_, upper_, primal_;
};

TEST(LinearizedLp, PointIsClippedToTheBoxNotOnlyToTheBounds) {
  // The LP's solution 1e-6 beyond its box: Point() must still lie in the
  // box (MAP's halved step bounds must bound the step however small).
  SmallProblem p = testing::Disk({0.5, 0.25});
  internal::NlpModel model(p, {});
  ASSERT_TRUE(model.error().empty()) << model.error();
  internal::EvaluatedPoint x;
  x.x = {0.5, 0.25};
  ASSERT_TRUE(model.EvaluateValues(x));
  ASSERT_TRUE(model.EvaluateDerivatives(x));
  LeakyBackend backend(1e-6);
  internal::LinearizedLp lp(model, backend, /*elastic=*/false);
  ASSERT_TRUE(lp.Load(x));
  ASSERT_TRUE(lp.SetObjective(x.gradient, 1.0, 0.0));
  for (double half_width : {0.1, 1e-3, 1e-9, 1e-19}) {
    const std::vector<double> lo = {0.5 - half_width, 0.25 - half_width};
    const std::vector<double> hi = {0.5 + half_width, 0.25 + half_width};
    ASSERT_TRUE(lp.SetBox(lo, hi));
    ASSERT_EQ(lp.Solve({}), LpStatus::kOptimal);
    // The backend does leak (at 1e-19 the box is one point, 0.5).
    ASSERT_TRUE(lp.x()[0] > hi[0] || lp.x()[0] < lo[0]) << lp.x()[0];
    const std::vector<double> point = lp.Point();
    for (int j = 0; j < 2; ++j) {
      EXPECT_GE(point[j], lo[j]) << half_width;
      EXPECT_LE(point[j], hi[j]) << half_width;
    }
  }
}

// CLP, recording the last matrix values and row bounds it was given.
class RecordingBackend final : public testing::ForwardingBackend {
 public:
  bool SetRowBounds(std::span<const double> l, std::span<const double> u) override {
    row_lower.assign(l.begin(), l.end());
    row_upper.assign(u.begin(), u.end());
    return testing::ForwardingBackend::SetRowBounds(l, u);
  }
  bool SetMatrixValues(std::span<const int> p, std::span<const double> v) override {
    positions.assign(p.begin(), p.end());
    values.assign(v.begin(), v.end());
    return testing::ForwardingBackend::SetMatrixValues(p, v);
  }

  std::vector<int> positions;
  std::vector<double> values, row_lower, row_upper;
};

// The second-order correction's LP: coefficients J(x_k), row constants
// from the trial point's values. Relinearize(trial, x.jacobian) must build
// exactly the LP that relinearizing at a copy of trial carrying x's
// Jacobian built (the copy it replaces).
TEST(LinearizedLp, RelinearizeWithAnotherJacobianKeepsTheCoefficients) {
  SmallProblem p = testing::Disk({0.5, 0.25});
  internal::NlpModel model(p, {});
  ASSERT_TRUE(model.error().empty()) << model.error();
  internal::EvaluatedPoint x, trial;
  x.x = {0.5, 0.25};
  trial.x = {0.9, 0.7};  // outside the disk: g differs from its linearisation
  for (internal::EvaluatedPoint* q : {&x, &trial}) {
    ASSERT_TRUE(model.EvaluateValues(*q));
    ASSERT_TRUE(model.EvaluateDerivatives(*q));
  }
  ASSERT_NE(x.jacobian, trial.jacobian);
  RecordingBackend backend;
  internal::LinearizedLp lp(model, backend, /*elastic=*/true);
  ASSERT_TRUE(lp.Load(x));
  internal::EvaluatedPoint shifted = trial;
  shifted.jacobian = x.jacobian;
  ASSERT_TRUE(lp.Relinearize(shifted));
  const std::vector<int> positions = backend.positions;
  const std::vector<double> values = backend.values, row_lower = backend.row_lower,
                            row_upper = backend.row_upper;
  ASSERT_FALSE(values.empty());
  ASSERT_TRUE(lp.Relinearize(x));  // something else in between
  ASSERT_TRUE(lp.Relinearize(trial, x.jacobian));
  EXPECT_EQ(backend.positions, positions);
  EXPECT_EQ(backend.values, values);
  EXPECT_EQ(backend.row_lower, row_lower);
  EXPECT_EQ(backend.row_upper, row_upper);
  // And it is not the LP at the trial point itself.
  ASSERT_TRUE(lp.Relinearize(trial));
  EXPECT_NE(backend.values, values);
}

// A chain: max sum x_j, x_j in [0, 2], rows x_j + x_{j+1} + 0.1 x_j^2 <= c_j
// (c_j between 1.3 and 1.7), like a path's segments and blends: each column
// meets only its two rows. Its LP from the slack basis pivots along the
// whole chain.
class ChainProblem : public Problem {
 public:
  explicit ChainProblem(int n) : n_(n) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return n_ - 1; }
  void variable_bounds(std::span<double> lo, std::span<double> up) const override {
    std::fill(lo.begin(), lo.end(), 0.0);
    std::fill(up.begin(), up.end(), 2.0);
  }
  void constraint_bounds(std::span<double> lo, std::span<double> up) const override {
    for (int i = 0; i + 1 < n_; ++i) {
      lo[i] = -kInfinity;
      up[i] = 1.5 + 0.2 * std::sin(0.7 * i);
    }
  }
  bool objective_is_linear() const override { return true; }
  EvalStatus objective(std::span<const double> x, double& v) const override {
    v = 0.0;
    for (double xi : x) v -= xi;
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double>, std::span<double> g) const override {
    std::fill(g.begin(), g.end(), -1.0);
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    for (int i = 0; i + 1 < n_; ++i) g[i] = x[i] + x[i + 1] + 0.1 * x[i] * x[i];
    return EvalStatus::kOk;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p;
    for (int i = 0; i + 1 < n_; ++i) {
      p.rows.insert(p.rows.end(), {i, i});
      p.cols.insert(p.cols.end(), {i, i + 1});
    }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    for (int i = 0; i + 1 < n_; ++i) {
      v[2 * i] = 1.0 + 0.2 * x[i];
      v[2 * i + 1] = 1.0;
    }
    return EvalStatus::kOk;
  }

 private:
  int n_;
};

// The chain's LP at `at` (elastic, the model's box, weight 1, penalty 10),
// loaded on `backend`.
std::unique_ptr<internal::LinearizedLp> PreparedChainLp(const internal::NlpModel& model,
                                                        LpBackend& backend,
                                                        const internal::EvaluatedPoint& at) {
  auto lp = std::make_unique<internal::LinearizedLp>(model, backend, /*elastic=*/true);
  EXPECT_TRUE(lp->Load(at));
  EXPECT_TRUE(lp->SetBox(model.x_lower(), model.x_upper()));
  EXPECT_TRUE(lp->SetObjective(at.gradient, 1.0, 10.0));
  return lp;
}

double Sum(std::span<const double> v) {
  double s = 0.0;
  for (double e : v) s += e;
  return s;
}

// TrustRegionOptions::first_lp_windows: the bases of window LPs (the
// columns in breadth-first order, here the chain's own) joined into one
// are (nearly) the full LP's optimal basis, so the full LP then needs few
// pivots, and it ends at the same optimum as from the slack basis.
TEST(LinearizedLp, WindowBasisLeavesTheFullLpFewPivots) {
  constexpr int kN = 3000;
  ChainProblem chain(kN);
  internal::NlpModel model(chain, {});
  ASSERT_TRUE(model.error().empty()) << model.error();
  internal::EvaluatedPoint x;
  x.x.assign(kN, 0.1);
  ASSERT_TRUE(model.EvaluateValues(x));
  ASSERT_TRUE(model.EvaluateDerivatives(x));
  ASSERT_TRUE(model.IsFeasible(x));
  LpSolveOptions cold;
  cold.warm_start = false;
  auto slack_backend = MakeClpBackend();
  auto slack = PreparedChainLp(model, *slack_backend, x);
  ASSERT_EQ(slack->Solve(cold), LpStatus::kOptimal);
  const int slack_pivots = slack->last_iterations();
  ASSERT_GT(slack_pivots, kN / 4);

  auto backend = MakeClpBackend();
  auto lp = PreparedChainLp(model, *backend, x);
  // One window is no windows: the backend is left as it was.
  EXPECT_FALSE(lp->WindowBasis(x, x.gradient, 1.0, 10.0, kN, 20, internal::WindowStart::kSlack));
  EXPECT_EQ(lp->total_iterations(), 0);
  internal::WindowBasisStats stats;
  ASSERT_TRUE(lp->WindowBasis(x, x.gradient, 1.0, 10.0, 200, 20, internal::WindowStart::kSlack, &stats));
  EXPECT_EQ(stats.windows, 15);
  EXPECT_GT(stats.pivots, 0);
  EXPECT_EQ(lp->total_iterations(), stats.pivots);  // counted as LP work
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_LT(lp->last_iterations(), slack_pivots / 10)
      << "from the windows' basis " << lp->last_iterations() << " pivots, from slacks " << slack_pivots;
  EXPECT_NEAR(Sum(lp->x()), Sum(slack->x()), 1e-9 * kN);
  EXPECT_NEAR(lp->ElasticSum(), 0.0, 1e-12);
}

// TrustRegionOptions::relinearized_window_pivots: after a step
// the windows start from the last LP's basis restricted to them, so they
// pivot far less than from their slack bases, and the full LP at the new
// point then needs few pivots and ends at its own optimum (that of a cold
// solve of the same LP).
TEST(LinearizedLp, WindowsFromTheCurrentBasisStartWhereTheLastLpEnded) {
  constexpr int kN = 3000;
  ChainProblem chain(kN);
  internal::NlpModel model(chain, {});
  ASSERT_TRUE(model.error().empty()) << model.error();
  const auto evaluated = [&](std::vector<double> at) {
    internal::EvaluatedPoint q;
    q.x = std::move(at);
    EXPECT_TRUE(model.EvaluateValues(q));
    EXPECT_TRUE(model.EvaluateDerivatives(q));
    return q;
  };
  LpSolveOptions cold;
  cold.warm_start = false;
  const internal::EvaluatedPoint x = evaluated(std::vector<double>(kN, 0.1));
  auto backend = MakeClpBackend();
  auto lp = PreparedChainLp(model, *backend, x);
  ASSERT_EQ(lp->Solve(cold), LpStatus::kOptimal);
  // Half way to the LP's point: a new linearization, near the old one.
  std::vector<double> half = lp->Point();
  for (int j = 0; j < kN; ++j) half[j] = 0.5 * (half[j] + x.x[j]);
  const internal::EvaluatedPoint y = evaluated(half);
  ASSERT_TRUE(lp->Relinearize(y));
  ASSERT_TRUE(lp->SetObjective(y.gradient, 1.0, 10.0));

  auto reference_backend = MakeClpBackend();
  auto reference = PreparedChainLp(model, *reference_backend, y);
  ASSERT_EQ(reference->Solve(cold), LpStatus::kOptimal);
  auto slack_backend = MakeClpBackend();
  auto slack = PreparedChainLp(model, *slack_backend, y);
  internal::WindowBasisStats from_slack, from_basis;
  ASSERT_TRUE(slack->WindowBasis(y, y.gradient, 1.0, 10.0, 200, 20, internal::WindowStart::kSlack,
                                 &from_slack));
  ASSERT_TRUE(lp->WindowBasis(y, y.gradient, 1.0, 10.0, 200, 20,
                              internal::WindowStart::kCurrentBasis, &from_basis));
  EXPECT_EQ(from_basis.windows, 15);
  EXPECT_LT(2 * from_basis.pivots, from_slack.pivots)
      << "from the last basis " << from_basis.pivots << ", from slacks " << from_slack.pivots;
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_LT(lp->last_iterations(), kN / 10);
  EXPECT_NEAR(Sum(lp->x()), Sum(reference->x()), 1e-9 * kN);
  EXPECT_NEAR(lp->ElasticSum(), 0.0, 1e-12);
}

// The best feasible point is kept with its values only: its Jacobian was
// 11 MB at 1e5 path segments, held through every later LP. Better points
// replace it, worse and infeasible ones do not.
TEST(SolveContext, BestPointKeepsValuesNotDerivatives) {
  SmallProblem p = testing::Disk();
  internal::NlpModel model(p, {});
  ASSERT_TRUE(model.error().empty()) << model.error();
  const SolverOptions options;
  auto backend = MakeClpBackend();
  SolveResult result;
  internal::SolveContext ctx(model, options, *backend, result);
  const auto evaluated = [&](std::vector<double> at) {
    internal::EvaluatedPoint q;
    q.x = std::move(at);
    EXPECT_TRUE(model.EvaluateValues(q));
    EXPECT_TRUE(model.EvaluateDerivatives(q));
    return q;
  };
  ctx.OfferBest(evaluated({0.6, 0.0}));
  ASSERT_TRUE(ctx.has_best);
  EXPECT_EQ(ctx.best.x, (std::vector<double>{0.6, 0.0}));
  EXPECT_TRUE(ctx.best.has_values);
  EXPECT_FALSE(ctx.best.has_derivatives);
  EXPECT_TRUE(ctx.best.jacobian.empty());
  EXPECT_EQ(ctx.best.g.size(), static_cast<std::size_t>(model.m()));
  ctx.OfferBest(evaluated({0.2, 0.0}));  // feasible but worse (f = -x - y)
  EXPECT_EQ(ctx.best.x[0], 0.6);
  ctx.OfferBest(evaluated({2.0, 2.0}));  // better but outside the disk
  EXPECT_EQ(ctx.best.x[0], 0.6);
  ctx.OfferBest(evaluated({0.7, 0.1}));
  EXPECT_EQ(ctx.best.x, (std::vector<double>{0.7, 0.1}));
  // Its derivatives, evaluated again where they are needed, are the ones
  // the point had.
  internal::EvaluatedPoint again = ctx.best;
  ASSERT_TRUE(model.EvaluateDerivatives(again));
  EXPECT_EQ(again.jacobian, evaluated({0.7, 0.1}).jacobian);
}

TEST(Dapa, ConvergesToTangentPointOfCurvedRow) {
  SmallProblem p = testing::Hyperbola();
  SolverOptions o = Options(Algorithm::kDapa);
  o.restoration = true;
  o.termination.kkt_tolerance = 1e-4;
  SolveResult r = Solve(p, o);
  ASSERT_TRUE(r.feasible) << r.FullReport();
  EXPECT_NEAR(r.objective, 2.0, 1e-6) << r.FullReport();
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
}

TEST(Dapa, CountsContractions) {
  // From (0,0) the first LP ignores the disk (zero row gradient) and lands
  // on the corner (2,2); |(2,2)| (2/3)^c <= 1 first holds for c = 3.
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kDapa);
  o.termination.max_iterations = 1;
  SolveResult r = Solve(p, o);
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_EQ(r.history[1].contractions, 3);
  EXPECT_NEAR(r.history[1].objective, -4.0 * std::pow(2.0 / 3.0, 3), 1e-12);
  EXPECT_EQ(r.status, SolveStatus::kIterationLimit);
  EXPECT_TRUE(r.feasible);
}

TEST(Map, HalvesOnlyViolatedRowVariablesInTheirDirection) {
  // Two independent disks: x0^2 + x1^2 <= 1 and (x2)^2 <= 1 with a big
  // step for x2 that lands feasible and x0, x1 infeasible.
  SmallProblem p;
  p.n = 3;
  p.xl = {-5, -5, -5};
  p.xu = {5, 5, 5};
  p.x0 = {0.5, 0.5, 0.0};
  p.linear_objective = true;
  p.f = [](auto x) { return -x[0] - 0.5 * x[1] - x[2]; };
  p.df = [](auto, auto d) { d[0] = -1; d[1] = -0.5; d[2] = -1; };
  p.g = {[](auto x) { return x[0] * x[0] + x[1] * x[1]; }, [](auto x) { return x[2]; }};
  p.dg = {[](auto x, auto d) { d[0] = 2 * x[0]; d[1] = 2 * x[1]; d[2] = 0; },
          [](auto, auto d) { d[0] = 0; d[1] = 0; d[2] = 1; }};
  p.gl = {-kInfinity, -kInfinity};
  p.gu = {1.0, 1.0};
  p.linear = {false, true};
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 1.0;
  o.termination.max_iterations = 1;
  o.map.halving = HalvingPolicy::kViolatedRows;
  // The first LP (linearised disk x0 + x1 <= 1.5, box +-1) goes to
  // x = (1.5, 0, 1): outside the disk; x2 = 1 satisfies its own row.
  SolveResult r = Solve(p, o);
  ASSERT_EQ(r.history.size(), 2u);
  EXPECT_FALSE(r.history[1].accepted);
  // Only x0(+) and x1(-) were halved: 2 bounds; x2 is in no violated row.
  EXPECT_EQ(r.history[1].bounds_shrunk, 2);

  o.map.halving = HalvingPolicy::kAllVariables;
  SolveResult all = Solve(p, o);
  ASSERT_EQ(all.history.size(), 2u);
  EXPECT_EQ(all.history[1].bounds_shrunk, 6);
}

TEST(Map, RecordsOneEntryPerIteration) {
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 0.5;
  SolveResult r = Solve(p, o);
  ASSERT_EQ(static_cast<int>(r.history.size()), r.iterations + 1);
  for (std::size_t k = 0; k < r.history.size(); ++k) EXPECT_EQ(r.history[k].iteration, static_cast<int>(k));
  int lp = 0;
  for (const auto& h : r.history) lp += h.lp_solves;
  EXPECT_LE(lp, r.lp_solves);  // the certificate LP is counted in the total only
}

TEST(Engine, ResetIsRejectedWhenInfeasible) {
  SmallProblem p = testing::Disk();
  // A reset that jumps outside the disk.
  p.reset_fn = [](std::span<double> x) { x[0] = 1.5; x[1] = 1.5; return true; };
  SolverOptions o = Options(Algorithm::kDapa);
  o.use_reset = true;
  o.restoration = true;
  SolveResult r = Solve(p, o);
  EXPECT_GT(r.resets_rejected, 0);
  EXPECT_EQ(r.resets_applied, 0);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-6);
  bool noted = false;
  for (const auto& h : r.history) noted |= h.reset_rejected && !h.note.empty();
  EXPECT_TRUE(noted);
}

TEST(Engine, FeasibleResetIsApplied) {
  SmallProblem p = testing::Disk();
  // Moves the point halfway back to the origin: always feasible.
  p.reset_fn = [](std::span<double> x) { x[0] *= 0.99; x[1] *= 0.99; return true; };
  SolverOptions o = Options(Algorithm::kMap);
  o.use_reset = true;
  o.termination.max_iterations = 5;
  SolveResult r = Solve(p, o);
  EXPECT_GT(r.resets_applied, 0);
  EXPECT_EQ(r.resets_rejected, 0);
}

TEST(Engine, EvaluationFailureMakesTrialInfeasible) {
  // Evaluation fails outside the square |x|,|y| <= 0.9 (a domain error):
  // DAPA must contract past it, never return a failed point.
  SmallProblem p = testing::Disk();
  p.domain = [](std::span<const double> x) { return std::abs(x[0]) <= 0.9 && std::abs(x[1]) <= 0.9; };
  SolverOptions o = Options(Algorithm::kDapa);
  o.restoration = true;
  SolveResult r = Solve(p, o);
  EXPECT_TRUE(r.feasible);
  EXPECT_LE(std::abs(r.x[0]), 0.9);
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-6);
}

TEST(Engine, EvaluationFailureAtStartIsReported) {
  SmallProblem p = testing::Disk({0.95, 0.0});
  p.domain = [](std::span<const double> x) { return std::abs(x[0]) <= 0.9; };
  SolveResult r = Solve(p, Options(Algorithm::kMap));
  EXPECT_EQ(r.status, SolveStatus::kEvaluationFailure);
  EXPECT_FALSE(r.success());
}

TEST(Engine, InfeasibleStartWithoutPhase1) {
  SmallProblem p = testing::Disk({1.5, 1.5});
  SolverOptions o = Options(Algorithm::kMap);
  o.phase1 = false;
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kInfeasibleStart);
  EXPECT_NE(r.message.find("infeasible"), std::string::npos);
  EXPECT_FALSE(r.success());
}

class WrongSizes : public SmallProblem {
 public:
  int variables_override = -1;
  bool short_jacobian = false;
  bool bad_structure = false;
  int num_variables() const override {
    return variables_override >= 0 ? variables_override : SmallProblem::num_variables();
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern s = SmallProblem::jacobian_structure();
    if (bad_structure) s.cols[0] = 7;  // outside n
    return s;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    if (!short_jacobian) return SmallProblem::jacobian_values(x, v);
    v[0] = 2 * x[0];  // forgets the second entry
    return EvalStatus::kOk;
  }
};

TEST(Engine, WrongSizesAreClearErrors) {
  WrongSizes p;
  static_cast<SmallProblem&>(p) = testing::Disk();
  p.variables_override = 0;
  SolveResult r = Solve(p, Options(Algorithm::kMap));
  EXPECT_EQ(r.status, SolveStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("num_variables"), std::string::npos);
}

TEST(Engine, StructureOutsideJacobianIsAClearError) {
  WrongSizes p;
  static_cast<SmallProblem&>(p) = testing::Disk();
  p.bad_structure = true;
  SolveResult r = Solve(p, Options(Algorithm::kDapa));
  EXPECT_EQ(r.status, SolveStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("outside"), std::string::npos) << r.message;
}

TEST(Engine, JacobianValuesNotMatchingStructureIsAClearError) {
  WrongSizes p;
  static_cast<SmallProblem&>(p) = testing::Disk({0.1, 0.2});
  p.short_jacobian = true;
  SolveResult r = Solve(p, Options(Algorithm::kDapa));
  EXPECT_EQ(r.status, SolveStatus::kEvaluationFailure);
  EXPECT_NE(r.message.find("jacobian_structure"), std::string::npos) << r.message;
}

TEST(Engine, InvalidOptionsNameTheField) {
  SmallProblem p = testing::Disk();
  SolverOptions o = Options(Algorithm::kDapa);
  o.dapa.contraction_factor = 1.5;
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kInvalidOptions);
  EXPECT_NE(r.message.find("dapa.contraction_factor"), std::string::npos);
}

class StopAfter : public IterationObserver {
 public:
  explicit StopAfter(int k) : k_(k) {}
  ObserverAction OnIteration(const IterationRecord& r) override {
    ++calls;
    return r.iteration >= k_ ? ObserverAction::kStop : ObserverAction::kContinue;
  }
  int calls = 0;

 private:
  int k_;
};

TEST(Engine, ObserverCanStopTheSolve) {
  SmallProblem p = testing::Disk();
  StopAfter stop(2);
  SolverOptions o = Options(Algorithm::kMap);
  o.map.initial_step = 0.1;
  o.observers.push_back(&stop);
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kStoppedByObserver);
  EXPECT_EQ(r.history.size(), 3u);
  EXPECT_EQ(stop.calls, 3);
  EXPECT_TRUE(r.feasible);
  EXPECT_FALSE(r.success());
}

TEST(Engine, TableLoggerPrintsOneLinePerIteration) {
  SmallProblem p = testing::Disk();
  std::ostringstream out;
  SolverOptions o = Options(Algorithm::kDapa);
  TableLogger logger(out, o.algorithm);
  o.observers.push_back(&logger);
  SolveResult r = Solve(p, o);
  int lines = 0;
  for (char c : out.str()) lines += c == '\n';
  EXPECT_EQ(lines, static_cast<int>(r.history.size()) + 1);  // + header
  EXPECT_NE(r.BriefReport().find("dapa"), std::string::npos);
}

TEST(Engine, PaperStopRule) {
  // Feasible-point DAPA on the hyperbola with the paper's rule: it stops
  // when an improvement is <= 1 % of the first one.
  SmallProblem p = testing::Hyperbola({8.0, 0.9});
  SolverOptions o = Options(Algorithm::kDapa);
  o.termination.rule = StopRule::kPaper;
  SolveResult r = Solve(p, o);
  ASSERT_GE(r.history.size(), 4u) << r.FullReport();
  std::vector<double> f;
  for (const auto& h : r.history) if (h.accepted) f.push_back(h.objective);
  const std::size_t k = f.size() - 1;
  EXPECT_LE(f[k - 1] - f[k], 0.01 * (f[1] - f[2]));
  for (std::size_t i = 3; i < k; ++i) EXPECT_GT(f[i - 1] - f[i], 0.01 * (f[1] - f[2]));
}

}  // namespace
}  // namespace slp
