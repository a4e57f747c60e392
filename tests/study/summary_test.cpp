// Tests of slp-study's summaries and performance profiles on hand-made data.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "plots.h"
#include "summary.h"
#include "study.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Write(const std::string& name, const std::string& text) {
  const std::string f = testing::TempDir() + "/slp_study_sum_" + name;
  std::ofstream(f) << text;
  return f;
}

// problem A: best known 10 (from the runs); problem B: reference 100.
const char* kLines =
    R"({"key":"A|map|s|given","problem":"A","algorithm":"map","label":"default","start":"given","status":"converged","feasible":true,"objective":10.0,"iterations":4,"lp_solves":5,"seconds":0.5,"max_violation":0})"
    "\n"
    R"({"key":"A|map|s|r1","problem":"A","algorithm":"map","label":"default","start":"r1","status":"stalled","feasible":true,"objective":11.0,"iterations":8,"lp_solves":9,"seconds":1.5,"max_violation":0})"
    "\n"
    R"({"key":"A|map|s|r2","problem":"A","algorithm":"map","label":"default","start":"r2","status":"iteration_limit","feasible":false,"objective":null,"iterations":20,"lp_solves":30,"seconds":2.5,"max_violation":null})"
    "\n"
    R"({"key":"A|dapa|s|given","problem":"A","algorithm":"dapa","label":"default","start":"given","status":"converged","feasible":true,"objective":12.5,"iterations":2,"lp_solves":2,"seconds":0.1,"max_violation":0})"
    "\n"
    R"({"key":"B|map|s|given","problem":"B","algorithm":"map","label":"default","start":"given","status":"converged","feasible":true,"objective":101.0,"iterations":6,"lp_solves":6,"seconds":0.2,"max_violation":0,"reference":100.0})"
    "\n";

}  // namespace

TEST(StudySummary, StatisticsOfAHandMadeFile) {
  const std::string f = Write("a.jsonl", kLines);
  const auto records = study::LoadRecords({f});
  ASSERT_EQ(records.size(), 5u);
  const auto best = study::BestKnown(records);
  EXPECT_DOUBLE_EQ(best.at("A"), 10.0);
  EXPECT_DOUBLE_EQ(best.at("B"), 100.0);  // the reference, not the best run
  const auto rows = study::Summarize(records, best);
  ASSERT_EQ(rows.size(), 3u);
  const study::SummaryRow& a_map = rows[0];
  EXPECT_EQ(a_map.problem, "A");
  EXPECT_EQ(a_map.algorithm, "map");
  EXPECT_EQ(a_map.runs, 3);
  EXPECT_EQ(a_map.converged, 1);
  EXPECT_EQ(a_map.feasible, 2);
  EXPECT_NEAR(a_map.success_rate, 1.0 / 3, 1e-15);
  EXPECT_DOUBLE_EQ(a_map.median_iterations, 8);
  EXPECT_DOUBLE_EQ(a_map.worst_iterations, 20);
  EXPECT_DOUBLE_EQ(a_map.median_lp_solves, 9);
  EXPECT_DOUBLE_EQ(a_map.worst_lp_solves, 30);
  EXPECT_DOUBLE_EQ(a_map.median_objective, 10.5);
  EXPECT_DOUBLE_EQ(a_map.median_gap, 0.05);  // gaps 0 and 0.1
  EXPECT_DOUBLE_EQ(a_map.worst_gap, 0.1);
  EXPECT_DOUBLE_EQ(a_map.median_seconds, 1.5);
  EXPECT_DOUBLE_EQ(a_map.worst_seconds, 2.5);
  EXPECT_EQ(rows[1].algorithm, "dapa");
  EXPECT_DOUBLE_EQ(rows[1].median_gap, 0.25);
  EXPECT_EQ(rows[2].problem, "B");
  EXPECT_DOUBLE_EQ(rows[2].median_gap, 0.01);
  // A command line reference overrides both.
  EXPECT_DOUBLE_EQ(study::BestKnown(records, {{"A", 9.0}}).at("A"), 9.0);
  // Across problems: map has 4 runs (3 of A, 1 of B).
  const auto all = study::Summarize(records, best, true);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].problem, "(all)");
  EXPECT_EQ(all[0].runs, 4);
  EXPECT_EQ(all[0].converged, 2);
  EXPECT_DOUBLE_EQ(all[0].median_gap, 0.01);  // gaps 0, 0.1, 0.01
  // Tables.
  std::ostringstream csv, md;
  study::WriteSummaryCsv(csv, rows);
  study::WriteSummaryMarkdown(md, rows);
  EXPECT_NE(csv.str().find("A,map,default,3,1,0.3333,2,8,20,9,30,10.5,10,5.000e-02,1.000e-01,1.5,2.5"),
            std::string::npos)
      << csv.str();
  EXPECT_NE(md.str().find("| A | map | default | 3 | 1 (33 %) | 2 | 8 / 20 |"), std::string::npos) << md.str();
}

TEST(StudySummary, MergedShardsKeepTheLastRecordOfAKey) {
  std::string lines = kLines;
  const std::string a = Write("m1.jsonl", lines.substr(0, lines.find('\n') + 1));
  const std::string b = Write("m2.jsonl", lines + R"({"key":"A|map|s|given","problem":"A","algorithm":"map","status":"stalled","feasible":true,"objective":10.5,"iterations":4})");
  std::vector<std::string> notes;
  const auto records = study::LoadRecords({a, b}, &notes);
  EXPECT_EQ(records.size(), 5u);
  EXPECT_EQ(records[0].status, "stalled");  // the later, complete record
  EXPECT_TRUE(notes.empty());
  // An incomplete last line is skipped with a note; a bad middle line throws.
  const std::string c = Write("m3.jsonl", lines + R"({"key":"x","prob)");
  EXPECT_EQ(study::LoadRecords({c}, &notes).size(), 5u);
  EXPECT_EQ(notes.size(), 1u);
  const std::string d = Write("m4.jsonl", "{\"key\":\"x\"}\n" + lines);
  EXPECT_THROW((void)study::LoadRecords({d}), study::StudyError);
}

TEST(StudyProfile, DolanMoreOnAHandMadeTable) {
  // 4 problems x 3 solvers; problem 2 is solved by nobody.
  const std::vector<std::vector<double>> cost = {
      {1, 2, kInf},
      {4, 2, 8},
      {kInf, kInf, kInf},
      {3, 3, 6},
  };
  const study::Profile p = study::ComputeProfile(cost, {"a", "b", "c"});
  EXPECT_EQ(p.taus, (std::vector<double>{1, 2, 4}));
  // ratios
  EXPECT_DOUBLE_EQ(p.ratios[0][1], 2);
  EXPECT_DOUBLE_EQ(p.ratios[1][0], 2);
  EXPECT_DOUBLE_EQ(p.ratios[1][2], 4);
  EXPECT_TRUE(std::isinf(p.ratios[0][2]));
  EXPECT_TRUE(std::isinf(p.ratios[2][0]));
  // a: r = 1, 2, inf, 1 -> rho(1) = .5, rho(2) = .75
  EXPECT_EQ(p.rho[0], (std::vector<double>{0.5, 0.75, 0.75}));
  // b: r = 2, 1, inf, 1
  EXPECT_EQ(p.rho[1], (std::vector<double>{0.5, 0.75, 0.75}));
  // c: r = inf, 4, inf, 2
  EXPECT_EQ(p.rho[2], (std::vector<double>{0.0, 0.25, 0.5}));
  EXPECT_DOUBLE_EQ(p.wins(2), 0.0);
  EXPECT_DOUBLE_EQ(p.solved(2), 0.5);
  EXPECT_THROW((void)study::ComputeProfile({{1, 0}}, {"a", "b"}), study::StudyError);
  EXPECT_THROW((void)study::ComputeProfile({{1}}, {"a", "b"}), study::StudyError);
}

TEST(StudyProfile, CostTableFromRecords) {
  const auto records = study::LoadRecords({Write("p.jsonl", kLines)});
  const auto best = study::BestKnown(records);
  const auto t = study::BuildCostTable(records, "iterations", study::ParseSuccess("converged"), best);
  EXPECT_EQ(t.solvers, (std::vector<std::string>{"map", "dapa"}));
  EXPECT_EQ(t.problems, (std::vector<std::string>{"A", "A r1", "A r2", "B"}));
  EXPECT_DOUBLE_EQ(t.cost[0][0], 4);
  EXPECT_DOUBLE_EQ(t.cost[0][1], 2);
  EXPECT_TRUE(std::isinf(t.cost[1][0]));  // stalled is a failure
  EXPECT_TRUE(std::isinf(t.cost[3][1]));  // no dapa run of B
  // gap criterion: A r1 (gap 0.1) counts with tolerance 0.2, not 0.05.
  const auto g = study::BuildCostTable(records, "seconds", study::ParseSuccess("gap:0.2"), best);
  EXPECT_DOUBLE_EQ(g.cost[1][0], 1.5);
  EXPECT_TRUE(std::isinf(study::BuildCostTable(records, "seconds", study::ParseSuccess("gap:0.05"), best).cost[1][0]));
  EXPECT_THROW((void)study::ParseSuccess("gap:x"), study::StudyError);
  EXPECT_THROW((void)study::BuildCostTable(records, "lp", study::ParseSuccess("converged"), best),
               study::StudyError);
  EXPECT_DOUBLE_EQ(study::Median({3, 1, 2, 10}), 2.5);
}

// A study on two threads writes its lines as the runs finish; the tables and
// figures must come out in study order whatever that order was.
TEST(StudySummary, RecordsComeBackInStudyOrder) {
  auto line = [](const std::string& key, const std::string& index) {
    return R"({"key":")" + key + R"(","problem":"P","algorithm":"dapa","label":")" + key + R"(",)" + index +
           R"("start":"given","status":"stalled","feasible":true,"objective":1.0,"iterations":1,"lp_solves":1,"seconds":0.1,"max_violation":0})" +
           "\n";
  };
  const std::string f = Write("order.jsonl", line("c", R"("index":2,)") + line("none", "") +
                                                 line("a", R"("index":0,)") + line("b", R"("index":1,)"));
  const auto records = study::LoadRecords({f});
  ASSERT_EQ(records.size(), 4u);
  EXPECT_EQ(records[0].key, "a");
  EXPECT_EQ(records[1].key, "b");
  EXPECT_EQ(records[2].key, "c");
  EXPECT_EQ(records[3].key, "none");  // no index: after the indexed runs
  const auto rows = study::Summarize(records, study::BestKnown(records));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].label, "a");
  EXPECT_EQ(rows[2].label, "c");
}

TEST(StudyPlots, WithoutGnuplotTheScriptAndDataStay) {
  const std::string dir = testing::TempDir() + "/slp_study_plot";
  std::filesystem::remove_all(dir);
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent-dir", 1);
  const study::Profile p = study::ComputeProfile({{1, 2}, {3, 1}}, {"a", "b"});
  const study::PlotOutcome out = study::PlotProfile(p, dir + "/profile.svg", "t", "iterations");
  setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(out.drawn);
  EXPECT_NE(out.message.find("gnuplot not found"), std::string::npos) << out.message;
  EXPECT_TRUE(std::filesystem::exists(dir + "/profile.gp"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/profile.dat"));
  EXPECT_THROW((void)study::PlotProfile(p, dir + "/profile.pdf", "t", "iterations"), study::StudyError);
}
