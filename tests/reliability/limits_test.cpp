// Iteration and wall-time limits, and LP backend failures, end a solve
// cleanly with the best feasible point found so far (issue #8, item 5).
#include <gtest/gtest.h>

#include <memory>
#include <stdexcept>

#include "plan.h"
#include "../support/forwarding_backend.h"
#include "slp/lp_backend.h"
#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "slp/solver.h"

namespace {

using slp::Algorithm;
using slp::SolveStatus;

slp::path::PathSpec Example() {
  return slp::path::ReadPathFile(std::string(SLP_SOURCE_DIR) +
                                 "/problems/path/examples/luh-lin-1981.json");
}

const Algorithm kAll[] = {Algorithm::kMap, Algorithm::kDapa, Algorithm::kTrustRegion};

void ExpectFeasiblePoint(const slp::path::PathProblem& problem, const slp::SolveResult& r) {
  ASSERT_EQ(r.x.size(), static_cast<std::size_t>(problem.num_variables())) << r.BriefReport();
  EXPECT_TRUE(r.feasible) << r.BriefReport();
  EXPECT_LE(problem.MaxRelativeViolation(r.x), 1e-9) << r.BriefReport();
  // Every status but success says why it stopped.
  if (r.status != SolveStatus::kConverged) {
    EXPECT_FALSE(r.message.empty());
  }
}

TEST(Limits, IterationLimitReturnsBestFeasiblePoint) {
  for (Algorithm a : kAll) {
    for (const auto& spec : {Example(), slp::path::GenerateRandomPath(30, 7)}) {
      pathplan::PlanSettings s;
      s.algorithm = a;
      s.max_iterations = 2;
      slp::path::PathProblem problem(spec, pathplan::RowFormOf(s));
      const slp::SolveResult r = slp::Solve(problem, pathplan::MakeOptions(problem, s));
      SCOPED_TRACE(slp::ToString(a));
      EXPECT_EQ(r.status, SolveStatus::kIterationLimit) << r.BriefReport();
      EXPECT_LE(r.iterations, 2);
      ExpectFeasiblePoint(problem, r);
      // The returned point is no worse than the start.
      std::vector<double> x0(problem.num_variables());
      ASSERT_TRUE(problem.start_point(x0));
      double f0 = 0.0;
      ASSERT_EQ(problem.objective(x0, f0), slp::EvalStatus::kOk);
      EXPECT_LE(r.objective, f0 * (1 + 1e-12));
    }
  }
}

TEST(Limits, TinyTimeLimitReturnsBestFeasiblePoint) {
  for (Algorithm a : kAll) {
    pathplan::PlanSettings s;
    s.algorithm = a;
    s.time_limit = 1e-9;
    const pathplan::PlanOutcome o = pathplan::Plan(slp::path::GenerateRandomPath(50, 3), s);
    SCOPED_TRACE(slp::ToString(a));
    EXPECT_EQ(o.result.status, SolveStatus::kTimeLimit) << o.result.BriefReport();
    EXPECT_TRUE(o.result.feasible) << o.result.BriefReport();
    EXPECT_LE(o.relative_violation, 1e-9);
    EXPECT_LT(o.result.solve_seconds, 5.0);
  }
}

// Wraps CLP; the k-th Solve() (1-based) fails by returning kError or by
// throwing.
class FailingBackend final : public slp::testing::ForwardingBackend {
 public:
  enum class Mode { kError, kThrow, kThrowNonStd, kLoadFails };
  /// persistent: every Solve() from the k-th on fails, not only the k-th.
  FailingBackend(int fail_at, Mode mode, bool persistent = false)
      : fail_at_(fail_at), mode_(mode), persistent_(persistent) {}

  bool Load(const slp::LpModel& model) override {
    if (mode_ == Mode::kLoadFails) {
      error_ = "injected load failure";
      return false;
    }
    return ForwardingBackend::Load(model);
  }
  slp::LpStatus Solve(const slp::LpSolveOptions& options) override {
    ++solves_;
    if (solves_ == fail_at_ || (persistent_ && solves_ > fail_at_)) {
      failed_ = true;
      switch (mode_) {
        case Mode::kError:
          error_ = "injected LP error";
          return slp::LpStatus::kError;
        case Mode::kThrow: throw std::runtime_error("injected CLP exception");
        case Mode::kThrowNonStd: throw 42;
        case Mode::kLoadFails: break;
      }
    }
    return ForwardingBackend::Solve(options);
  }
  const std::string& last_error() const override {
    return failed_ ? error_ : ForwardingBackend::last_error();
  }
  std::string name() const override { return "failing-clp"; }

  bool failed() const { return failed_; }

 private:
  int fail_at_;
  Mode mode_;
  bool persistent_;
  int solves_ = 0;
  bool failed_ = false;
  std::string error_;
};

TEST(LpFailure, EndsCleanlyWithLpFailureAndAFeasiblePoint) {
  // A backend that fails from its k-th solve on (error status, std
  // exception, non-std exception): the solve ends with kLpFailure and the
  // best feasible point. A single failure may instead be recovered from (the
  // trust region retries cold and shrinks its radius): then any status, but
  // still no throw and a feasible point.
  const slp::path::PathSpec spec = Example();
  for (Algorithm a : kAll) {
    for (auto mode : {FailingBackend::Mode::kError, FailingBackend::Mode::kThrow,
                      FailingBackend::Mode::kThrowNonStd}) {
      for (bool persistent : {true, false}) {
        for (int k = 1; k <= 6; ++k) {
          pathplan::PlanSettings s;
          s.algorithm = a;
          slp::path::PathProblem problem(spec, pathplan::RowFormOf(s));
          FailingBackend backend(k, mode, persistent);
          SCOPED_TRACE(std::string(slp::ToString(a)) + " mode " +
                       std::to_string(static_cast<int>(mode)) + " k=" + std::to_string(k) +
                       (persistent ? " persistent" : " once"));
          slp::SolveResult r;
          ASSERT_NO_THROW(r = slp::Solve(problem, pathplan::MakeOptions(problem, s), backend));
          if (!backend.failed()) continue;  // solved in fewer than k LPs
          if (persistent) {
            EXPECT_EQ(r.status, SolveStatus::kLpFailure) << r.BriefReport();
          }
          // The example's start is feasible, so a point is always returned.
          ExpectFeasiblePoint(problem, r);
        }
      }
    }
  }
}

TEST(LpFailure, LoadFailureIsReported) {
  const slp::path::PathSpec spec = Example();
  for (Algorithm a : kAll) {
    pathplan::PlanSettings s;
    s.algorithm = a;
    slp::path::PathProblem problem(spec, pathplan::RowFormOf(s));
    FailingBackend backend(0, FailingBackend::Mode::kLoadFails);
    slp::SolveResult r;
    ASSERT_NO_THROW(r = slp::Solve(problem, pathplan::MakeOptions(problem, s), backend));
    EXPECT_EQ(r.status, SolveStatus::kLpFailure) << r.BriefReport();
    EXPECT_FALSE(r.message.empty());
  }
}

}  // namespace
