// Tests of the pathplan-bench driver: the exact Hessian used for Ipopt, a
// small benchmark run (in-process and forked), ET agreement between our
// default algorithm and Ipopt, and the table. No timing assertions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "bench.h"
#include "path_hessian.h"
#include "slp/path/generator.h"
#include "slp/path/path_problem.h"

namespace {

using pathbench::BenchConfig;
using pathbench::Instance;
using pathbench::SolverKind;

// grad_x (lambda^T g(x)) from the problem's own Jacobian.
std::vector<double> LagrangianGradient(const slp::path::PathProblem& p,
                                       const std::vector<double>& x,
                                       const std::vector<double>& lambda) {
  const slp::SparsityPattern s = p.jacobian_structure();
  std::vector<double> values(s.size());
  EXPECT_EQ(p.jacobian_values(x, values), slp::EvalStatus::kOk);
  std::vector<double> grad(x.size(), 0.0);
  for (std::size_t k = 0; k < s.size(); ++k) grad[s.cols[k]] += lambda[s.rows[k]] * values[k];
  return grad;
}

TEST(ScaledPathHessian, MatchesFiniteDifferencesOfTheJacobian) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const slp::path::PathSpec spec = slp::path::GenerateRandomPath(12, seed);
    const slp::path::PathProblem problem(spec, slp::path::RowForm::kScaled);
    const pathbench::ScaledPathHessian hessian(spec);
    const int n = problem.num_variables(), m = problem.num_constraints();
    std::vector<double> x(n);
    ASSERT_TRUE(problem.start_point(x));
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::uniform_real_distribution<double> u(0.5, 1.5);
    for (double& v : x) v *= u(rng);
    for (int i = 0; i < problem.num_segments(); ++i) x[i] = std::max(x[i], 0.1);
    std::vector<double> lambda(m);
    for (double& l : lambda) l = u(rng) - 1.0;
    // Dense H from the sparse lower triangle.
    std::vector<double> hv(hessian.num_entries());
    hessian.Values(x, lambda, hv);
    std::vector<double> dense(static_cast<std::size_t>(n) * n, 0.0);
    for (int k = 0; k < hessian.num_entries(); ++k) {
      const int r = hessian.rows()[k], c = hessian.cols()[k];
      ASSERT_GE(r, c);
      dense[r * n + c] += hv[k];
      if (r != c) dense[c * n + r] += hv[k];
    }
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      std::vector<double> xp = x, xm = x;
      xp[j] += h;
      xm[j] -= h;
      const auto gp = LagrangianGradient(problem, xp, lambda);
      const auto gm = LagrangianGradient(problem, xm, lambda);
      for (int i = 0; i < n; ++i) {
        const double fd = (gp[i] - gm[i]) / (2 * h);
        EXPECT_NEAR(dense[i * n + j], fd, 1e-5 * (1.0 + std::abs(fd)))
            << "seed " << seed << " entry (" << i << ", " << j << ")";
      }
    }
  }
}

BenchConfig SmallConfig(pathbench::Isolation isolation) {
  BenchConfig config;
  for (std::uint64_t seed : {1u, 2u}) {
    Instance i;
    i.segments = 50;
    i.seed = seed;
    config.instances.push_back(i);
  }
  config.solvers = {SolverKind::kTrustRegion, SolverKind::kIpopt};
  config.repeat = 1;
  config.isolation = isolation;
  config.settings.time_limit = 60;
  return config;
}

void ExpectAgreement(const std::vector<pathbench::BenchRow>& rows) {
  const int expected_per_instance = pathbench::IpoptAvailable() ? 2 : 1;
  ASSERT_EQ(rows.size(), 2u * expected_per_instance);
  for (const auto& row : rows) {
    EXPECT_TRUE(row.median.ok) << row.median.status;
    EXPECT_GT(row.median.et, 0.0);
    EXPECT_LE(row.median.relative_violation, 1e-6) << pathbench::ToString(row.solver);
    if (row.solver == SolverKind::kTrustRegion) {
      EXPECT_EQ(row.median.status, "converged");
      EXPECT_GT(row.median.lp_solves, 0);
      // Ours is never worse than the best ET found (Ipopt included).
      EXPECT_LE(row.gap_to_best, 1e-7);
    } else {
      EXPECT_EQ(row.median.status, "Solve_Succeeded");
      EXPECT_LE(std::abs(row.gap_to_best), 1e-7);
    }
  }
}

TEST(Benchmark, SmallPathsInProcessAgreeWithIpopt) {
  const auto rows = pathbench::RunBenchmark(SmallConfig(pathbench::Isolation::kInProcess));
  ExpectAgreement(rows);
  for (const auto& row : rows) EXPECT_EQ(row.median.peak_kb, -1);
}

TEST(Benchmark, ForkedSolvesReportMemoryAndTheSameResult) {
  const auto forked = pathbench::RunBenchmark(SmallConfig(pathbench::Isolation::kFork));
  ExpectAgreement(forked);
  const auto local = pathbench::RunBenchmark(SmallConfig(pathbench::Isolation::kInProcess));
  ASSERT_EQ(forked.size(), local.size());
  for (std::size_t k = 0; k < forked.size(); ++k) {
    EXPECT_GT(forked[k].median.peak_kb, 0);
    EXPECT_EQ(forked[k].median.et, local[k].median.et);  // deterministic
    EXPECT_EQ(forked[k].median.iterations, local[k].median.iterations);
  }
  if (pathbench::IpoptAvailable()) {
    EXPECT_GT(forked[0].ratio_to_ipopt, 0.0);
  }
}

TEST(Benchmark, PaperExampleAndFeasiblePointMethods) {
  BenchConfig config;
  Instance paper;
  paper.file = std::string(SLP_SOURCE_DIR) + "/problems/path/examples/luh-lin-1981.json";
  config.instances = {paper};
  config.solvers = {SolverKind::kTrustRegion, SolverKind::kDapa, SolverKind::kMap,
                    SolverKind::kIpopt};
  config.repeat = 1;
  config.isolation = pathbench::Isolation::kInProcess;
  const auto rows = pathbench::RunBenchmark(config);
  ASSERT_GE(rows.size(), 3u);
  EXPECT_EQ(rows[0].instance.Label(), "luh-lin-1981.json");
  for (const auto& row : rows) {
    EXPECT_TRUE(row.median.ok);
    EXPECT_LE(row.median.relative_violation, 1e-6);
    EXPECT_GE(row.gap_to_best, -1e-7);
  }
  EXPECT_LE(rows[0].gap_to_best, 1e-7);  // trust region reaches the best ET
  // DAPA and MAP as `pathplan solve` runs them (ratio rows; the paper's
  // rows and tables are tested in tests/pathplan): both end below the
  // paper's start (ET 41) and near the optimum 17.968.
  EXPECT_LT(rows[1].median.et, 18.6);  // DAPA with reset
  EXPECT_LT(rows[2].median.et, 18.1);  // modified MAP
}

TEST(Benchmark, TableHasEveryColumn) {
  pathbench::BenchRow row;
  row.instance.segments = 100;
  row.median.ok = true;
  row.median.status = "converged";
  row.median.et = 123.5;
  row.median.seconds = 0.5;
  row.median.lp_seconds = 0.25;
  row.median.evaluation_seconds = 0.05;
  row.median.kkt_seconds = 0.1;
  row.median.peak_kb = 2048;
  row.ratio_to_ipopt = 7.0;
  std::ostringstream md, text;
  pathbench::PrintTable({row}, md, true);
  pathbench::PrintTable({row}, text, false);
  for (const char* s : {"| M", "ET [s]", "LP %", "eval %", "KKT %", "rest %", "peak MB",
                        "Ipopt/ours", "123.500000", "7.00", "2.0", "| 100 "})
    EXPECT_NE(md.str().find(s), std::string::npos) << s << "\n" << md.str();
  // The shares: LP 50, evaluation 10, KKT 20, the rest 20 (per cent).
  EXPECT_NE(md.str().find("|   50 |     10 |    20 |     20 |"), std::string::npos) << md.str();
  EXPECT_EQ(text.str().find('|'), std::string::npos);
}

TEST(Benchmark, ParsesSolverNames) {
  EXPECT_EQ(pathbench::ParseSolver("tr"), SolverKind::kTrustRegion);
  EXPECT_EQ(pathbench::ParseSolver("ipopt"), SolverKind::kIpopt);
  EXPECT_THROW((void)pathbench::ParseSolver("simplex"), std::invalid_argument);
}

}  // namespace
