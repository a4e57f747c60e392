// reproduction_test.cpp — the paper's Tables 1-3 from our MAP and DAPA, and
// the trust-region method beating them; every schedule checked by the
// independent sampler.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plan.h"
#include "slp/path/path_io.h"
#include "slp/path/trajectory.h"

namespace {

using pathplan::PaperSchemes;
using pathplan::PaperSettings;
using pathplan::Plan;
using pathplan::PlanOutcome;

slp::path::PathSpec Example() {
  return slp::path::ReadPathFile(std::string(SLP_SOURCE_DIR) +
                                 "/problems/path/examples/luh-lin-1981.json");
}

// Independent check: sampled motion within every limit to 1e-9 relative.
void ExpectWithinLimits(const slp::path::PathSpec& spec, const PlanOutcome& o) {
  ASSERT_TRUE(o.result.feasible);
  const slp::path::LimitReport rep = slp::path::CheckLimits(spec, o.schedule, 1e-3);
  EXPECT_TRUE(rep.within(1e-9)) << "v " << rep.max_linear_velocity_ratio << " a "
                                << rep.max_linear_acceleration_ratio << " w "
                                << rep.max_angular_velocity_ratio << " alpha "
                                << rep.max_angular_acceleration_ratio;
  EXPECT_LE(o.relative_violation, 1e-9);
}

const pathplan::PaperScheme& Scheme(int k) { return PaperSchemes().at(k); }

TEST(Paper, DapaWithResetMatchesTable3) {
  const auto spec = Example();
  const auto& paper = Scheme(2);
  const PlanOutcome o = Plan(spec, PaperSettings(paper));
  const auto& h = o.result.history;
  ASSERT_EQ(h.size(), paper.et.size()) << "seven iterations";
  for (std::size_t k = 0; k < h.size(); ++k)
    EXPECT_NEAR(h[k].objective, paper.et[k], 0.002) << "iteration " << k;
  for (std::size_t k = 1; k < h.size(); ++k)
    EXPECT_EQ(h[k].contractions, paper.contractions[k - 1]) << "iteration " << k;
  EXPECT_NEAR(o.total_time, 18.543, 0.002);
  ExpectWithinLimits(spec, o);
}

TEST(Paper, DapaWithoutResetMatchesTable2) {
  const auto spec = Example();
  const auto& paper = Scheme(1);
  const PlanOutcome o = Plan(spec, PaperSettings(paper));
  const auto& h = o.result.history;
  ASSERT_GE(h.size(), 7u);
  for (std::size_t k = 1; k <= 6; ++k)
    EXPECT_NEAR(h[k].objective, paper.et[k], 0.003) << "iteration " << k;
  EXPECT_NEAR(o.total_time, 19.835, 0.05);
  ExpectWithinLimits(spec, o);
}

TEST(Paper, ModifiedMapReaches17_99Within15Iterations) {
  const auto spec = Example();
  const auto& paper = Scheme(0);
  const PlanOutcome o = Plan(spec, PaperSettings(paper));
  EXPECT_LE(o.result.iterations, 15);
  EXPECT_LE(o.total_time, 17.99);
  // Accepted iterates follow Table 1 wherever the paper's iterate moved.
  const auto& h = o.result.history;
  for (std::size_t k = 1; k < std::min(h.size(), paper.et.size()); ++k)
    if (!std::isnan(paper.et[k]) && h[k].accepted) {
      EXPECT_NEAR(h[k].objective, paper.et[k], 0.003) << k;
    }
  ExpectWithinLimits(spec, o);
}

TEST(Paper, PaperSchemesStopShortOfTheOptimum) {
  // None of the paper's answers is a KKT point; the certificate says so.
  const auto spec = Example();
  for (const auto& scheme : PaperSchemes()) {
    const PlanOutcome o = Plan(spec, PaperSettings(scheme));
    EXPECT_EQ(o.result.status, slp::SolveStatus::kStalled) << scheme.name;
    EXPECT_GT(o.result.kkt.stationarity, 1e-3) << scheme.name;
  }
}

TEST(Paper, TrustRegionBeatsEveryPaperAnswer) {
  const auto spec = Example();
  pathplan::PlanSettings s;  // defaults: trust region, scaled rows
  const PlanOutcome o = Plan(spec, s);
  EXPECT_LT(o.total_time, 17.985);
  EXPECT_LE(o.result.max_violation, 1e-9);
  ExpectWithinLimits(spec, o);
}

TEST(Paper, HistoryJsonHasOneEntryPerIteration) {
  const auto spec = Example();
  const auto& paper = Scheme(2);
  const pathplan::PlanSettings s = PaperSettings(paper);
  const PlanOutcome o = Plan(spec, s);
  const nlohmann::json j = pathplan::ResultJson(o, s);
  ASSERT_EQ(j["history"].size(), o.result.history.size());
  EXPECT_EQ(j["history"][0]["iteration"], 0);
  EXPECT_EQ(j["history"][0]["total_time"], 42.0);
  EXPECT_EQ(j["algorithm"], "dapa");
  EXPECT_EQ(j["reset"], "indifference");
  EXPECT_EQ(j["segment_times"].size(), 5u);
  EXPECT_EQ(j["blend_half_times"].size(), 6u);
  for (const auto& key : {"status", "total_time", "iterations", "lp_solves", "max_violation",
                          "solve_seconds", "lp_seconds", "evaluation_seconds", "kkt_seconds",
                          "kkt"})
    EXPECT_TRUE(j.contains(key)) << key;
  // The parts of the solve time are disjoint.
  EXPECT_LE(j["lp_seconds"].get<double>() + j["evaluation_seconds"].get<double>() +
                j["kkt_seconds"].get<double>(),
            j["solve_seconds"].get<double>());
  // Per-iteration cost for convergence studies: wall time never decreases
  // and the simplex iterations add up to the solve's total.
  double previous = 0.0;
  long simplex = 0;
  for (const auto& e : j["history"]) {
    ASSERT_TRUE(e.contains("seconds") && e.contains("lp_iterations"));
    EXPECT_GE(e["seconds"].get<double>(), previous);
    previous = e["seconds"].get<double>();
    simplex += e["lp_iterations"].get<long>();
  }
  EXPECT_LE(previous, o.result.solve_seconds);
  EXPECT_EQ(simplex, o.result.lp_iterations);
}

}  // namespace
