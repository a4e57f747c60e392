// The Luh & Lin NLP: layout, values at the paper's start, derivatives,
// row forms, reset, feasible start, and the random path generator.
#include "slp/path/path_problem.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "slp/path/generator.h"
#include "slp/path/path_io.h"

namespace slp::path {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

PathSpec Example() {
  return ReadPathFile(std::string(SLP_SOURCE_DIR) +
                      "/problems/path/examples/luh-lin-1981.json");
}

std::vector<double> PaperStart(const PathProblem& problem) {
  const int m = problem.num_segments();
  return problem.FromSchedule(
      {std::vector<double>(m, 8.0), std::vector<double>(m + 1, 1.0)});
}

std::vector<double> Constraints(const PathProblem& problem,
                                const std::vector<double>& x,
                                EvalStatus* status = nullptr) {
  std::vector<double> g(problem.num_constraints());
  const EvalStatus s = problem.constraints(x, g);
  if (status != nullptr) *status = s;
  return g;
}

// A random point around a feasible-ish schedule: T in [lb, 3 lb + 1],
// tau in [0, 0.6 T/K] (some infeasible rows, none at T <= 0).
std::vector<double> RandomPoint(const PathProblem& problem,
                                std::mt19937_64& engine) {
  std::uniform_real_distribution<double> u(0.0, 1.0);  // test data only
  const int m = problem.num_segments();
  std::vector<double> x(problem.num_variables());
  for (int i = 0; i < m; ++i) {
    const double lb = problem.segment_time_lower_bounds()[i];
    x[i] = lb + (2 * lb + 1) * u(engine);
  }
  for (int j = 0; j <= m; ++j) {
    double t = j < m ? x[j] : x[m - 1];
    if (j > 0) t = std::min(t, x[j - 1]);
    x[m + j] = 0.02 + 0.6 * t / problem.spec().blend_ratio * u(engine);
  }
  return x;
}

TEST(PathProblem, LayoutAndNames) {
  const PathProblem problem(Example());
  ASSERT_EQ(problem.num_segments(), 5);
  EXPECT_EQ(problem.num_variables(), 11);
  EXPECT_EQ(problem.num_constraints(), 22);
  EXPECT_TRUE(problem.objective_is_linear());
  EXPECT_EQ(problem.variable_name(0), "T1");
  EXPECT_EQ(problem.variable_name(4), "T5");
  EXPECT_EQ(problem.variable_name(5), "tau0");
  EXPECT_EQ(problem.variable_name(10), "tau5");
  const std::vector<std::string> expected_rows = {
      "(19)[i=1]", "(19)[i=2]", "(19)[i=3]", "(19)[i=4]", "(19)[i=5]",
      "(20)[j=0]", "(20)[j=1]", "(20)[j=2]", "(20)[j=3]", "(20)[j=4]",
      "(31)",      "(39)",      "(30)[i=1]", "(38)[i=1]", "(30)[i=2]",
      "(38)[i=2]", "(30)[i=3]", "(38)[i=3]", "(30)[i=4]", "(38)[i=4]",
      "(32)",      "(40)"};
  for (int r = 0; r < 22; ++r) {
    EXPECT_EQ(problem.constraint_name(r), expected_rows[r]);
    EXPECT_EQ(problem.constraint_is_linear(r), r < 10) << r;
  }
  EXPECT_EQ(problem.linear_acceleration_row(2), 14);
  EXPECT_EQ(problem.angular_acceleration_row(5), 21);

  // Bounds: (25)/(35) as exact column bounds.
  std::vector<double> lower(11), upper(11), row_lower(22), row_upper(22);
  problem.variable_bounds(lower, upper);
  const Limits& k = problem.spec().limits;
  const double d[] = {30, std::sqrt(500.0), std::sqrt(981.0), 60,
                      std::sqrt(4371.0)};
  const double theta[] = {90, 30, 60, 0, 54.038};
  for (int i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(lower[i], std::max(d[i] / k.linear_velocity,
                                        theta[i] * kDeg / k.angular_velocity));
    EXPECT_EQ(upper[i], kInfinity);
  }
  EXPECT_DOUBLE_EQ(lower[0], 2.0);  // 90 deg at 45 deg/s beats 30 cm at 40
  EXPECT_DOUBLE_EQ(lower[3], 1.5);  // 60 cm at 40 cm/s
  for (int j = 5; j < 11; ++j) {
    EXPECT_EQ(lower[j], 0.0);
    EXPECT_EQ(upper[j], kInfinity);
  }
  problem.constraint_bounds(row_lower, row_upper);
  for (int r = 0; r < 22; ++r) {
    EXPECT_EQ(row_lower[r], -kInfinity);
    EXPECT_EQ(row_upper[r], 0.0);
  }

  // Structure: no duplicates, in range, 10m+2 entries.
  const SparsityPattern pattern = problem.jacobian_structure();
  EXPECT_EQ(pattern.size(), 52u);
  std::set<std::pair<int, int>> seen;
  for (std::size_t e = 0; e < pattern.size(); ++e) {
    EXPECT_TRUE(seen.insert({pattern.rows[e], pattern.cols[e]}).second);
    EXPECT_GE(pattern.rows[e], 0);
    EXPECT_LT(pattern.rows[e], 22);
    EXPECT_GE(pattern.cols[e], 0);
    EXPECT_LT(pattern.cols[e], 11);
  }
}

TEST(PathProblem, ObjectiveIsTheTraversalTime) {
  const PathProblem problem(Example());
  const std::vector<double> x = PaperStart(problem);
  double et = 0;
  ASSERT_EQ(problem.objective(x, et), EvalStatus::kOk);
  EXPECT_EQ(et, 42.0);  // the paper's ET at the start
  std::vector<double> gradient(11);
  ASSERT_EQ(problem.objective_gradient(x, gradient), EvalStatus::kOk);
  EXPECT_EQ(gradient, (std::vector<double>{1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 1}));
}

TEST(PathProblem, PapersStartIsFeasibleAndValuesAreHandChecked) {
  for (RowForm form : {RowForm::kPaper, RowForm::kScaled, RowForm::kRatio}) {
    const PathProblem problem(Example(), form);
    const std::vector<double> x = PaperStart(problem);
    EvalStatus status;
    const std::vector<double> g = Constraints(problem, x, &status);
    ASSERT_EQ(status, EvalStatus::kOk);
    for (int r = 0; r < 22; ++r) {
      EXPECT_LT(g[r], 0.0) << problem.constraint_name(r);
    }
    EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
    std::vector<double> start(11);
    ASSERT_TRUE(problem.start_point(start));
    EXPECT_EQ(start, x);  // the file's "initial"

    // (19), (20): 1 - 8/4, in the scaled and ratio forms times K / T_min.
    const auto weight = [&](int segment) {
      return form == RowForm::kPaper
                 ? 1.0
                 : 4.0 / problem.segment_time_lower_bounds()[segment];
    };
    EXPECT_DOUBLE_EQ(g[0], -1.0 * weight(0));
    EXPECT_DOUBLE_EQ(g[9], -1.0 * weight(4));
    // Blend 1: d1 = (30,0,0), d2 = (0,20,-10), |T1 d2 - T2 d1|^2 = 64 * 1400.
    const double lin = form == RowForm::kPaper
                           ? 64.0 * 1400 - 4 * 400.0 * 1 * 64 * 64
                           : 1400.0 / 64 / (4 * 400.0) - 1.0;
    EXPECT_NEAR(g[12], lin, 1e-9 * std::abs(lin));
    // (31): D1 = 30.
    const double end = form == RowForm::kPaper ? 30.0 - 2 * 20.0 * 1 * 8
                                               : 30.0 / (2 * 20.0 * 8) - 1.0;
    EXPECT_NEAR(g[10], end, 1e-12);
    // (38) at blend 4: theta4 = 0, theta5 = 54.038 deg.
    const double t5 = 54.038 * kDeg, ka = 15 * kDeg;
    const double ang = form == RowForm::kPaper
                           ? 64.0 * t5 * t5 - 4 * ka * ka * 64 * 64
                           : t5 * t5 / 64 / (4 * ka * ka) - 1.0;
    EXPECT_NEAR(g[19], ang, 1e-9 * std::abs(ang));
  }
}

// Central differences at random points, for both row forms and a few
// paths (including m = 1 and m = 2).
TEST(PathProblem, JacobianMatchesFiniteDifferences) {
  std::mt19937_64 engine(11);
  std::vector<PathSpec> specs = {Example(), GenerateRandomPath(1, 5),
                                 GenerateRandomPath(2, 6),
                                 GenerateRandomPath(12, 7)};
  for (const PathSpec& spec : specs) {
    for (RowForm form : {RowForm::kPaper, RowForm::kScaled, RowForm::kRatio}) {
      const PathProblem problem(spec, form);
      const int n = problem.num_variables();
      const SparsityPattern pattern = problem.jacobian_structure();
      std::vector<double> values(pattern.size());
      for (int trial = 0; trial < 5; ++trial) {
        std::vector<double> x = RandomPoint(problem, engine);
        ASSERT_EQ(problem.jacobian_values(x, values), EvalStatus::kOk);
        // Dense reference by central differences.
        std::vector<std::vector<double>> dense(
            problem.num_constraints(), std::vector<double>(n, 0.0));
        for (int c = 0; c < n; ++c) {
          const double h = 1e-6 * std::max(1.0, std::abs(x[c]));
          std::vector<double> plus = x, minus = x;
          plus[c] += h;
          minus[c] -= h;
          const auto gp = Constraints(problem, plus);
          const auto gm = Constraints(problem, minus);
          for (int r = 0; r < problem.num_constraints(); ++r) {
            dense[r][c] = (gp[r] - gm[r]) / (2 * h);
          }
        }
        std::vector<std::vector<double>> analytic(
            problem.num_constraints(), std::vector<double>(n, 0.0));
        for (std::size_t e = 0; e < pattern.size(); ++e) {
          analytic[pattern.rows[e]][pattern.cols[e]] = values[e];
        }
        for (int r = 0; r < problem.num_constraints(); ++r) {
          double scale = 1e-8;
          for (int c = 0; c < n; ++c) scale = std::max(scale, std::abs(dense[r][c]));
          for (int c = 0; c < n; ++c) {
            EXPECT_NEAR(analytic[r][c], dense[r][c], 2e-6 * scale)
                << problem.constraint_name(r) << " d/d"
                << problem.variable_name(c) << " m=" << problem.num_segments()
                << (form == RowForm::kPaper ? " paper" : " scaled");
          }
        }
      }
    }
  }
}

// The local solves evaluate only the rows through the columns they move
// (constraints_of_rows, jacobian_values_of_rows): the values of those rows
// must be the full evaluation's, bit for bit, in every row form, and a
// point outside the rows' domain must fail as the full evaluation does.
TEST(PathProblem, SomeRowsAreTheFullEvaluationsBitForBit) {
  std::mt19937_64 engine(23);
  for (const PathSpec& spec : {Example(), GenerateRandomPath(1, 1), GenerateRandomPath(3, 2),
                               GenerateRandomPath(40, 4)}) {
    for (RowForm form : {RowForm::kPaper, RowForm::kScaled, RowForm::kRatio}) {
      const PathProblem problem(spec, form);
      const int m = problem.num_constraints();
      const SparsityPattern pattern = problem.jacobian_structure();
      for (int trial = 0; trial < 6; ++trial) {
        const std::vector<double> x = RandomPoint(problem, engine);
        std::vector<double> g(m), values(pattern.size());
        ASSERT_EQ(problem.constraints(x, g), EvalStatus::kOk);
        ASSERT_EQ(problem.jacobian_values(x, values), EvalStatus::kOk);
        std::vector<int> rows;  // a random subset, ascending
        for (int r = 0; r < m; ++r)
          if (std::bernoulli_distribution(trial == 0 ? 1.0 : 0.3)(engine)) rows.push_back(r);
        const double stale = std::numeric_limits<double>::quiet_NaN();
        std::vector<double> some_g(m, stale), some_values(pattern.size(), stale);
        ASSERT_EQ(problem.constraints_of_rows(x, rows, some_g), EvalStatus::kOk);
        ASSERT_EQ(problem.jacobian_values_of_rows(x, rows, some_values), EvalStatus::kOk);
        for (int r : rows) EXPECT_EQ(some_g[r], g[r]) << problem.constraint_name(r);
        const std::set<int> asked(rows.begin(), rows.end());
        for (std::size_t e = 0; e < pattern.size(); ++e) {
          if (asked.count(pattern.rows[e]) != 0) {
            EXPECT_EQ(some_values[e], values[e]) << problem.constraint_name(pattern.rows[e]);
          }
        }
      }
      if (form == RowForm::kPaper) continue;
      // T_1 <= 0: the scaled rows through it cannot be evaluated.
      std::vector<double> x = RandomPoint(problem, engine);
      x[problem.segment_time_index(1)] = 0.0;
      std::vector<double> g(m), values(pattern.size());
      const std::vector<int> rows = {problem.linear_acceleration_row(0)};
      EXPECT_EQ(problem.constraints(x, g), EvalStatus::kFailed);
      EXPECT_EQ(problem.constraints_of_rows(x, rows, g), EvalStatus::kFailed);
      EXPECT_EQ(problem.jacobian_values_of_rows(x, rows, values), EvalStatus::kFailed);
      // A row that does not exist is refused, not read past.
      const std::vector<int> bad = {m};
      EXPECT_EQ(problem.constraints_of_rows(RandomPoint(problem, engine), bad, g), EvalStatus::kFailed);
      EXPECT_EQ(problem.jacobian_values_of_rows(RandomPoint(problem, engine), bad, values),
                EvalStatus::kFailed);
    }
  }
}

TEST(PathProblem, RowFormsAgreeOnFeasibility) {
  std::mt19937_64 engine(13);
  for (const PathSpec& spec :
       {Example(), GenerateRandomPath(1, 1), GenerateRandomPath(40, 2)}) {
    const PathProblem paper(spec, RowForm::kPaper);
    const PathProblem scaled(spec, RowForm::kScaled);
    const PathProblem ratio(spec, RowForm::kRatio);
    int feasible = 0, infeasible = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const std::vector<double> x = RandomPoint(paper, engine);
      const auto gp = Constraints(paper, x);
      const auto gs = Constraints(scaled, x);
      const auto gr = Constraints(ratio, x);
      for (int r = 0; r < paper.num_constraints(); ++r) {
        // Rows exactly zero are compared by sign only away from zero.
        if (std::abs(gs[r]) < 1e-12) continue;
        EXPECT_EQ(gp[r] <= 0.0, gs[r] <= 0.0) << paper.constraint_name(r);
        EXPECT_EQ(gr[r] <= 0.0, gs[r] <= 0.0) << paper.constraint_name(r);
        (gp[r] <= 0.0 ? feasible : infeasible)++;
      }
    }
    EXPECT_GT(feasible, 0);
    EXPECT_GT(infeasible, 0);  // the sample exercises both signs
  }
  // The scaled form cannot evaluate at T <= 0; the paper form can.
  const PathProblem scaled(Example(), RowForm::kScaled);
  std::vector<double> x = PaperStart(scaled);
  x[2] = 0.0;
  std::vector<double> g(22), values(52);
  EXPECT_EQ(scaled.constraints(x, g), EvalStatus::kFailed);
  EXPECT_EQ(scaled.jacobian_values(x, values), EvalStatus::kFailed);
  const PathProblem paper(Example(), RowForm::kPaper);
  EXPECT_EQ(paper.constraints(x, g), EvalStatus::kOk);
  x[2] = NAN;
  EXPECT_EQ(paper.constraints(x, g), EvalStatus::kFailed);
}

TEST(PathProblem, ResetFollowsStepFivePrime) {
  const PathProblem problem(Example());
  std::vector<double> x = PaperStart(problem);
  x[1] = 6.0;  // T2 shorter than its neighbours
  x[3] = 7.0;  // T4
  ASSERT_EQ(problem.MaxRelativeViolation(x), 0.0);
  EXPECT_TRUE(problem.reset(x));
  const Schedule s = problem.ToSchedule(x);
  EXPECT_EQ(s.segment_times, (std::vector<double>{8, 6, 8, 7, 8}));
  // tau0 = T1/K, tau5 = T5/K, tau_j = min(T_j, T_{j+1})/K.
  EXPECT_EQ(s.blend_half_times,
            (std::vector<double>{2.0, 1.5, 1.5, 1.75, 1.75, 2.0}));
  EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
  for (double g : Constraints(problem, x)) EXPECT_LE(g, 0.0);
  EXPECT_FALSE(problem.reset(x));  // idempotent

  // At the paper's start every tau moves from 1 to 2, and the point stays
  // feasible (the reset lengthens blends).
  std::vector<double> start = PaperStart(problem);
  EXPECT_TRUE(problem.reset(start));
  for (int j = 0; j <= 5; ++j) EXPECT_EQ(start[5 + j], 2.0);
  for (double g : Constraints(problem, start)) EXPECT_LE(g, 0.0);
  double et = 0;
  ASSERT_EQ(problem.objective(start, et), EvalStatus::kOk);
  EXPECT_EQ(et, 44.0);  // the reset may raise ET (tau0, tau5 grow)

  // m = 1: both end blends follow T1.
  const PathProblem single(GenerateRandomPath(1, 9));
  std::vector<double> y = {3.0, 0.1, 0.2};
  EXPECT_TRUE(single.reset(y));
  EXPECT_EQ(y, (std::vector<double>{3.0, 0.75, 0.75}));
}

TEST(PathProblem, FeasibleStartOnGeneratedPaths) {
  for (int m : {1, 2, 50, 1000}) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      for (RowForm form : {RowForm::kPaper, RowForm::kScaled, RowForm::kRatio}) {
        const PathProblem problem(GenerateRandomPath(m, seed), form);
        const Schedule s = problem.FeasibleStart();
        const std::vector<double> x = problem.FromSchedule(s);
        std::string where;
        EXPECT_EQ(problem.MaxRelativeViolation(x, &where), 0.0)
            << "m=" << m << " seed=" << seed << " at " << where;
        EvalStatus status;
        const auto g = Constraints(problem, x, &status);
        ASSERT_EQ(status, EvalStatus::kOk);
        for (int r = 0; r < problem.num_constraints(); ++r) {
          // Linear rows may hold with equality; nonlinear ones with margin.
          if (problem.constraint_is_linear(r)) {
            EXPECT_LE(g[r], 0.0) << problem.constraint_name(r);
          } else {
            EXPECT_LT(g[r], 0.0) << problem.constraint_name(r);
          }
        }
        std::vector<double> lower(x.size()), upper(x.size());
        problem.variable_bounds(lower, upper);
        for (std::size_t c = 0; c < x.size(); ++c) {
          EXPECT_GE(x[c], lower[c]);
          EXPECT_GT(x[c], 0.0);
        }
        // Without an "initial" schedule, start_point() is FeasibleStart().
        std::vector<double> start(x.size());
        ASSERT_TRUE(problem.start_point(start));
        EXPECT_EQ(start, x);
      }
    }
  }
  // The example's own feasible start (ignoring its "initial").
  const PathProblem problem(Example());
  const std::vector<double> x = problem.FromSchedule(problem.FeasibleStart());
  EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
  double et = 0;
  ASSERT_EQ(problem.objective(x, et), EvalStatus::kOk);
  EXPECT_LT(et, 42.0);
}

TEST(PathProblem, MaxRelativeViolationReportsTheWorstRow) {
  const PathProblem problem(Example());
  std::vector<double> x = PaperStart(problem);
  std::string where;
  // tau0 = 0.05: blend 0 needs 30/8/(2*0.05) = 37.5 cm/s^2 (limit 20) and
  // 90/8/(2*0.05) = 112.5 deg/s^2 (limit 15); the angular row is worse.
  x[5] = 0.05;
  EXPECT_NEAR(problem.MaxRelativeViolation(x, &where), 112.5 / 15 - 1, 1e-12);
  EXPECT_EQ(where, "(39)");
  x[5] = 0.4;  // 4.6875 cm/s^2 and 14.0625 deg/s^2: feasible
  EXPECT_EQ(problem.MaxRelativeViolation(x, &where), 0.0);
  x = PaperStart(problem);
  x[0] = 40.0;  // blend 0 fine; blend 1 then needs |v2 - v1| / 2
  EXPECT_EQ(problem.MaxRelativeViolation(x, &where), 0.0);
  x[6] = 0.05;  // tau1: |(0,20,-10)/8 - (30,0,0)/40| / 0.1 = 28.6 cm/s^2
  EXPECT_NEAR(problem.MaxRelativeViolation(x, &where),
              std::max((Eigen::Vector3d(0, 2.5, -1.25) -
                        Eigen::Vector3d(0.75, 0, 0))
                               .norm() /
                           0.1 / 20,
                       (Eigen::Vector3d(0, 30.0 / 8, 0) -
                        Eigen::Vector3d(90.0 / 40, 0, 0))
                               .norm() /
                           0.1 / 15) -
                  1,
              1e-12);
  x = PaperStart(problem);
  x[0] = 1.0;  // T1 below its bound of 2 s
  EXPECT_GE(problem.MaxRelativeViolation(x, &where), 0.5);
  x = PaperStart(problem);
  x[7] = 2.5;  // tau2 > T2/K
  EXPECT_NEAR(problem.MaxRelativeViolation(x, &where), 0.25, 1e-12);
  EXPECT_EQ(where, "(19)[i=2]");
  x[7] = -0.5;
  EXPECT_GT(problem.MaxRelativeViolation(x, &where), 0.0);
  x = PaperStart(problem);
  x[2] = -1;
  EXPECT_EQ(problem.MaxRelativeViolation(x), kInfinity);
}

TEST(PathProblem, ScheduleConversionsAndValidation) {
  const PathProblem problem(Example());
  const std::vector<double> x = {1, 2, 3, 4, 5, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  const Schedule s = problem.ToSchedule(x);
  EXPECT_EQ(s.segment_times, (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(s.blend_half_times,
            (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5, 0.6}));
  EXPECT_EQ(problem.FromSchedule(s), x);
  EXPECT_THROW((void)problem.ToSchedule(std::vector<double>(10)),
               std::invalid_argument);
  EXPECT_THROW((void)problem.FromSchedule(Schedule{}), std::invalid_argument);

  PathSpec bad = Example();
  bad.positions[2] = bad.positions[1];
  bad.angles[1] = 0.0;
  EXPECT_THROW(PathProblem{bad}, PathError);
}

TEST(Generator, DeterministicAndAsSpecified) {
  const PathSpec a = GenerateRandomPath(500, 42);
  const PathSpec b = GenerateRandomPath(500, 42);
  const PathSpec c = GenerateRandomPath(500, 43);
  ASSERT_EQ(a.num_segments(), 500);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.axes, b.axes);
  EXPECT_EQ(a.angles, b.angles);
  EXPECT_NE(a.positions, c.positions);
  // A prefix of a longer path with the same seed is the shorter path.
  const PathSpec longer = GenerateRandomPath(600, 42);
  EXPECT_TRUE(std::equal(a.positions.begin(), a.positions.end(),
                         longer.positions.begin()));

  EXPECT_EQ(a.blend_ratio, 4.0);
  EXPECT_EQ(a.limits.linear_velocity, 40.0);
  EXPECT_EQ(a.limits.linear_acceleration, 20.0);
  EXPECT_NEAR(a.limits.angular_velocity, 45 * kDeg, 1e-15);
  EXPECT_NEAR(a.limits.angular_acceleration, 15 * kDeg, 1e-15);
  EXPECT_NO_THROW(ValidatePathSpec(a));

  int zero_turns = 0, nearly_collinear = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d step = a.positions[i + 1] - a.positions[i];
    EXPECT_GE(step.norm(), 5.0 - 1e-12);
    EXPECT_LE(step.norm(), 60.0 + 1e-12);
    EXPECT_NEAR(a.axes[i].norm(), 1.0, 1e-15);
    EXPECT_GE(a.angles[i], 0.0);
    EXPECT_LE(a.angles[i], 90 * kDeg);
    zero_turns += a.angles[i] == 0.0;
    if (i > 0) {
      const Eigen::Vector3d previous = a.positions[i] - a.positions[i - 1];
      nearly_collinear +=
          step.normalized().dot(previous.normalized()) > std::cos(1.0 * kDeg);
    }
  }
  EXPECT_GT(zero_turns, 25);  // about a tenth
  EXPECT_LT(zero_turns, 80);
  EXPECT_GT(nearly_collinear, 20);
  EXPECT_THROW((void)GenerateRandomPath(0, 1), PathError);
}

// Pinned values guard against accidental changes to the generator (paths in
// tests and benchmarks depend on it). Only +, -, *, /, sqrt produce these
// numbers, so they are the same on every conforming platform.
TEST(Generator, PinnedValues) {
  const PathSpec spec = GenerateRandomPath(3, 2024);
  EXPECT_EQ(spec.positions[0], Eigen::Vector3d::Zero());
  EXPECT_EQ(spec.positions[1],
            Eigen::Vector3d(37.076480406716549, 24.231669707231774,
                            12.36250362726285));
  EXPECT_EQ(spec.positions[3],
            Eigen::Vector3d(62.22849209055169, 42.33482151639187,
                            -24.877526486072881));
  EXPECT_EQ(spec.axes[1], Eigen::Vector3d(0.97074896493412022,
                                          0.019148850763319524,
                                          -0.2393319213848806));
  EXPECT_EQ(spec.angles[0], 0.18581601233784953);
  EXPECT_EQ(spec.angles[2], 0.52009443766928809);
}

TEST(Performance, LargePathsAreLinearTime) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const PathSpec big = GenerateRandomPath(1'000'000, 77);
  const auto t1 = Clock::now();
  EXPECT_EQ(big.num_segments(), 1'000'000);
  EXPECT_LT(std::chrono::duration<double>(t1 - t0).count(), 10.0);

  const PathProblem problem(GenerateRandomPath(100'000, 78));
  const std::vector<double> x = problem.FromSchedule(problem.FeasibleStart());
  EXPECT_EQ(problem.MaxRelativeViolation(x), 0.0);
  std::vector<double> g(problem.num_constraints());
  const SparsityPattern pattern = problem.jacobian_structure();
  std::vector<double> values(pattern.size());
  const auto t2 = Clock::now();
  for (int k = 0; k < 10; ++k) {
    ASSERT_EQ(problem.constraints(x, g), EvalStatus::kOk);
    ASSERT_EQ(problem.jacobian_values(x, values), EvalStatus::kOk);
  }
  const auto t3 = Clock::now();
  EXPECT_LT(std::chrono::duration<double>(t3 - t2).count(), 2.0);
}

TEST(PathProblem, RatioRowsAreTheRelativeUseOfTheLimit) {
  // At any schedule, a ratio row is (a/K_a) - 1 at the end blends and
  // (a/K_a)^2 - 1 in the middle, with a the blend's acceleration.
  const PathProblem ratio(Example(), RowForm::kRatio);
  std::vector<double> x = PaperStart(ratio);
  const auto g = Constraints(ratio, x);
  // Blend 0: a = |v^1| / (2 tau_0) = (D_1 / T_1) / 2 = (30 / 8) / 2.
  EXPECT_NEAR(g[ratio.linear_acceleration_row(0)], (30.0 / 8.0 / 2.0) / 20.0 - 1.0, 1e-14);
  // tau <= 0 cannot be evaluated.
  x[ratio.blend_half_time_index(2)] = 0.0;
  std::vector<double> gg(ratio.num_constraints());
  EXPECT_EQ(ratio.constraints(x, gg), EvalStatus::kFailed);
}

}  // namespace
}  // namespace slp::path
