// End to end: the trust region on the paper's path example (RowForm::kScaled)
// converges to a KKT point certified to 1e-8. The optimum is not a vertex
// (and tau_2 is free in an interval), so the trust region alone stalls near
// sqrt(eps); the active-set Newton polish (slp/src/polish.cpp) finishes it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <span>
#include <string>

#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "slp/solver.h"

namespace slp::path {
namespace {

PathSpec Example() {
  return ReadPathFile(std::string(SLP_SOURCE_DIR) + "/problems/path/examples/luh-lin-1981.json");
}

/// The example started from T = tau = 0.1 (infeasible: the engine projects
/// T onto its lower bounds, the acceleration rows are violated).
class TinyStart : public PathProblem {
 public:
  using PathProblem::PathProblem;
  bool start_point(std::span<double> x) const override {
    std::fill(x.begin(), x.end(), 0.1);
    return true;
  }
};

SolverOptions Options() {
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  o.feasibility.absolute = 1e-9;
  o.feasibility.relative = 0.0;
  o.termination.kkt_tolerance = 1e-8;
  return o;
}

void ExpectCertified(const SolveResult& r, const char* what) {
  std::printf("%s: %s\n  KKT (%s): stationarity %.3g, complementarity %.3g, violation %.3g; "
              "%d iterations, %.4f s\n",
              what, r.BriefReport().c_str(), r.kkt.multiplier_source.c_str(), r.kkt.stationarity,
              r.kkt.complementarity, r.max_violation, r.iterations, r.solve_seconds);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << what << ": " << r.message;
  EXPECT_TRUE(r.feasible) << what;
  EXPECT_LT(r.objective, 17.985) << what;
  EXPECT_LE(r.kkt.stationarity, 1e-8) << what;
  EXPECT_LE(r.kkt.complementarity, 1e-8) << what;
  EXPECT_LE(r.max_violation, 1e-9) << what;
}

TEST(PolishPath, PaperExampleIsCertified) {
  const PathProblem problem(Example(), RowForm::kScaled);
  const SolveResult r = Solve(problem, Options());
  ExpectCertified(r, "paper start");
  // The certificate's KKT work is timed, apart from the LPs and evaluations.
  EXPECT_GT(r.kkt_seconds, 0.0);
  EXPECT_LE(r.lp_seconds + r.evaluation_seconds + r.kkt_seconds, r.solve_seconds);

  // For the record: the same solve without the polish.
  SolverOptions off = Options();
  off.trust_region.polish = false;
  const SolveResult raw = Solve(problem, off);
  std::printf("without polish: %s\n  KKT (%s): stationarity %.3g, complementarity %.3g\n",
              raw.BriefReport().c_str(), raw.kkt.multiplier_source.c_str(),
              raw.kkt.stationarity, raw.kkt.complementarity);
  // The polish never makes the point worse.
  EXPECT_LE(r.objective, raw.objective + 1e-12 * (1.0 + raw.objective));
}

TEST(PolishPath, InfeasibleStartReachesTheSameOptimum) {
  const PathProblem paper(Example(), RowForm::kScaled);
  const SolveResult reference = Solve(paper, Options());
  const TinyStart problem(Example(), RowForm::kScaled);
  const SolveResult r = Solve(problem, Options());
  ExpectCertified(r, "start T = tau = 0.1");
  EXPECT_NEAR(r.objective, reference.objective, 1e-6);
}

// When the early polish has certified the final iterate, that certificate
// is the result's: Finish solves no further LP (before, one certificate LP
// per solve, 19 % of the example's time). Every LP is then one an iteration
// record counts.
TEST(PolishPath, EarlyPolishCertificateIsReusedWithoutAnotherLp) {
  const PathProblem problem(Example(), RowForm::kRatio);
  SolverOptions o;
  o.algorithm = Algorithm::kTrustRegion;
  const SolveResult r = Solve(problem, o);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ASSERT_NE(r.message.find("Newton polish"), std::string::npos) << r.message;
  int recorded = 0;
  for (const IterationRecord& rec : r.history) recorded += rec.lp_solves;
  EXPECT_EQ(r.lp_solves, recorded);
  EXPECT_LE(std::max(r.kkt.stationarity, r.kkt.complementarity), o.termination.kkt_tolerance);
}

}  // namespace
}  // namespace slp::path
