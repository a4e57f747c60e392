// Regression cases of the randomized validation (tests/reliability/cases),
// each replayed with every algorithm through the validator's own checks, and
// checks that the checker itself catches a bad schedule.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <string>

#include "checks.h"
#include "plan.h"
#include "random_paths.h"
#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"

namespace {

namespace fs = std::filesystem;

// A saved case (tests/reliability/cases) planned as `pathplan solve` does.
pathplan::PlanOutcome PlanSavedCase(const std::string& name,
                                    const pathplan::PlanSettings& settings = {}) {
  const fs::path file = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases" / name;
  return pathplan::Plan(slp::path::ReadPathFile(file.string()), settings);
}

// The course these cases were recorded on: the first LP from CLP's slack
// basis (`pathplan solve --first-lp-slack-basis`; before the eighth session
// the only start), no backtracking after a rejected step
// (`--no-backtracking`; before the ninth session) and an early polish whose
// active set comes from the slacks alone and that waits out its backoff
// even once the ET stops moving (`--no-lp-active-polish`,
// `--no-stall-polish`; before the tenth session). From the start point's
// active set, with backtracking or with either polish rule, the trust
// region takes another course
// on each of them, and the situation a test is about (a stall, a restart, a
// polish refused) no longer arises, so these tests keep that course to keep
// exercising it.
pathplan::PlanSettings RecordedCourse() {
  pathplan::PlanSettings s;
  s.first_lp_slack_basis = true;
  s.no_backtracking = true;
  s.no_lp_active_polish = true;
  s.no_stall_polish = true;
  s.no_lp_polish_multipliers = true;
  s.no_partial_polish = true;
  return s;
}

// Two courses of one path, the comparison a test is about: `spec` planned
// with `before`, then with `after`. Both must converge, to the same ET (1e-7
// relative), the second within the limits. Call through
// ASSERT_NO_FATAL_FAILURE.
void PlanTwoCourses(const slp::path::PathSpec& spec, const pathplan::PlanSettings& before,
                    const pathplan::PlanSettings& after, pathplan::PlanOutcome* a,
                    pathplan::PlanOutcome* b) {
  *a = pathplan::Plan(spec, before);
  *b = pathplan::Plan(spec, after);
  ASSERT_EQ(a->result.status, slp::SolveStatus::kConverged) << a->result.message;
  ASSERT_EQ(b->result.status, slp::SolveStatus::kConverged) << b->result.message;
  EXPECT_NEAR(b->total_time, a->total_time, 1e-7 * a->total_time);
  EXPECT_LE(b->relative_violation, 1e-9);
}

// Iterations in sum over the paths of CompareOnLongPaths.
struct IterationSums {
  int with = 0;     // the defaults
  int without = 0;  // the defaults with one mechanism turned off
};

// The 1500-segment paths of seeds 1-4, each planned with one mechanism
// turned off (`turn_off` applied to the defaults) and with the defaults
// (3000 iterations allowed): both courses as PlanTwoCourses checks them,
// and the defaults never taking more iterations. Call through
// ASSERT_NO_FATAL_FAILURE.
void CompareOnLongPaths(const std::function<void(pathplan::PlanSettings&)>& turn_off,
                        IterationSums* sums) {
  for (int seed = 1; seed <= 4; ++seed) {
    const slp::path::PathSpec spec = slp::path::GenerateRandomPath(1500, seed);
    pathplan::PlanSettings on;
    on.max_iterations = 3000;
    pathplan::PlanSettings off = on;
    turn_off(off);
    pathplan::PlanOutcome a, b;
    ASSERT_NO_FATAL_FAILURE(PlanTwoCourses(spec, off, on, &a, &b)) << "seed " << seed;
    EXPECT_LE(b.result.iterations, a.result.iterations) << "seed " << seed;
    sums->with += b.result.iterations;
    sums->without += a.result.iterations;
  }
}

TEST(Replay, SavedCasesPassEveryCheck) {
  const fs::path dir = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    const slp::path::PathSpec spec = slp::path::ReadPathFile(entry.path().string());
    for (slp::Algorithm a :
         {slp::Algorithm::kMap, slp::Algorithm::kDapa, slp::Algorithm::kTrustRegion}) {
      const validate::CaseResult c = validate::SolveAndCheck(spec, a);
      EXPECT_EQ(c.failure, validate::FailureKind::kNone)
          << entry.path().filename() << " " << slp::ToString(a) << ": " << c.detail;
      EXPECT_FALSE(c.also_success_infeasible);
    }
  }
  EXPECT_GE(files, 4);
  std::cout << files << " saved cases\n";
}

// Two validation paths on which a solver used to run to its 500-iteration
// limit: the trust region because the LP put blend times on tau = 0, where
// the ratio rows cannot be evaluated (now 23 iterations, open lower bounds);
// MAP because CLP left a blend time 3.2e-6 outside a step bound of 1e-19 and
// the same rejected step came back every time (now 78, the LP point is
// clipped to its box).
TEST(Replay, FormerlyStuckCasesEndWellBeforeTheIterationLimit) {
  const fs::path dir = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases";
  const std::pair<const char*, slp::Algorithm> cases[] = {
      {"seed8000001-index200002.json", slp::Algorithm::kTrustRegion},
      {"seed8000001-index200004.json", slp::Algorithm::kMap}};
  for (const auto& [file, algorithm] : cases) {
    const slp::path::PathSpec spec = slp::path::ReadPathFile((dir / file).string());
    const validate::CaseResult c = validate::SolveAndCheck(spec, algorithm);
    EXPECT_EQ(c.failure, validate::FailureKind::kNone) << file << ": " << c.detail;
    EXPECT_NE(c.status, slp::SolveStatus::kIterationLimit) << file << ": " << c.message;
    EXPECT_LT(c.iterations, 200) << file << " " << slp::ToString(algorithm);
  }
}

// CLP computed its scale factors once, from the first LP of a solve, and
// judged every later LP in them. On this 45-segment path the blend-time
// columns grew from ~1 to ~3e3, a vertex with true reduced cost 1 passed
// CLP's dual tolerance, and the trust region stopped ("stalled") at ET
// 671032.376, 25 s above the optimum that a fresh CLP model of the same LP
// reached. The backend now drops the factors whenever the matrix changes.
TEST(Replay, StaleLpScalingNoLongerStopsTheTrustRegionAboveTheOptimum) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index200025.json");
  EXPECT_EQ(out.result.status, slp::SolveStatus::kConverged) << out.result.message;
  EXPECT_LT(out.total_time, 671007.5);
  EXPECT_LE(out.relative_violation, 1e-9);
}

// Per-variable box scales (on for paths): on this validation path the one
// common box held the trust region to the step of its zig-zagging segment
// times, and it crept to the 500-iteration limit at ET 9.2614, 30 % above
// the optimum (also at 3000 iterations). With the scales it converges in
// 78 iterations to 7.143287.
TEST(Replay, BoxScalesEndTheZigZagCreepOfTheTrustRegion) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1100512.json");
  EXPECT_EQ(out.result.status, slp::SolveStatus::kConverged) << out.result.message;
  EXPECT_LT(out.result.iterations, 200);
  EXPECT_LT(out.total_time, 7.1433);
  EXPECT_LE(out.relative_violation, 1e-9);
}

// When the box scales have shrunk some components' boxes to almost nothing,
// an LP that predicts no progress is not a stationary point: on this path
// the solve stopped there ("stalled", ET 1029.369, 1.9 % above). The scales
// are now reset to 1 once and the solve goes on, to 1010.201148 (converged).
TEST(Replay, ShrunkBoxScalesAreResetBeforeTheSolveStops) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1101322.json");
  EXPECT_EQ(out.result.status, slp::SolveStatus::kConverged) << out.result.message;
  EXPECT_LT(out.total_time, 1010.2012);
  EXPECT_LE(out.relative_violation, 1e-9);
}

// An accepted step at the box edge whose ratio is too low to grow the radius
// also gets the second-order correction (TrustRegionOptions::
// correct_slow_steps). Without it, each step on this path removed one
// second-order row violation and made another, the ratio stayed near 0.5
// and the solve ended "stalled" at ET 406.904, 6 % above the optimum.
TEST(Replay, SecondOrderCorrectionOfSlowStepsLetsTheRadiusGrow) {
  const fs::path file = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases/seed8000001-index1100871.json";
  const slp::path::PathProblem problem(slp::path::ReadPathFile(file.string()),
                                       pathplan::RowFormOf({}));
  slp::SolverOptions options = pathplan::MakeOptions(problem, {});
  ASSERT_TRUE(options.trust_region.correct_slow_steps);  // the default
  const slp::SolveResult r = slp::Solve(problem, options);
  EXPECT_EQ(r.status, slp::SolveStatus::kConverged) << r.message;
  EXPECT_LT(r.objective, 383.1083);
  EXPECT_LE(problem.MaxRelativeViolation(r.x), 1e-9);
}

// On this path the trust region's iterate wandered into an infeasible
// region where no step was accepted down to the minimum radius; the solve
// returned its best feasible point, ET 2339.2135, 6.5 % above Ipopt's
// 2195.6350. It now runs once more from that point
// (TrustRegionOptions::restart_from_best) and reaches Ipopt's ET.
TEST(Replay, TrustRegionRestartsFromTheBestFeasiblePointAfterStallingInfeasible) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1100137.json", RecordedCourse());
  EXPECT_TRUE(out.result.feasible);
  EXPECT_LT(out.total_time, 2195.6351);
  EXPECT_LE(out.relative_violation, 1e-9);
}

// Here the trust region stalls at an infeasible point and no iterate was
// ever feasible, so the best feasible point is the start itself. The
// restart from it used to replay the same deterministic run (20 more
// iterations, the same stall); it is no longer made. The returned point,
// the start's feasible best, is unchanged.
TEST(Replay, TrustRegionDoesNotReplayItselfFromItsStartPoint) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1100897.json", RecordedCourse());
  EXPECT_TRUE(out.result.feasible);
  EXPECT_LE(out.result.iterations, 25);  // 40 with the replay
  EXPECT_NEAR(out.total_time, 1238.086491, 1e-6);
}

// The trust region stalls at an infeasible point after iteration 15; its
// best feasible point (iteration 10) is a KKT point once polished. The
// restart from it used to take 5 more iterations to come back there (at
// 1e5 segments such a restart cost a cold LP and ~25 s); the best point is
// now certified first and returned. Since the twelfth session the early
// polish ends this course at iteration 13 (next test), so the stall is
// replayed with the early polish off: the course up to the stall is the
// recorded one, whose early polishes all failed.
TEST(Replay, StallAtACertifiedBestPointEndsWithoutARestart) {
  const fs::path file = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases/seed8000001-index1100102.json";
  const pathplan::PlanSettings course = RecordedCourse();
  const slp::path::PathProblem problem(slp::path::ReadPathFile(file.string()),
                                      pathplan::RowFormOf(course));
  slp::SolverOptions options = pathplan::MakeOptions(problem, course);
  options.trust_region.early_polish = false;
  const slp::SolveResult r = slp::Solve(problem, options);
  EXPECT_EQ(r.status, slp::SolveStatus::kConverged) << r.message;
  EXPECT_NE(r.message.find("passes the KKT test"), std::string::npos) << r.message;
  EXPECT_LE(r.iterations, 15);  // 20 with the restart
  EXPECT_NEAR(r.objective, 188.5529252, 1e-6);
}

// The same course with its early polish: at iteration 13 the iterate is
// 6.2e-6 infeasible, and the polish pulled it onto the optimum (KKT
// residual 1e-14) but threw the point away, because feasibility had cost
// objective (its Newton run compared f with the infeasible start's, not
// with the best feasible f the caller passes), and a row violated by more
// than 1e-6 was not pulled onto its bound at all. Both fixed: converged at
// iteration 13 with the polish's certificate, no stall.
TEST(Replay, EarlyPolishOfAnInfeasibleIterateMayRaiseItsObjective) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1100102.json", RecordedCourse());
  EXPECT_EQ(out.result.status, slp::SolveStatus::kConverged) << out.result.message;
  EXPECT_NE(out.result.message.find("Newton polish"), std::string::npos) << out.result.message;
  EXPECT_LE(out.result.iterations, 13);
  EXPECT_NEAR(out.total_time, 188.5529252, 1e-6);
}

// The final certificate: the LP duals and least squares fail here, and the
// cold LPs in small boxes around the point used to come before the Newton
// polish, whose own certificate then had to beat theirs; the polish was
// refused and the solve ended `stalled` at the optimum (84 LPs). The polish
// now comes first and certifies it, and the box LPs (each a cold LP as
// large as the problem's) are not solved (83 LPs).
TEST(Replay, FinalPolishComesBeforeTheCertificateLps) {
  const pathplan::PlanOutcome out = PlanSavedCase("seed8000001-index1100112.json", RecordedCourse());
  EXPECT_EQ(out.result.status, slp::SolveStatus::kConverged) << out.result.message;
  EXPECT_NE(out.result.message.find("polished"), std::string::npos) << out.result.message;
  EXPECT_NEAR(out.total_time, 133881.56, 0.01);
}

// The summary reports sampled ratios apart where the sampler's rounding
// allowance is below 1e-9; each case carries its four allowances. On the
// paper's example (blends of 0.4 s and more) all four resolve 1e-9.
TEST(Replay, SampledAllowancesAreReportedPerCase) {
  const fs::path file = fs::path(SLP_SOURCE_DIR) / "problems/path/examples/luh-lin-1981.json";
  const validate::CaseResult c =
      validate::SolveAndCheck(slp::path::ReadPathFile(file.string()), slp::Algorithm::kTrustRegion);
  EXPECT_EQ(c.failure, validate::FailureKind::kNone) << c.detail;
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(c.sampled_allowance[k], 0.0) << k;
    EXPECT_LT(c.sampled_allowance[k], 1e-9) << k;
  }
}

TEST(Replay, RandomPathsAreReproducibleAndRoundTrip) {
  for (std::uint64_t i = 0; i < 200; ++i) {
    const slp::path::PathSpec a = validate::RandomValidationPath(3, i);
    const slp::path::PathSpec b = validate::RandomValidationPath(3, i);
    ASSERT_EQ(a.positions, b.positions);
    ASSERT_EQ(a.angles, b.angles);
    ASSERT_GE(a.num_segments(), 2);
    ASSERT_LE(a.num_segments(), 50);
    ASSERT_GE(a.blend_ratio, 2.0);
    ASSERT_LE(a.blend_ratio, 10.0);
    // Valid, and a written file reads back.
    const slp::path::PathSpec back = slp::path::ParsePathText(slp::path::ToJson(a).dump());
    ASSERT_EQ(back.num_segments(), a.num_segments());
    slp::path::PathProblem problem(back);
  }
}

TEST(Replay, CheckerRejectsBadSchedules) {
  const slp::path::PathSpec spec = slp::path::GenerateRandomPath(10, 4);
  slp::path::PathProblem problem(spec);
  const slp::path::Schedule good = problem.FeasibleStart();
  validate::CaseResult c;
  EXPECT_EQ(validate::CheckSchedule(spec, good, c), "");
  // Too fast: every velocity and acceleration grows.
  slp::path::Schedule fast = good;
  for (double& t : fast.segment_times) t *= 0.5;
  for (double& t : fast.blend_half_times) t *= 0.5;
  // (FeasibleStart leaves some blend at 80-99 % of an acceleration limit;
  // halving every time multiplies accelerations by 4.)
  EXPECT_NE(validate::CheckSchedule(spec, fast, c), "");
  EXPECT_GT(std::max(c.recomputed_ratio[1], c.recomputed_ratio[3]), 1.0);
  EXPECT_GT(std::max(c.sampled_ratio[1], c.sampled_ratio[3]), 1.0);
  EXPECT_GT(c.model_violation, 0.0);
  // One blend too short: only its acceleration is too large.
  slp::path::Schedule blend = good;
  blend.blend_half_times[3] *= 0.25;
  const std::string why = validate::CheckSchedule(spec, blend, c);
  EXPECT_NE(why, "");
  EXPECT_GT(c.recomputed_ratio[1] + c.recomputed_ratio[3], 1.0);
  EXPECT_GT(c.model_violation, 0.0);
  // Blend longer than T/K.
  slp::path::Schedule ratio = good;
  ratio.blend_half_times[2] = ratio.segment_times[2];
  EXPECT_NE(validate::CheckSchedule(spec, ratio, c), "");
}

}  // namespace

namespace {

// Open issues found by the validation (docs/reliability.md): run with
// --gtest_also_run_disabled_tests; enable when fixed.
TEST(Replay, DISABLED_OpenCasesPassEveryCheck) {
  const fs::path dir = fs::path(SLP_SOURCE_DIR) / "tests/reliability/cases/open";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no open cases";
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const slp::path::PathSpec spec = slp::path::ReadPathFile(entry.path().string());
    for (slp::Algorithm a :
         {slp::Algorithm::kMap, slp::Algorithm::kDapa, slp::Algorithm::kTrustRegion}) {
      const validate::CaseResult c = validate::SolveAndCheck(spec, a);
      EXPECT_EQ(c.failure, validate::FailureKind::kNone)
          << entry.path().filename() << " " << slp::ToString(a) << ": " << c.detail;
    }
  }
}

// TrustRegionOptions::crash_first_lp (the path planner's default; off with
// --first-lp-slack-basis): the first LP starts from the start point's
// active set instead of the slack basis. On this 1500-segment random path
// its cold LP (iteration 1) takes less than half of the slack start's
// pivots (measured 1 176 against 3 985), and both courses end at the same
// optimum.
TEST(FirstLp, ActiveSetStartCutsTheColdLpAndKeepsTheOptimum) {
  const slp::path::PathSpec spec = slp::path::GenerateRandomPath(1500, 3);
  pathplan::PlanSettings active;
  active.max_iterations = 3000;
  pathplan::PlanSettings slack = active;
  slack.first_lp_slack_basis = true;
  pathplan::PlanOutcome a, b;
  ASSERT_NO_FATAL_FAILURE(PlanTwoCourses(spec, slack, active, &a, &b));
  ASSERT_GE(a.result.history.size(), 2u);
  ASSERT_GE(b.result.history.size(), 2u);
  const int cold_slack = a.result.history[1].lp_iterations;
  const int cold_active = b.result.history[1].lp_iterations;
  EXPECT_GT(cold_slack, 0);
  EXPECT_LT(2 * cold_active, cold_slack) << cold_active << " against " << cold_slack;
}

// TrustRegionOptions::backtrack_rejected_steps (the engine's default; off
// with --no-backtracking): a rejected LP step is shortened to 1/2 or 1/4
// before a new LP is solved. On this 1500-segment random path, on the
// course below, the trust region needs 40 LPs instead of 119 (measured on
// 68260e8; 71 when the test was written, in the ninth session), and both
// courses end at the same optimum. With every default (the polish rules of
// the tenth and eleventh sessions on) it is 36 instead of 53.
TEST(Backtracking, FewerLpsToTheSameOptimumOnALongPath) {
  const slp::path::PathSpec spec = slp::path::GenerateRandomPath(1500, 1);
  pathplan::PlanSettings on;
  on.max_iterations = 3000;
  // The course measured above (both polish rules of the tenth session
  // end both runs sooner; the eleventh session's start changes nothing
  // here).
  on.no_lp_active_polish = true;
  on.no_stall_polish = true;
  pathplan::PlanSettings off = on;
  off.no_backtracking = true;
  pathplan::PlanOutcome a, b;
  ASSERT_NO_FATAL_FAILURE(PlanTwoCourses(spec, off, on, &a, &b));
  int backtracked = 0;
  for (const slp::IterationRecord& rec : b.result.history)
    backtracked += rec.note.find("backtracked") != std::string::npos ? 1 : 0;
  EXPECT_GT(backtracked, 0);
  EXPECT_LT(4 * b.result.lp_solves, 3 * a.result.lp_solves)
      << b.result.lp_solves << " against " << a.result.lp_solves;
}

// TrustRegionOptions::polish_lp_active_rows (the engine's default; off
// with --no-lp-active-polish): the early Newton polish also holds the rows
// the last LP held active. On the 1500-segment paths of seeds 1-4 the
// polish with the slack rule alone failed until iteration 20 / 32 / 42 /
// 50; with the LP's rows it ends the runs at 20 / 17 / 18 / 50 (measured;
// seeds 5-8: 37 / 33 / 39 / 30 against 18 / 24 / 32 / 30), at the same ET;
// with the LP's multipliers as the polish's start too (eleventh session)
// at 18 / 17 / 18 / 36.
TEST(LpActivePolish, FewerIterationsToTheSameOptimumOnLongPaths) {
  IterationSums sums;
  ASSERT_NO_FATAL_FAILURE(CompareOnLongPaths(
      [](pathplan::PlanSettings& s) { s.no_lp_active_polish = true; }, &sums));
  EXPECT_LT(4 * sums.with, 3 * sums.without) << sums.with << " against " << sums.without;
}

// TrustRegionOptions::polish_lp_multipliers (the engine's default; off
// with --no-lp-polish-multipliers): the early polish starts its Newton run
// from the last LP's row duals. From the least-squares multipliers the rows
// of corners still settling (off their bound by more than 1e-6) start at 0,
// the first Newton step lacks their curvature and leaves through a column
// bound, and the polish fails until the creep has closed the gap. On the
// 1500-segment paths of seeds 1-4: 20 / 17 / 18 / 50 -> 18 / 17 / 18 / 36
// iterations (seeds 5-8: 18 / 24 / 32 / 30 -> 16 / 24 / 16 / 26; measured).
// Since the twelfth session's partial polish and infeasible-start fixes the
// least-squares start does better too: 96 against 89 in sum (measured), so
// the sum is only required to be lower (it was 10 % lower).
TEST(LpPolishMultipliers, FewerIterationsToTheSameOptimumOnLongPaths) {
  IterationSums sums;
  ASSERT_NO_FATAL_FAILURE(CompareOnLongPaths(
      [](pathplan::PlanSettings& s) { s.no_lp_polish_multipliers = true; }, &sums));
  EXPECT_LT(sums.with, sums.without) << sums.with << " against " << sums.without;
}

// Once f stops moving (an accepted step lowers it by at most 1e-10
// relative) the early polish is tried every 8 such iterations, whatever its
// failure backoff: SLP has nothing left to gain there but the certificate.
// On these paths (slack rule alone, so that the polish fails early and
// backs off) seed 3 used to creep on for 9 such iterations (50 in all);
// now it has 1 (42 in all) and no path more than 2 (measured).
TEST(EarlyPolish, IsTriedSoonOnceTheObjectiveStopsMoving) {
  for (int seed = 1; seed <= 4; ++seed) {
    const slp::path::PathSpec spec = slp::path::GenerateRandomPath(1500, seed);
    pathplan::PlanSettings rule;
    rule.max_iterations = 3000;
    rule.no_lp_active_polish = true;
    pathplan::PlanSettings backoff_only = rule;
    backoff_only.no_stall_polish = true;
    pathplan::PlanOutcome old, out;
    ASSERT_NO_FATAL_FAILURE(PlanTwoCourses(spec, backoff_only, rule, &old, &out)) << "seed " << seed;
    EXPECT_LE(out.result.iterations, old.result.iterations) << "seed " << seed;
    int still = 0;
    double previous = out.result.history.front().objective;
    for (const slp::IterationRecord& rec : out.result.history) {
      if (rec.accepted && previous - rec.objective <= 1e-10 * std::abs(rec.objective)) ++still;
      previous = rec.objective;
    }
    EXPECT_LE(still, 4) << "seed " << seed;
  }
}

}  // namespace
