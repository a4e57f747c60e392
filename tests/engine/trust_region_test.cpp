// trust_region_test.cpp — the l1-penalty trust-region SLP and phase 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "slp/solver.h"
#include "test_problems.h"

namespace slp {
namespace {

using testing::SmallProblem;

SolverOptions Tr() {
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  o.termination.max_iterations = 500;
  return o;
}

TEST(TrustRegion, ConvergesFromFeasibleStartOnCurvedConstraint) {
  SmallProblem p = testing::Disk();
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-7);
  EXPECT_TRUE(r.feasible);
  EXPECT_LE(r.kkt.stationarity, 1e-6);
}

TEST(TrustRegion, ConvergesFromInfeasibleStart) {
  // Far outside the disk: the penalty pulls the iterate back.
  SmallProblem p = testing::Disk({2.0, -2.0});
  SolverOptions o = Tr();
  o.termination.kkt_tolerance = 1e-5;  // a tangent point: first-order rate
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-7);
  EXPECT_TRUE(r.feasible);
  EXPECT_FALSE(r.history[0].feasible);
}

TEST(TrustRegion, NonVertexOptimumWithNonlinearObjective) {
  // min (x-1)^2 + (y-2)^2 s.t. x + y <= 2: the LP never has (0.5, 1.5) as
  // a vertex; the radius must shrink onto it.
  SmallProblem p = testing::QuadraticNonVertex();
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.x[0], 0.5, 1e-5);
  EXPECT_NEAR(r.x[1], 1.5, 1e-5);
  EXPECT_NEAR(r.objective, 0.5, 1e-8);
}

TEST(TrustRegion, TangentPointOfHyperbola) {
  SmallProblem p = testing::Hyperbola({0.2, 0.3});  // infeasible: xy = 0.06
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 2.0, 1e-7);
}

// crash_first_lp: a first LP started from the start point's active set
// ends where the slack start ends. Hyperbola has as many rows as
// variables, so the guess is made; Disk has fewer rows, so the guess is
// skipped and the run is the slack start's, iteration for iteration.
TEST(TrustRegion, FirstLpFromTheStartsActiveSet) {
  SolverOptions crash = Tr();
  crash.trust_region.crash_first_lp = true;
  for (const std::vector<double>& start :
       std::vector<std::vector<double>>{{0.2, 0.3}, {4.0, 2.0}, {1.0, 4.5}}) {
    SmallProblem p = testing::Hyperbola(start);
    const SolveResult a = Solve(p, Tr());
    const SolveResult b = Solve(p, crash);
    EXPECT_EQ(b.status, SolveStatus::kConverged) << b.FullReport();
    EXPECT_NEAR(b.objective, a.objective, 1e-9);
    EXPECT_NEAR(b.objective, 2.0, 1e-7);
  }
  SmallProblem disk = testing::Disk();
  const SolveResult a = Solve(disk, Tr());
  const SolveResult b = Solve(disk, crash);
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.iterations, a.iterations);
  EXPECT_EQ(b.lp_iterations, a.lp_iterations);
  EXPECT_EQ(b.objective, a.objective);
}

// backtrack_rejected_steps: from (0.2, 0.3) the first steps overshoot the
// disk; half or a quarter of the LP step is taken instead of a new LP in a
// smaller box. Same optimum, fewer LPs (18 against 24 when measured).
TEST(TrustRegion, BacktrackingTakesPartOfARejectedStep) {
  SmallProblem p = testing::Disk({0.2, 0.3});
  SolverOptions off = Tr();
  off.trust_region.backtrack_rejected_steps = false;
  const SolveResult a = Solve(p, off);
  const SolveResult b = Solve(p, Tr());  // on by default
  ASSERT_EQ(a.status, SolveStatus::kConverged) << a.FullReport();
  ASSERT_EQ(b.status, SolveStatus::kConverged) << b.FullReport();
  EXPECT_NEAR(b.objective, -std::sqrt(2.0), 1e-7);
  EXPECT_TRUE(b.feasible);
  int backtracked = 0;
  for (const IterationRecord& rec : b.history) {
    if (rec.note.find("backtracked") == std::string::npos) continue;
    ++backtracked;
    EXPECT_TRUE(rec.accepted);
    EXPECT_GT(rec.step_norm, 0.0);
    // At most half of the box the rejected LP step was taken in.
    EXPECT_LE(rec.step_norm, 0.5 * rec.max_step_bound + 1e-12);
  }
  EXPECT_GT(backtracked, 0);
  for (const IterationRecord& rec : a.history)
    EXPECT_EQ(rec.note.find("backtracked"), std::string::npos);
  EXPECT_LT(b.lp_solves, a.lp_solves);
}

TEST(TrustRegion, InfeasibleProblemIsReportedNotLooped) {
  // x^2 + y^2 <= 1 and x + y >= 3 (linear): no feasible point.
  SmallProblem p = testing::Disk({0.0, 0.0});
  p.g.push_back([](auto x) { return x[0] + x[1]; });
  p.dg.push_back([](auto, auto d) { d[0] = 1; d[1] = 1; });
  p.gl.push_back(3.0);
  p.gu.push_back(kInfinity);
  p.linear = {false, true};
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kInfeasibleProblem) << r.FullReport();
  EXPECT_FALSE(r.success());
  EXPECT_FALSE(r.feasible);
  EXPECT_LT(r.iterations, 500);
}

TEST(TrustRegion, NonlinearlyInfeasibleProblem) {
  // x^2 + y^2 <= 1 and (x-3)^2 + y^2 <= 1: disjoint disks.
  SmallProblem p = testing::Disk({0.5, 0.0});
  p.g.push_back([](auto x) { return (x[0] - 3) * (x[0] - 3) + x[1] * x[1]; });
  p.dg.push_back([](auto x, auto d) { d[0] = 2 * (x[0] - 3); d[1] = 2 * x[1]; });
  p.gl.push_back(-kInfinity);
  p.gu.push_back(1.0);
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kInfeasibleProblem) << r.FullReport();
  EXPECT_FALSE(r.success());
  EXPECT_LT(r.iterations, 500);
}

TEST(TrustRegion, UnboundedLpEarlyOn) {
  // min -x - y with x, y free and only x^2 + y^2 <= 1: at the start (0,0)
  // the row's gradient is 0, so the LP without a box is unbounded. The
  // trust region bounds it.
  SmallProblem p = testing::Disk({0.0, 0.0});
  p.xl = {-kInfinity, -kInfinity};
  p.xu = {kInfinity, kInfinity};
  SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-7);
}

// min y  s.t.  1/x <= 100, y >= 1 (linear), x >= 0, start (1, 5). x has no
// cost and its row is slack, so the LP may put it anywhere in the box,
// including on x = 0 where the row cannot be evaluated.
SmallProblem OpenBoundProblem(int* bad_evaluations) {
  SmallProblem p;
  p.n = 2;
  p.xl = {0.0, -kInfinity};
  p.xu = {kInfinity, kInfinity};
  p.x0 = {1.0, 5.0};
  p.f = [](auto x) { return x[1]; };
  p.df = [](auto, auto d) { d[0] = 0; d[1] = 1; };
  p.linear_objective = true;
  p.g.push_back([](auto x) { return 1.0 / x[0]; });
  p.dg.push_back([](auto x, auto d) { d[0] = -1.0 / (x[0] * x[0]); d[1] = 0; });
  p.gl.push_back(-kInfinity);
  p.gu.push_back(100.0);
  p.g.push_back([](auto x) { return x[1]; });
  p.dg.push_back([](auto, auto d) { d[0] = 0; d[1] = 1; });
  p.gl.push_back(1.0);
  p.gu.push_back(kInfinity);
  p.linear = {false, true};
  p.domain = [bad_evaluations](auto x) {
    if (x[0] > 0.0) return true;
    ++*bad_evaluations;
    return false;
  };
  return p;
}

TEST(TrustRegion, OpenLowerBoundIsNeverReached) {
  int bad = 0;
  SmallProblem p = OpenBoundProblem(&bad);
  p.open_lower = {true, false};
  SolverOptions o = Tr();
  o.trust_region.initial_radius = 4.0;  // wide enough to reach x = 0 at once
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 1.0, 1e-9);
  EXPECT_GT(r.x[0], 0.01 - 1e-12);
  EXPECT_EQ(bad, 0) << "evaluated at x <= 0 although its lower bound is open";
}

// The same problem with a linear row x - y <= -4 - 1e-6 that the start
// (1, 5) misses by 1e-6 (optimum x = 0.01, y = 4.010001): the linear rows
// are met first, by an LP with no objective. In a box of 1 + |x| that LP's
// vertex had x on 0, where the row 1/x cannot be evaluated, and the solve
// ended there ("the problem cannot be evaluated at the point that
// satisfies its linear rows"); now the box starts at ten times the
// violation, and the open bound is kept at a distance.
TEST(TrustRegion, LinearRowsAreMetNearAnInfeasibleStart) {
  int bad = 0;
  SmallProblem p = OpenBoundProblem(&bad);
  p.open_lower = {true, false};
  p.g.push_back([](auto x) { return x[0] - x[1]; });
  p.dg.push_back([](auto, auto d) { d[0] = 1; d[1] = -1; });
  p.gl.push_back(-kInfinity);
  p.gu.push_back(-4.0 - 1e-6);
  p.linear.push_back(true);
  SolveResult r = Solve(p, Tr());
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 4.010001, 1e-8);
  EXPECT_NEAR(r.x[0], 0.01, 1e-9);
  EXPECT_EQ(bad, 0) << "evaluated at x <= 0 although its lower bound is open";
}

TEST(TrustRegion, ClosedLowerBoundMayBeStepOnto) {
  // The same problem without the declaration: the LP does step onto x = 0
  // (which is what makes the test above meaningful); the solve survives it.
  int bad = 0;
  SmallProblem p = OpenBoundProblem(&bad);
  SolverOptions o = Tr();
  o.trust_region.initial_radius = 4.0;
  SolveResult r = Solve(p, o);
  EXPECT_GT(bad, 0);
  EXPECT_TRUE(r.feasible) << r.FullReport();
}

TEST(Dapa, UnboundedLpFallsBackToBoxAndSaysSo) {
  SmallProblem p = testing::Disk({0.0, 0.0});
  p.xl = {-kInfinity, -kInfinity};
  p.xu = {kInfinity, kInfinity};
  SolverOptions o;
  o.algorithm = Algorithm::kDapa;
  o.restoration = true;
  o.termination.max_iterations = 200;
  SolveResult r = Solve(p, o);
  ASSERT_GE(r.history.size(), 2u);
  EXPECT_NE(r.history[1].note.find("unbounded"), std::string::npos);
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.objective, -std::sqrt(2.0), 1e-5);
}

TEST(Phase1, MapAndDapaStartFromAnInfeasiblePoint) {
  for (Algorithm a : {Algorithm::kMap, Algorithm::kDapa}) {
    SmallProblem p = testing::Hyperbola({0.2, 0.3});
    SolverOptions o;
    o.algorithm = a;
    o.restoration = true;
    o.termination.kkt_tolerance = 1e-4;
    SolveResult r = Solve(p, o);
    EXPECT_TRUE(r.feasible) << ToString(a) << "\n" << r.FullReport();
    EXPECT_NEAR(r.objective, 2.0, 1e-5) << ToString(a);
    bool saw_phase1 = false;
    for (const auto& h : r.history) saw_phase1 |= h.phase1;
    EXPECT_TRUE(saw_phase1);
  }
}

TEST(Phase1, InfeasibleProblemEndsWithClearStatus) {
  SmallProblem p = testing::Disk({0.5, 0.0});
  p.g.push_back([](auto x) { return (x[0] - 3) * (x[0] - 3) + x[1] * x[1]; });
  p.dg.push_back([](auto x, auto d) { d[0] = 2 * (x[0] - 3); d[1] = 2 * x[1]; });
  p.gl.push_back(-kInfinity);
  p.gu.push_back(1.0);
  SolverOptions o;
  o.algorithm = Algorithm::kMap;
  SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kInfeasibleProblem) << r.FullReport();
  EXPECT_FALSE(r.success());
}

TEST(TrustRegion, RecordsPenaltyAndRadius) {
  SmallProblem p = testing::Disk({2.0, -2.0});
  SolveResult r = Solve(p, Tr());
  ASSERT_GE(r.history.size(), 2u);
  for (std::size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_GT(r.history[k].penalty, 0.0);
    EXPECT_GT(r.history[k].max_step_bound, 0.0);
    EXPECT_EQ(r.history[k].iteration, static_cast<int>(k));
  }
}

// min x s.t. (x - 2)^2 >= 1 on [0, 10]: the feasible set is [0, 1] and
// [3, 10]; from 5 a local method stops at the local minimum 3.
SmallProblem TwoBranches() {
  SmallProblem p;
  p.n = 1;
  p.xl = {0.0};
  p.xu = {10.0};
  p.x0 = {5.0};
  p.f = [](std::span<const double> x) { return x[0]; };
  p.df = [](std::span<const double>, std::span<double> d) { d[0] = 1.0; };
  p.linear_objective = true;
  p.g = {[](std::span<const double> x) { return (x[0] - 2.0) * (x[0] - 2.0); }};
  p.dg = {[](std::span<const double> x, std::span<double> d) { d[0] = 2.0 * (x[0] - 2.0); }};
  p.gl = {1.0};
  p.gu = {1e30};
  return p;
}

TEST(TrustRegion, StopsAtTheLocalMinimumOfItsBranch) {
  SmallProblem p = TwoBranches();
  const SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 3.0, 1e-8);
  EXPECT_EQ(r.local_minima_left, 0);
}

TEST(TrustRegion, LeavesALocalMinimumThroughTheProblemHook) {
  SmallProblem p = TwoBranches();
  int calls = 0;
  p.leave_fn = [&calls](std::span<double> x) {
    ++calls;
    if (x[0] <= 2.0) return false;  // already on the lower branch
    x[0] = 0.5;
    return true;
  };
  const SolveResult r = Solve(p, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 0.0, 1e-8);
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.local_minima_left, 1);
  EXPECT_EQ(calls, 2);  // the second call, at 0, offers nothing
  bool recorded = false;
  for (const IterationRecord& rec : r.history)
    recorded = recorded || rec.note.find("left a local minimum") != std::string::npos;
  EXPECT_TRUE(recorded);
  EXPECT_NE(r.FullReport().find("local minima left"), std::string::npos);
}

TEST(TrustRegion, HookPointsThatAreInfeasibleOrWorseAreIgnored) {
  for (double offered : {2.0, 7.0, 3.0}) {  // infeasible, higher f, same f
    SmallProblem p = TwoBranches();
    p.leave_fn = [offered](std::span<double> x) {
      x[0] = offered;
      return true;
    };
    const SolveResult r = Solve(p, Tr());
    EXPECT_EQ(r.status, SolveStatus::kConverged) << offered;
    EXPECT_NEAR(r.objective, 3.0, 1e-8) << offered;
    EXPECT_EQ(r.local_minima_left, 0) << offered;
  }
  SmallProblem throws = TwoBranches();
  throws.leave_fn = [](std::span<double>) -> bool { throw std::runtime_error("hook"); };
  const SolveResult r = Solve(throws, Tr());
  EXPECT_EQ(r.status, SolveStatus::kConverged);
  EXPECT_NEAR(r.objective, 3.0, 1e-8);
}

// The solve from the offered point is kept only if it ends certified:
// here the iteration limit leaves it no iteration, so the first KKT point
// is returned, converged, as if the hook had not been asked.
TEST(TrustRegion, UncertifiedSecondSolveGivesBackTheFirstPoint) {
  SmallProblem p = TwoBranches();
  const SolveResult plain = Solve(p, Tr());
  ASSERT_EQ(plain.status, SolveStatus::kConverged);
  p.leave_fn = [](std::span<double> x) {
    x[0] = 0.5;
    return true;
  };
  SolverOptions o = Tr();
  o.termination.max_iterations = plain.iterations + 1;  // room for the jump only
  const SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, 3.0, 1e-8);
  EXPECT_EQ(r.local_minima_left, 0);
  EXPECT_EQ(r.history.back().note, "left a local minimum (problem hook)");
}

// When the first point is not certified either, giving it back would
// return the higher of two uncertified points: the lower feasible point
// found after the move is returned instead, and said so. Here the row's
// derivative is wrong (0) near the first branch's minimum 3, so no
// certificate holds there (and radii up to 0.5 keep the solve from
// stepping over the gap itself); the hook moves to 0.5 and the iteration
// limit leaves the solve from there no iteration.
TEST(TrustRegion, UncertifiedFirstPointGivesWayToTheLowerPointAfterTheMove) {
  SmallProblem p = TwoBranches();
  p.dg = {[](std::span<const double> x, std::span<double> d) {
    d[0] = std::abs(x[0] - 3.0) < 1e-3 ? 0.0 : 2.0 * (x[0] - 2.0);
  }};
  SolverOptions o = Tr();
  o.trust_region.initial_radius = o.trust_region.max_radius = 0.5;
  const SolveResult plain = Solve(p, o);
  ASSERT_EQ(plain.status, SolveStatus::kStalled) << plain.FullReport();
  ASSERT_NEAR(plain.objective, 3.0, 1e-3);
  p.leave_fn = [](std::span<double> x) {
    if (x[0] <= 2.0) return false;
    x[0] = 0.5;
    return true;
  };
  o.termination.max_iterations = plain.iterations + 1;  // room for the jump only
  const SolveResult r = Solve(p, o);
  EXPECT_EQ(r.status, SolveStatus::kStalled) << r.FullReport();
  EXPECT_TRUE(r.feasible);
  EXPECT_NEAR(r.objective, 0.5, 1e-12);
  EXPECT_NEAR(r.x[0], 0.5, 1e-12);
  EXPECT_NE(r.message.find("before the problem hook's move failed the KKT test"), std::string::npos)
      << r.message;
}

TEST(TrustRegion, NoEscapesWhenTurnedOffAndNegativeCountIsInvalid) {
  SmallProblem p = TwoBranches();
  int calls = 0;
  p.leave_fn = [&calls](std::span<double> x) {
    ++calls;
    x[0] = 0.5;
    return true;
  };
  SolverOptions o = Tr();
  o.trust_region.max_local_minimum_escapes = 0;
  const SolveResult r = Solve(p, o);
  EXPECT_NEAR(r.objective, 3.0, 1e-8);
  EXPECT_EQ(calls, 0);
  o.trust_region.max_local_minimum_escapes = -1;
  const SolveResult bad = Solve(p, o);
  EXPECT_EQ(bad.status, SolveStatus::kInvalidOptions);
  EXPECT_NE(bad.message.find("max_local_minimum_escapes"), std::string::npos);
}

// SmallProblem with a sparse Jacobian: row i depends on columns cols[i].
class SparseSmallProblem : public testing::SmallProblem {
 public:
  std::vector<std::vector<int>> cols;
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p;
    for (std::size_t i = 0; i < cols.size(); ++i)
      for (int j : cols[i]) {
        p.rows.push_back(static_cast<int>(i));
        p.cols.push_back(j);
      }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    std::vector<double> row(n);
    std::size_t k = 0;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      dg[i](x, row);
      for (int j : cols[i]) v[k++] = row[j];
    }
    return EvalStatus::kOk;
  }
};

// min sum x s.t. (x_0 - 2)^2 >= 1 and x_k >= x_{k-1} / 2 (k = 1..7) on
// [0, 10]: from 5 the trust region stops at x_0 = 3, x_k = 3 / 2^k; the
// hook moves x_0 to 0.5 and the optimum is 0. After the move only x_0 and
// its two rings of neighbours (x_1, x_2) keep their box; x_3..x_7 start
// settled and must still get to 0.
SparseSmallProblem ChainWithTwoBranches() {
  SparseSmallProblem p;
  p.n = 8;
  p.xl.assign(8, 0.0);
  p.xu.assign(8, 10.0);
  p.x0.assign(8, 5.0);
  p.linear_objective = true;
  p.f = [](std::span<const double> x) {
    double s = 0.0;
    for (double v : x) s += v;
    return s;
  };
  p.df = [](std::span<const double>, std::span<double> d) { std::fill(d.begin(), d.end(), 1.0); };
  p.g = {[](std::span<const double> x) { return (x[0] - 2.0) * (x[0] - 2.0); }};
  p.dg = {[](std::span<const double> x, std::span<double> d) {
    std::fill(d.begin(), d.end(), 0.0);
    d[0] = 2.0 * (x[0] - 2.0);
  }};
  p.cols = {{0}};
  p.linear = {false};
  for (int k = 1; k < 8; ++k) {
    p.g.push_back([k](std::span<const double> x) { return x[k] - 0.5 * x[k - 1]; });
    p.dg.push_back([k](std::span<const double>, std::span<double> d) {
      std::fill(d.begin(), d.end(), 0.0);
      d[k] = 1.0;
      d[k - 1] = -0.5;
    });
    p.cols.push_back({k - 1, k});
    p.linear.push_back(true);
  }
  p.gl.assign(8, 0.0);
  p.gl[0] = 1.0;
  p.gu.assign(8, kInfinity);
  p.leave_fn = [](std::span<double> x) {
    if (x[0] <= 2.0) return false;
    x[0] = 0.5;
    return true;
  };
  return p;
}

TEST(TrustRegion, SolveAfterTheHookMovesTheSettledColumnsToo) {
  std::vector<int> iterations;
  for (double scale : {1e-6, 1e-2, 1.0}) {
    SparseSmallProblem p = ChainWithTwoBranches();
    SolverOptions o = Tr();
    o.trust_region.adaptive_scaling = true;  // the box scales are its (pathplan's default)
    o.trust_region.escape_settled_scale = scale;
    o.trust_region.escape_local_rings = 0;  // straight to the full solve
    const SolveResult r = Solve(p, o);
    ASSERT_EQ(r.status, SolveStatus::kConverged) << scale << "\n" << r.FullReport();
    EXPECT_EQ(r.local_minima_left, 1) << scale;
    EXPECT_NEAR(r.objective, 0.0, 1e-8) << scale;
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(r.x[k], 0.0, 1e-8) << scale << " x" << k;
    iterations.push_back(r.iterations);
  }
  // Settled boxes start small and double as the steps reach their edges:
  // the tinier they start, the longer x_3..x_7 take.
  EXPECT_GT(iterations[0], iterations[2]);
  SparseSmallProblem p = ChainWithTwoBranches();
  p.leave_fn = nullptr;
  const SolveResult stay = Solve(p, Tr());
  ASSERT_EQ(stay.status, SolveStatus::kConverged);
  EXPECT_NEAR(stay.objective, 3.0 * (2.0 - 1.0 / 128.0), 1e-7);
}

// Before the full solve, the moved column and its rings of neighbours are
// solved alone: with 2 rings that is x_0..x_2 (x_3 holds them up: the full
// solve finishes), with 10 all of x, whose optimum is then certified at
// once.
TEST(TrustRegion, HookMoveIsFirstSolvedAroundTheMovedColumns) {
  const auto has_note = [](const SolveResult& r, const std::string& text) {
    for (const IterationRecord& rec : r.history)
      if (rec.note == text) return true;
    return false;
  };
  SolverOptions o = Tr();
  o.trust_region.adaptive_scaling = true;
  o.trust_region.escape_local_rings = 2;
  const SolveResult near = Solve(ChainWithTwoBranches(), o);
  ASSERT_EQ(near.status, SolveStatus::kConverged) << near.FullReport();
  EXPECT_NEAR(near.objective, 0.0, 1e-8);
  EXPECT_EQ(near.local_minima_left, 1);
  bool local = false;
  for (const IterationRecord& rec : near.history)
    local = local || rec.note.rfind("re-solved around the move (3 columns", 0) == 0;
  EXPECT_TRUE(local) << near.FullReport();
  EXPECT_EQ(near.history.back().note.find("re-solved"), std::string::npos);
  o.trust_region.escape_local_rings = 10;
  const SolveResult all = Solve(ChainWithTwoBranches(), o);
  ASSERT_EQ(all.status, SolveStatus::kConverged) << all.FullReport();
  EXPECT_NEAR(all.objective, 0.0, 1e-8);
  EXPECT_EQ(all.local_minima_left, 1);
  EXPECT_EQ(all.history.back().note.rfind("re-solved around the move (8 columns", 0), 0u)
      << all.history.back().note;
  EXPECT_TRUE(has_note(all, "left a local minimum (problem hook)"));
  o.trust_region.escape_local_rings = -1;
  EXPECT_EQ(Solve(ChainWithTwoBranches(), o).status, SolveStatus::kInvalidOptions);
}

TEST(TrustRegion, EscapeSettledScaleOutsideZeroOneIsInvalid) {
  for (double scale : {0.0, -1.0, 1.5}) {
    SolverOptions o = Tr();
    o.trust_region.escape_settled_scale = scale;
    const SolveResult r = Solve(TwoBranches(), o);
    EXPECT_EQ(r.status, SolveStatus::kInvalidOptions) << scale;
    EXPECT_NE(r.message.find("escape_settled_scale"), std::string::npos) << r.message;
  }
}

// 1000 independent corners min x_2k + x_2k+1 s.t. x_2k x_2k+1 >= 1 on
// [0.1, 10], all but one started 1e-4..7e-4 off their optimum (1, 1); the
// last, weighted 1e-4 in f, at (2, 0.5). f creeps from the first step, so
// the early polish runs at once; its Newton step settles every corner but
// the last, whose step runs through its bound, so that corner is frozen
// (a partial polish). The frozen corner is then solved alone (two
// columns) and the point passes the KKT test: the answer.
SparseSmallProblem ManyCornersOneFar() {
  SparseSmallProblem p;
  const int corners = 1000;
  const int last = corners - 1;
  constexpr double kWeight = 1e-4;
  p.n = 2 * corners;
  p.xl.assign(p.n, 0.1);
  p.xu.assign(p.n, 10.0);
  p.x0.resize(p.n);
  for (int k = 0; k < last; ++k) {
    const double a = 1.0 + 1e-4 * (1 + k % 7);
    p.x0[2 * k] = a;
    p.x0[2 * k + 1] = 1.0 / a;
  }
  p.x0[2 * last] = 2.0;
  p.x0[2 * last + 1] = 0.5;
  p.linear_objective = true;
  const int n = p.n;
  p.f = [n](std::span<const double> x) {
    double s = 0.0;
    for (int j = 0; j < n - 2; ++j) s += x[j];
    return s + kWeight * (x[n - 2] + x[n - 1]);
  };
  p.df = [n](std::span<const double>, std::span<double> d) {
    std::fill(d.begin(), d.end(), 1.0);
    d[n - 2] = d[n - 1] = kWeight;
  };
  for (int k = 0; k < corners; ++k) {
    p.g.push_back([k](std::span<const double> x) { return x[2 * k] * x[2 * k + 1]; });
    p.dg.push_back([k](std::span<const double> x, std::span<double> d) {
      d[2 * k] = x[2 * k + 1];
      d[2 * k + 1] = x[2 * k];
    });
    p.cols.push_back({2 * k, 2 * k + 1});
    p.linear.push_back(false);
  }
  p.gl.assign(corners, 1.0);
  p.gu.assign(corners, kInfinity);
  return p;
}

TEST(TrustRegion, FrozenCornersOfAPartialPolishAreSolvedAlone) {
  const SparseSmallProblem p = ManyCornersOneFar();
  const double optimum = 2.0 * 999 + 2e-4;
  SolverOptions o = Tr();
  o.trust_region.adaptive_scaling = true;  // partial polishes need it
  const SolveResult r = Solve(p, o);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_NEAR(r.objective, optimum, 1e-7);  // 1000 rows each met to 1e-11
  for (int j = 0; j < p.n; ++j) EXPECT_NEAR(r.x[j], 1.0, 1e-6) << j;
  bool local = false;
  for (const IterationRecord& rec : r.history)
    local = local || rec.note.find("frozen corners re-solved (2 columns") != std::string::npos;
  EXPECT_TRUE(local) << r.FullReport();
  // Without it (measured: the radius falls below its minimum at f =
  // 1998.00025, KKT test failed) no better, and not sooner.
  o.trust_region.frozen_corner_rings = 0;
  const SolveResult plain = Solve(p, o);
  for (const IterationRecord& rec : plain.history)
    EXPECT_EQ(rec.note.find("frozen corners"), std::string::npos);
  EXPECT_GE(plain.objective, r.objective - 1e-9);
  EXPECT_TRUE(plain.status != SolveStatus::kConverged || plain.iterations > r.iterations)
      << plain.FullReport();
  o.trust_region.frozen_corner_rings = -1;
  const SolveResult bad = Solve(p, o);
  EXPECT_EQ(bad.status, SolveStatus::kInvalidOptions);
  EXPECT_NE(bad.message.find("frozen_corner_rings"), std::string::npos) << bad.message;
}

}  // namespace
}  // namespace slp
