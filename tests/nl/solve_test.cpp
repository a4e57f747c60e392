// Solves every shared .nl model with the default algorithm and compares the
// objective with the reference (|f - f_ref| <= 1e-6 max(1, |f_ref|) at a
// feasible point). Problems that do not get there are listed below with the
// reason; the test asserts the list exactly, so a regression (a listed-as-
// solved problem failing) and an improvement (a listed failure now solved)
// both fail it and the list is updated on purpose.
//
// docs/benchmarks.md ("AMPL .nl test problems", scripts/nl_benchmarks.py)
// has the full table for all three algorithms.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>

#include "nl_test_util.h"
#include "slp/nl/nl_problem.h"
#include "slp/solver.h"

namespace {

using namespace slp_nl_test;

/// Default algorithm (trust-region SLP, default options): the models that do
/// not reach the reference, and why.
const std::map<std::string, std::string>& KnownFailures() {
  static const std::map<std::string, std::string> failures = {
      // Unconstrained least squares that the second-order (EQP) step
      // does not finish in 500 iterations either (it solves biggs6, brybnd,
      // eigenals, gulf, hatflde, morebv, pfit1ls, rosenbr, vardim and the
      // quadratic hs268; f after 500 iterations as measured with it).
      {"growthls", "iteration limit (badly scaled exponential fit, f = 12.4)"},
      {"heart6ls", "iteration limit (f = 0.42; Ipopt itself needs 876 iterations)"},
      // Constrained.
      {"hs116", "reported locally infeasible: the l1 trust region stalls at "
                "max violation 1.2e-2 from the model's (infeasible) x0"},
  };
  return failures;
}

double Reference(const std::map<std::string, std::string>& row, const std::string& stem) {
  // README: hs116 has a feasible point with f = 97.5875096 below the HS
  // table value; test against that.
  if (stem == "hs116") return std::stod(row.at("strict_objective"));
  if (!row.at("known_optimum").empty()) return std::stod(row.at("known_optimum"));
  return std::stod(row.at("strict_objective"));
}

TEST(NlSolve, DefaultAlgorithmMatchesTheExpectationTable) {
  const auto reference = ReadReference();
  const auto files = NlFiles();
  ASSERT_EQ(files.size(), reference.size());
  int reached = 0;
  std::string summary;
  for (const std::string& file : files) {
    const std::string stem = std::filesystem::path(file).stem().string();
    SCOPED_TRACE(stem);
    slp::nl::NlProblem problem(file);
    const slp::SolveResult r = slp::Solve(problem, slp::SolverOptions{});
    const double f = problem.ModelObjective(r.objective);
    const double f_ref = Reference(reference.at(stem), stem);
    const bool ok = r.feasible && std::abs(f - f_ref) <= 1e-6 * std::max(1.0, std::abs(f_ref));
    reached += ok;
    const bool expected_failure = KnownFailures().count(stem) > 0;
    char line[256];
    std::snprintf(line, sizeof line, "%-9s %-3s f=%-14.8g ref=%-14.8g %s it=%d\n", stem.c_str(),
                  ok ? "ok" : "--", f, f_ref, slp::ToString(r.status), r.iterations);
    summary += line;
    if (ok && expected_failure) {
      ADD_FAILURE() << stem << " now reaches the reference (f = " << f << ", ref " << f_ref
                    << ", " << slp::ToString(r.status)
                    << "): remove it from KnownFailures() (was: " << KnownFailures().at(stem)
                    << ")";
    } else if (!ok && !expected_failure) {
      ADD_FAILURE() << "regression: " << stem << " no longer reaches the reference: f = " << f
                    << ", ref " << f_ref << ", status " << slp::ToString(r.status)
                    << ", feasible " << r.feasible << ", max violation " << r.max_violation
                    << ", " << r.iterations << " iterations. " << r.message;
    }
  }
  EXPECT_EQ(reached, static_cast<int>(files.size() - KnownFailures().size()));
  std::printf("%s%d of %zu reach the reference (default algorithm)\n", summary.c_str(), reached,
              files.size());
  // Every listed failure names a file that exists.
  for (const auto& [stem, reason] : KnownFailures()) {
    EXPECT_TRUE(reference.count(stem)) << stem << " listed but not in reference.csv";
    EXPECT_FALSE(reason.empty());
  }
}

}  // namespace
