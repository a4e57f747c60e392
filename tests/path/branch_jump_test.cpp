// The feasible set of the path problem is not connected in one segment's
// time: a short segment between slower ones is feasible near their speed
// (the fast branch) and again only far above it (the slow branch).
// PathProblem::JumpToFastBranches moves such segments, FeasibleStart ends
// with it, and the trust region asks for it after converging
// (Problem::leave_local_minimum), together with
// PathProblem::SearchNeighbourhoods (a short segment down, its neighbours
// up: local minima of a connected part of the set).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "slp/path/generator.h"
#include "slp/path/path_problem.h"
#include "slp/solver.h"

namespace slp::path {
namespace {

using Eigen::Vector3d;

// 50, 5 and 50 cm along x, no rotation, K_v = 40 cm/s, K_a = 20 cm/s^2.
PathSpec LongShortLong() {
  PathSpec s;
  s.name = "long-short-long";
  s.positions = {Vector3d(0, 0, 0), Vector3d(50, 0, 0), Vector3d(55, 0, 0),
                 Vector3d(105, 0, 0)};
  s.axes = {Vector3d::UnitZ(), Vector3d::UnitZ(), Vector3d::UnitZ()};
  s.angles = {0.0, 0.0, 0.0};
  s.limits = {40.0, 20.0, 1.0, 1.0};
  return s;
}

// T = 3, 3, 3 with every tau at its cap 3/4: feasible (blend 1 changes the
// speed from 50/3 to 5/3 over 1.5 s, 10 cm/s^2). The short segment is on
// its slow branch: at T_2 = 1 the change 35/3 over 0.5 s is 23.3 cm/s^2,
// over the limit, while near T_2 = 0.3 (the neighbours' speed) it is 0.
std::vector<double> SlowMiddle() { return {3.0, 3.0, 3.0, 0.75, 0.75, 0.75, 0.75}; }

// The trust region with the engine's defaults (not pathplan's), and up to
// `escapes` problem-hook moves.
SolveResult SolveTrustRegion(const PathProblem& problem, int escapes = 2) {
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  o.termination.max_iterations = 500;
  o.trust_region.max_local_minimum_escapes = escapes;
  return Solve(problem, o);
}

TEST(BranchJump, MovesAShortSegmentOffItsSlowBranch) {
  const PathProblem problem(LongShortLong());
  std::vector<double> x = SlowMiddle();
  ASSERT_EQ(problem.MaxRelativeViolation(x), 0.0);
  EXPECT_EQ(problem.JumpToFastBranches(x, 1.0), 1);
  // The lower edge of the fast branch: 2 (5/t - 50/3) / t = 20, i.e.
  // 20 t^2 + (100/3) t - 10 = 0.
  const double edge = (-100.0 / 3.0 + std::sqrt(10000.0 / 9.0 + 800.0)) / 40.0;
  EXPECT_NEAR(x[1], edge, 1e-9);
  EXPECT_EQ(x[0], 3.0);  // the long segments are connected to lower times
  EXPECT_EQ(x[2], 3.0);
  EXPECT_NEAR(x[4], edge / 4.0, 1e-12);  // blends 1 and 2 at their caps
  EXPECT_NEAR(x[5], edge / 4.0, 1e-12);
  EXPECT_EQ(x[3], 0.75);  // blends away from the segment as they were
  EXPECT_EQ(x[6], 0.75);
  EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
  // At the edge there is no other branch below.
  EXPECT_EQ(problem.JumpToFastBranches(x, 1.0), 0);
  const std::vector<double> before = x;
  EXPECT_EQ(problem.JumpToFastBranches(x, 1.0), 0);
  EXPECT_EQ(x, before);
}

TEST(BranchJump, TighterRatioKeepsTheBlendsBelowIt) {
  const PathProblem problem(LongShortLong());
  std::vector<double> x = SlowMiddle();
  EXPECT_EQ(problem.JumpToFastBranches(x, 0.9), 1);
  EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
  // 2 (5/t - 50/3) / t = 18 at the edge.
  const double edge = (-100.0 / 3.0 + std::sqrt(10000.0 / 9.0 + 720.0)) / 36.0;
  EXPECT_NEAR(x[1], edge, 1e-9);
}

// 50 cm along x, 5 cm along x, 5 cm at 10 degrees, 50 cm at 10 degrees:
// the two short segments leave their slow branch together (neither can
// alone: the corner between them would need the other's speed), and the
// lower edge of their fast branch is the corner's: at T for both, its
// acceleration is 2 (5/T) sin 5deg / (2 T/4) = 20 sin 5deg / T^2, the
// limit 20 at T = sqrt(sin 5deg). JumpWindow skips the factors a corner
// inside the window rules out (its acceleration goes as 1/factor^2); the
// edge must still be found where it is.
TEST(BranchJump, TwoShortSegmentsMoveTogetherToTheirCornersEdge) {
  const double turn = 10.0 * std::acos(-1.0) / 180.0;
  const Vector3d along(std::cos(turn), std::sin(turn), 0.0);
  PathSpec s;
  s.name = "long-short-corner-short-long";
  s.positions = {Vector3d(0, 0, 0), Vector3d(50, 0, 0), Vector3d(55, 0, 0),
                 Vector3d(55, 0, 0) + 5.0 * along, Vector3d(55, 0, 0) + 55.0 * along};
  s.axes = std::vector<Vector3d>(4, Vector3d::UnitZ());
  s.angles = {0.0, 0.0, 0.0, 0.0};
  s.limits = {40.0, 20.0, 1.0, 1.0};
  const PathProblem problem(s);
  std::vector<double> x = {3.0, 3.0, 3.0, 3.0, 0.75, 0.75, 0.75, 0.75, 0.75};
  ASSERT_EQ(problem.MaxRelativeViolation(x), 0.0);
  EXPECT_EQ(problem.JumpToFastBranches(x, 1.0), 1);
  const double edge = std::sqrt(std::sin(turn / 2.0));
  EXPECT_NEAR(x[1], edge, 1e-9);
  EXPECT_NEAR(x[2], edge, 1e-9);
  EXPECT_EQ(x[0], 3.0);
  EXPECT_EQ(x[3], 3.0);
  for (int j = 1; j <= 3; ++j) EXPECT_NEAR(x[4 + j], edge / 4.0, 1e-12) << "tau_" << j;
  EXPECT_LE(problem.MaxRelativeViolation(x), 1e-12);
}

TEST(BranchJump, WrongSizeIsAClearError) {
  const PathProblem problem(LongShortLong());
  std::vector<double> x(3, 1.0);
  EXPECT_THROW((void)problem.JumpToFastBranches(x, 1.0), std::invalid_argument);
}

// From the slow-branch start the trust region converges on that branch;
// the problem hook moves the short segment and the second solve ends far
// lower. Turned off, the first KKT point is the answer.
TEST(BranchJump, TrustRegionLeavesTheSlowBranch) {
  PathSpec spec = LongShortLong();
  spec.initial = Schedule{{3.0, 3.0, 3.0}, {0.75, 0.75, 0.75, 0.75}};
  const PathProblem problem(spec, RowForm::kRatio);
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  o.trust_region.max_local_minimum_escapes = 0;
  const SolveResult stay = Solve(problem, o);
  ASSERT_EQ(stay.status, SolveStatus::kConverged) << stay.FullReport();
  EXPECT_EQ(stay.local_minima_left, 0);
  o.trust_region.max_local_minimum_escapes = 2;
  const SolveResult leave = Solve(problem, o);
  ASSERT_EQ(leave.status, SolveStatus::kConverged) << leave.FullReport();
  EXPECT_TRUE(leave.feasible);
  EXPECT_EQ(leave.local_minima_left, 1) << leave.FullReport();
  EXPECT_LT(leave.objective, stay.objective - 0.5)
      << leave.objective << " against " << stay.objective;
  EXPECT_LT(leave.x[1], 0.5);  // the short segment on its fast branch
  // Turned off in the problem, the hook offers nothing.
  PathProblem off(spec, RowForm::kRatio);
  off.set_branch_jumps(false);
  EXPECT_FALSE(off.branch_jumps());
  const SolveResult off_result = Solve(off, o);
  EXPECT_EQ(off_result.local_minima_left, 0);
  EXPECT_NEAR(off_result.objective, stay.objective, 1e-9 * stay.objective);
  std::vector<double> slow = SlowMiddle();
  EXPECT_FALSE(off.leave_local_minimum(slow));
  EXPECT_EQ(slow, SlowMiddle());
  // The same optimum as from the engine's own start (FeasibleStart jumps).
  const PathProblem fresh(LongShortLong(), RowForm::kRatio);
  const SolveResult from_start = Solve(fresh, o);
  ASSERT_EQ(from_start.status, SolveStatus::kConverged);
  EXPECT_NEAR(leave.objective, from_start.objective, 1e-7 * from_start.objective);
}

// The 1000-segment path of seed 60: segment 547 (index 546) sits on its slow branch
// in the course of the solve (T 1.4954 s; 0.4089 s on its fast branch).
// Ipopt (3.11, MUMPS, tol 1e-10, exact Hessian) stays there too: ET
// 3055.879633 s. Leaving it gives 3054.793135 s (measured, sixteenth
// session), 3.6e-4 lower.
TEST(BranchJump, RandomPathOfSeed60EndsBelowIpopt) {
  const PathProblem problem(GenerateRandomPath(1000, 60), RowForm::kRatio);
  const SolveResult r = SolveTrustRegion(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_TRUE(r.feasible);
  EXPECT_GE(r.local_minima_left, 1);
  EXPECT_LT(r.objective, 3054.80) << r.FullReport();
  EXPECT_LE(problem.MaxRelativeViolation(r.x), 1e-12);
  // Without the hook the solve stays where Ipopt stays.
  const SolveResult stay = SolveTrustRegion(problem, /*escapes=*/0);
  ASSERT_EQ(stay.status, SolveStatus::kConverged);
  EXPECT_GT(stay.objective, 3055.0) << stay.FullReport();
}

// The 1000-segment path of seed 34 converges, without the hook, to a KKT
// point 4.7e-6 above Ipopt's ET (3031.679531 s; 3.11, MUMPS, tol 1e-10):
// at segments 95-97 (indices 94-96) the middle one is 1.369 s against
// Ipopt's 1.154 s, its neighbours 3.007 and 2.097 s against 3.078 and
// 2.227 s. The set there is connected (no branch to jump to), but no
// common factor reaches the lower point: the middle goes down, both
// neighbours up (measured, eighteenth session).
TEST(Neighbourhood, MovesAShortSegmentDownAndItsNeighboursUp) {
  const PathProblem problem(GenerateRandomPath(1000, 34), RowForm::kRatio);
  const SolveResult stay = SolveTrustRegion(problem, /*escapes=*/0);
  ASSERT_EQ(stay.status, SolveStatus::kConverged) << stay.FullReport();
  EXPECT_GT(stay.objective, 3031.69);
  std::vector<double> x = stay.x;
  EXPECT_EQ(problem.JumpToFastBranches(x, 1.0), 0);  // no other branch
  EXPECT_EQ(x, stay.x);
  const int windows = problem.SearchNeighbourhoods(x, 1.0);
  EXPECT_GE(windows, 1);
  double f = 0.0;
  ASSERT_EQ(problem.objective(x, f), EvalStatus::kOk);
  EXPECT_LT(f, stay.objective - 1e-3);
  EXPECT_LE(problem.MaxRelativeViolation(x), 1e-12);
  EXPECT_LT(x[95], stay.x[95] - 0.1);
  EXPECT_GT(x[94], stay.x[94]);
  EXPECT_GT(x[96], stay.x[96]);
  // Only windows of three around the moved short segments changed.
  int changed = 0;
  for (int i = 0; i < 1000; ++i) changed += x[i] != stay.x[i];
  EXPECT_LE(changed, 3 * windows);
  std::vector<double> wrong(3, 1.0);
  EXPECT_THROW((void)problem.SearchNeighbourhoods(wrong, 1.0), std::invalid_argument);
}

// With the hook the solve leaves that point and ends at Ipopt's ET or
// below: the engine re-solves the moved segments and their neighbours
// alone, and that point passes the KKT test.
TEST(Neighbourhood, RandomPathOfSeed34EndsAtIpoptsEt) {
  const PathProblem problem(GenerateRandomPath(1000, 34), RowForm::kRatio);
  const SolveResult r = SolveTrustRegion(problem);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.FullReport();
  EXPECT_TRUE(r.feasible);
  EXPECT_GE(r.local_minima_left, 1);
  EXPECT_LE(r.objective, 3031.679531 * (1.0 + 1e-9)) << r.FullReport();
  EXPECT_LE(problem.MaxRelativeViolation(r.x), 1e-9);
  bool local = false;
  for (const IterationRecord& rec : r.history)
    local = local || rec.note.rfind("re-solved around the move", 0) == 0;
  EXPECT_TRUE(local);
}

}  // namespace
}  // namespace slp::path
