// Tests of slp-study's runner: JSON Lines output, resume after a limit and
// after a killed process, repair of a torn last line, determinism.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include "runner.h"
#include "study.h"
#include "summary.h"

using nlohmann::json;

namespace {

std::string TempFile(const std::string& name) {
  const std::string f = testing::TempDir() + "/slp_study_" + name;
  std::filesystem::remove(f);
  return f;
}

std::vector<json> Lines(const std::string& file) {
  std::vector<json> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(json::parse(line));
  return out;
}

study::Study SmallStudy() {
  return study::ParseStudy(json::parse(R"({
    "name": "small",
    "problems": ["paper", {"generate": {"segments": [8, 16], "count": 2, "seed": 3}}],
    "algorithms": ["map", "dapa", "trust-region"],
    "grid": {"lambda": [0.3, 0.7], "time_limit": 30},
    "starts": ["given", {"scaled": 1.5}]
  })"),
                           "");
}

study::RunnerReport RunS(const study::Study& s, const std::string& out, long long limit = -1, int jobs = 2) {
  study::RunnerOptions o;
  o.output = out;
  o.jobs = jobs;
  o.limit = limit;
  o.progress = 0;
  return study::RunStudy(s, o);
}

// Records keyed by run key, without the wall times.
std::map<std::string, json> WithoutTimes(const std::string& file) {
  std::map<std::string, json> m;
  for (json j : Lines(file)) {
    j.erase("seconds");
    m[j["key"].get<std::string>()] = j;
  }
  return m;
}

}  // namespace

TEST(StudyRunner, WritesOneLinePerRunWithTheRecordFields) {
  const study::Study s = SmallStudy();
  const std::string out = TempFile("fields.jsonl");
  const auto rep = RunS(s, out);
  const std::size_t total = study::ExpandRuns(s).size();
  ASSERT_EQ(total, 3u * (1 + 2 + 1) * 2);
  EXPECT_EQ(rep.ran, total);
  EXPECT_EQ(rep.errors, 0u);
  const auto lines = Lines(out);
  ASSERT_EQ(lines.size(), total);
  for (const json& j : lines) {
    for (const char* k : {"key", "problem", "algorithm", "settings", "status", "objective", "iterations",
                          "lp_solves", "seconds", "max_violation", "kkt", "history"})
      EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_EQ(j["history"]["objective"].size(), j["history"]["violation"].size());
    EXPECT_EQ(j["history"]["objective"].size(), j["iterations"].get<std::size_t>() + 1);
  }
  // The paper's start, DAPA: 42 s at iteration 0.
  for (const json& j : lines)
    if (j["key"] == "paper|dapa|lambda=0.3;time_limit=30|given") {
      EXPECT_EQ(j["history"]["objective"][0], 42.0);
    }
}

TEST(StudyRunner, ResumesAfterALimitAndSkipsDoneKeys) {
  const study::Study s = SmallStudy();
  const std::string out = TempFile("resume.jsonl");
  const std::size_t total = study::ExpandRuns(s).size();
  auto r1 = RunS(s, out, 5);
  EXPECT_EQ(r1.ran, 5u);
  EXPECT_EQ(r1.remaining, total - 5);
  EXPECT_EQ(Lines(out).size(), 5u);
  const auto first = WithoutTimes(out);
  auto r2 = RunS(s, out);
  EXPECT_EQ(r2.skipped, 5u);
  EXPECT_EQ(r2.ran, total - 5);
  auto r3 = RunS(s, out);  // nothing left
  EXPECT_EQ(r3.ran, 0u);
  EXPECT_EQ(r3.skipped, total);
  const auto lines = Lines(out);
  EXPECT_EQ(lines.size(), total);
  std::set<std::string> keys;
  for (const json& j : lines) EXPECT_TRUE(keys.insert(j["key"]).second) << "duplicate " << j["key"];
  // The first five lines were not rewritten.
  const auto after = WithoutTimes(out);
  for (const auto& [k, j] : first) EXPECT_EQ(after.at(k), j);
}

TEST(StudyRunner, TornLastLineIsCutAndRerun) {
  const study::Study s = SmallStudy();
  const std::string out = TempFile("torn.jsonl");
  RunS(s, out, 3);
  {
    std::ofstream f(out, std::ios::app);
    f << R"x({"key": "paper|map|time_limit=30|scaled(1.5)", "status": "conv)x";  // killed mid-line
  }
  const auto keys = study::ReadDoneKeys(out, true);
  EXPECT_EQ(keys.size(), 3u);
  EXPECT_EQ(Lines(out).size(), 3u);  // the torn line is gone
  RunS(s, out);
  EXPECT_EQ(Lines(out).size(), study::ExpandRuns(s).size());
  // A complete line that is not a record is an error, not silently skipped.
  const std::string bad = TempFile("bad.jsonl");
  std::ofstream(bad) << "{\"key\": \"a\"}\nnot json\n";
  try {
    (void)study::ReadDoneKeys(bad, false);
    ADD_FAILURE() << "no error";
  } catch (const study::StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2"), std::string::npos) << e.what();
  }
}

TEST(StudyRunner, KilledStudyResumesWhereItStopped) {
  // Enough work that the child is killed part way: 16 paths of 60-120
  // segments x 3 algorithms, one thread.
  const study::Study s = study::ParseStudy(json::parse(R"({
    "name": "kill",
    "problems": [{"generate": {"segments": [60, 120], "count": 16, "seed": 11}}],
    "algorithms": ["map", "dapa", "trust-region"],
    "grid": {"time_limit": 30}
  })"),
                                           "");
  const std::string out = TempFile("kill.jsonl");
  const std::size_t total = study::ExpandRuns(s).size();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    RunS(s, out, -1, 1);
    _exit(0);
  }
  // Kill the child once it has written a few lines.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::size_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    seen = study::ReadDoneKeys(out, false).size();
    if (seen >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the child finished before it was killed";
  const std::size_t before = study::ReadDoneKeys(out, true).size();
  ASSERT_GE(before, 3u);
  EXPECT_LT(before, total);
  const auto rep = RunS(s, out);
  EXPECT_EQ(rep.skipped, before);
  EXPECT_EQ(rep.ran, total - before);
  const auto lines = Lines(out);
  EXPECT_EQ(lines.size(), total);
  std::set<std::string> keys;
  for (const json& j : lines) EXPECT_TRUE(keys.insert(j["key"]).second);
}

TEST(StudyRunner, TwoRunsGiveTheSameNumbers) {
  const study::Study s = SmallStudy();
  const std::string a = TempFile("det_a.jsonl"), b = TempFile("det_b.jsonl");
  RunS(s, a, -1, 2);
  RunS(s, b, -1, 1);
  const auto ra = WithoutTimes(a), rb = WithoutTimes(b);
  ASSERT_EQ(ra.size(), rb.size());
  for (const auto& [k, j] : ra) EXPECT_EQ(j, rb.at(k)) << k;
  // And sharded runs merge into the same records.
  const std::string s0 = TempFile("det_s0.jsonl"), s1 = TempFile("det_s1.jsonl");
  for (int i = 0; i < 2; ++i) {
    study::RunnerOptions o;
    o.output = i ? s1 : s0;
    o.jobs = 1;
    o.progress = 0;
    o.shard = {i, 2};
    study::RunStudy(s, o);
  }
  const auto merged = study::LoadRecords({s0, s1});
  ASSERT_EQ(merged.size(), ra.size());
  for (const study::Record& r : merged) {
    json j = r.raw;
    j.erase("seconds");
    EXPECT_EQ(j, ra.at(r.key));
  }
}

TEST(StudyRunner, ABadProblemGivesAnErrorRecord) {
  const study::Study s = study::ParseStudy(
      json::parse(R"({"problems": [{"path": "/nonexistent/path.json"}], "algorithms": ["map"]})"), "");
  const std::string out = TempFile("error.jsonl");
  const auto rep = RunS(s, out);
  EXPECT_EQ(rep.errors, 1u);
  const auto lines = Lines(out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["status"], "error");
  EXPECT_FALSE(lines[0]["message"].get<std::string>().empty());
  // Errors count as done unless retried.
  EXPECT_EQ(RunS(s, out).ran, 0u);
  study::RunnerOptions o;
  o.output = out;
  o.progress = 0;
  o.retry_errors = true;
  EXPECT_EQ(study::RunStudy(s, o).ran, 1u);
}
