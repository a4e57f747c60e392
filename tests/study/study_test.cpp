// Tests of slp-study's study model: grid expansion, keys, sharding, bad
// study files, flags, start points.
#include <gtest/gtest.h>

#include <set>

#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "study.h"

using nlohmann::json;
using study::ExpandRuns;
using study::ParseStudy;
using RunT = study::Run;
using study::Study;
using study::StudyError;

namespace {

Study Parse(const std::string& text) { return ParseStudy(json::parse(text), "", "s.json"); }

std::string ErrorOf(const std::string& text) {
  try {
    (void)Parse(text);
  } catch (const StudyError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kGridStudy = R"({
  "name": "grid",
  "problems": ["paper", {"generate": {"segments": [20, 40], "count": 2, "seed": 5}}],
  "algorithms": ["dapa", {"name": "map", "grid": {"step_bounds": [[8, 1], [4, 0.5]]}}, "trust-region"],
  "grid": {"lambda": [0.2, 0.5], "reset": [true, false], "time_limit": 5},
  "starts": ["given", {"scaled": 2}]
})";

}  // namespace

TEST(StudyGrid, ExpandsEveryCombinationInOrder) {
  const Study s = Parse(kGridStudy);
  ASSERT_EQ(s.problems.size(), 3u);
  EXPECT_EQ(s.problems[1].id, "gen-m20-s5");
  EXPECT_EQ(s.problems[2].id, "gen-m40-s6");
  const std::vector<RunT> runs = ExpandRuns(s);
  // Per problem: dapa 2 lambda x 2 reset, map 2 bounds x 2 reset, tr 2 reset;
  // each with 2 starts.
  ASSERT_EQ(runs.size(), 3u * (4 + 4 + 2) * 2);
  std::set<std::string> keys;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, i);
    EXPECT_TRUE(keys.insert(runs[i].key).second) << runs[i].key;
  }
  EXPECT_EQ(runs[0].key, "paper|dapa|reset=true;lambda=0.2;time_limit=5|given");
  EXPECT_EQ(runs[0].label, "reset=true,lambda=0.2");  // time_limit is fixed: not in the label
  EXPECT_EQ(runs[1].key, "paper|dapa|reset=true;lambda=0.2;time_limit=5|scaled(2)");
  EXPECT_EQ(runs[2].key, "paper|dapa|reset=true;lambda=0.5;time_limit=5|given");
  EXPECT_EQ(runs[8].key, "paper|map|reset=true;step_bounds=[8,1];time_limit=5|given");
  EXPECT_EQ(runs[16].key, "paper|trust-region|reset=true;time_limit=5|given");
  for (const RunT& r : runs) {
    if (r.algorithm != slp::Algorithm::kDapa) {
      for (const auto& st : r.settings) EXPECT_NE(st.name, "lambda") << r.key;
    }
  }
  // Expansion is deterministic.
  const std::vector<RunT> again = ExpandRuns(Parse(kGridStudy));
  ASSERT_EQ(again.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(again[i].key, runs[i].key);
}

TEST(StudyGrid, PathOnlyParametersAreDroppedForOtherProblems) {
  const Study s = Parse(R"({"problems": [{"nl": "model.nl"}, "paper"], "algorithms": ["trust-region"],
                            "grid": {"row_form": ["paper", "scaled"]}})");
  EXPECT_TRUE(s.problems[0].serial);
  std::vector<std::string> notes;
  const auto runs = ExpandRuns(s, &notes);
  ASSERT_EQ(runs.size(), 3u);  // nl: one (deduplicated), paper: two
  EXPECT_EQ(runs[0].key, "model|trust-region||given");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("row_form"), std::string::npos);
}

TEST(StudyGrid, GeneratedSizesSpreadOverTheRange) {
  const Study s = Parse(R"({"problems": [{"generate": {"segments": [20, 200], "count": 50, "seed": 1}}],
                            "algorithms": ["map"]})");
  ASSERT_EQ(s.problems.size(), 50u);
  EXPECT_EQ(s.problems.front().segments, 20);
  EXPECT_EQ(s.problems.back().segments, 200);
  for (std::size_t k = 1; k < 50; ++k) EXPECT_GE(s.problems[k].segments, s.problems[k - 1].segments);
  EXPECT_EQ(s.problems[3].seed, 4u);
}

TEST(StudyShard, ShardsPartitionTheRuns) {
  const auto runs = ExpandRuns(Parse(kGridStudy));
  for (int n : {1, 2, 3, 7, 100}) {
    std::multiset<std::string> all;
    for (int i = 0; i < n; ++i)
      for (const RunT& r : study::SelectShard(runs, study::ParseShard(std::to_string(i) + "/" + std::to_string(n)))) {
        EXPECT_EQ(r.index % n, static_cast<std::size_t>(i));
        all.insert(r.key);
      }
    EXPECT_EQ(all.size(), runs.size()) << n;  // union = all, each once
    for (const RunT& r : runs) EXPECT_EQ(all.count(r.key), 1u);
  }
  for (const char* bad : {"3/3", "-1/2", "1", "a/b", "1/0", "0/2x"})
    EXPECT_THROW((void)study::ParseShard(bad), StudyError) << bad;
}

TEST(StudyErrors, BadStudiesNameTheField) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {R"({"problems": ["paper"], "algorithms": ["map"], "gird": {}})", "s.json: gird: unknown key"},
      {R"({"problems": ["paper"], "algorithms": ["dapa"], "grid": {"lambda": [0.5, 1.5]}})",
       "s.json: grid.lambda[1]: must be in (0, 1), got 1.5"},
      {R"({"problems": ["paper"], "algorithms": ["simplex"]})", "algorithms[0]: unknown algorithm \"simplex\""},
      {R"({"problems": [], "algorithms": ["map"]})", "problems: must be a non-empty array"},
      {R"({"algorithms": ["map"]})", "problems: missing"},
      {R"({"problems": ["paper"]})", "algorithms: missing"},
      {R"({"problems": ["paper", "paper"], "algorithms": ["map"]})", "two problems are named \"paper\""},
      {R"({"problems": ["paper"], "algorithms": [{"name": "map", "grid": {"lambda": 0.5}}]})",
       "algorithms[0].grid.lambda: does not apply to map"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"lambda": 0.5}})",
       "grid.lambda: applies to none of the listed algorithms"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"step_size": 1}})",
       "grid.step_size: unknown parameter"},
      {R"({"problems": [{"generate": {"segments": [50, 20]}}], "algorithms": ["map"]})",
       "problems[0].generate.segments: max must be >= min"},
      {R"({"problems": [{"generate": {"segments": 20, "count": 0}}], "algorithms": ["map"]})",
       "problems[0].generate.count: must be >= 1"},
      {R"({"problems": [{"path": "a.json", "nl": "b.nl"}], "algorithms": ["map"]})", "problems[0]: needs exactly one"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"reset": "yes"}})",
       "grid.reset: must be true or false"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"halving": "some"}})",
       "grid.halving: must be one of violated-rows, all-variables"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"max_iterations": 2.5}})",
       "grid.max_iterations: must be an integer"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "grid": {"reset": [true, true]}})", "listed twice"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "starts": [{"random": {"spread": -1}}]})",
       "starts[0].random.spread: must be >= 0"},
      {R"({"problems": ["paper"], "algorithms": ["map"], "starts": ["scaled"]})", "starts[0]"},
      {R"([1, 2])", "a study must be a JSON object"},
  };
  for (const Case& c : cases) {
    const std::string e = ErrorOf(c.text);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "got: " << e << "\nwanted: " << c.expect;
  }
  // A file that is not JSON, and one that does not exist.
  const std::string file = testing::TempDir() + "/bad_study.json";
  FILE* f = std::fopen(file.c_str(), "w");
  std::fputs("{\"problems\": [\"paper\",]}", f);
  std::fclose(f);
  try {
    (void)study::ReadStudyFile(file);
    ADD_FAILURE() << "no error";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_study.json: not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)study::ReadStudyFile(testing::TempDir() + "/missing.json"), StudyError);
}

TEST(StudyFlags, FlagsBuildTheSameStudy) {
  const json doc = study::StudyFromFlags("f", {"paper", "generate:20-40:2:5"}, {"dapa", "map"},
                                         {"lambda=0.2,0.5", "reset=true,false", "step_bounds=8:1,4:0.5"},
                                         {"given", "random:3:2:0.25"});
  const Study s = ParseStudy(doc, "");
  EXPECT_EQ(s.problems.size(), 3u);
  EXPECT_EQ(s.starts.size(), 3u);
  EXPECT_EQ(s.starts[1].id, "random(seed=3,spread=0.25)");
  const auto runs = ExpandRuns(s);
  EXPECT_EQ(runs.size(), 3u * (4 + 4) * 3);
  EXPECT_EQ(runs[0].key, "paper|dapa|reset=true;lambda=0.2|given");
  EXPECT_THROW((void)study::StudyFromFlags("f", {"bogus:x"}, {"map"}, {}, {}), StudyError);
  EXPECT_THROW((void)study::StudyFromFlags("f", {"paper"}, {"map"}, {"lambda"}, {}), StudyError);
}

TEST(StudyStart, StartPointsAreDeterministicAndInsideTheBounds) {
  const slp::path::PathProblem problem(slp::path::ReadPathFile(study::PaperExampleFile()));
  study::StartSpec given;
  const auto x0 = study::StartPoint(problem, given);
  ASSERT_EQ(x0.size(), 11u);
  EXPECT_DOUBLE_EQ(x0[0], 8.0);
  EXPECT_DOUBLE_EQ(x0[5], 1.0);
  study::StartSpec scaled{study::StartSpec::Kind::kScaled, 0, 0, 2.0, "scaled(2)"};
  EXPECT_DOUBLE_EQ(study::StartPoint(problem, scaled)[0], 16.0);
  study::StartSpec random{study::StartSpec::Kind::kRandom, 7, 0.9, 1, "r"};
  const auto a = study::StartPoint(problem, random), b = study::StartPoint(problem, random);
  EXPECT_EQ(a, b);
  std::vector<double> lo(11), hi(11);
  problem.variable_bounds(lo, hi);
  bool moved = false;
  for (int j = 0; j < 11; ++j) {
    EXPECT_GE(a[j], lo[j]);
    moved = moved || a[j] != x0[j];
  }
  EXPECT_TRUE(moved);
  random.seed = 8;
  EXPECT_NE(study::StartPoint(problem, random), a);
}

TEST(StudyGrid, TagsSeparateTwoFamiliesOfOneAlgorithm) {
  const Study s = Parse(R"({"problems": ["paper"], "algorithms": [
      {"name": "map", "tag": "scale", "grid": {"step_bounds": [[4, 0.5], [8, 1]]}},
      {"name": "map", "tag": "tau", "grid": {"step_bounds": [[8, 1], [8, 2]]}}]})");
  const auto runs = ExpandRuns(s);
  ASSERT_EQ(runs.size(), 4u);  // [8, 1] appears in both families, under two keys
  EXPECT_EQ(runs[1].key, "paper|map#scale|step_bounds=[8,1]|given");
  EXPECT_EQ(runs[2].key, "paper|map#tau|step_bounds=[8,1]|given");
  EXPECT_EQ(runs[2].label, "tau:step_bounds=[8,1]");
  EXPECT_NE(ErrorOf(R"({"problems": ["paper"], "algorithms": [{"name": "map", "tag": "a|b"}]})").find("tag"),
            std::string::npos);
}
