// Huge inputs: a path of many segments is generated, written, parsed and its
// problem built within memory, and `pathplan solve` with a small time limit
// ends with a clear status instead of running on or aborting (issue #8).
// CI uses 2e5 segments (2e4 under the sanitizers); the 1e6 run is by hand,
// see docs/reliability.md (SLP_HUGE_SEGMENTS overrides the size).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "nlohmann/json.hpp"

namespace {

int HugeSegments() {
  if (const char* env = std::getenv("SLP_HUGE_SEGMENTS")) return std::atoi(env);
  return SLP_SANITIZED ? 20000 : 200000;
}

// The solve: a size the CI can afford (SLP_HUGE_SOLVE_SEGMENTS overrides).
// Measured: 2e5 segments with --time-limit 2 took 415 s (open issue in
// docs/reliability.md: the LP inside an iteration gets no time limit).
int HugeSolveSegments() {
  if (const char* env = std::getenv("SLP_HUGE_SOLVE_SEGMENTS")) return std::atoi(env);
  return SLP_SANITIZED ? 2000 : 20000;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

TEST(Huge, GenerateWriteParseBuild) {
  const int m = HugeSegments();
  auto t0 = std::chrono::steady_clock::now();
  const slp::path::PathSpec spec = slp::path::GenerateRandomPath(m, 5);
  const std::string text = slp::path::ToJson(spec).dump();
  const slp::path::PathSpec back = slp::path::ParsePathText(text);
  ASSERT_EQ(back.num_segments(), m);
  slp::path::PathProblem problem(back, slp::path::RowForm::kScaled);
  EXPECT_EQ(problem.num_variables(), 2 * m + 1);
  const slp::path::Schedule start = problem.FeasibleStart();
  EXPECT_LE(problem.MaxRelativeViolation(problem.FromSchedule(start)), 0.0);
  const slp::SparsityPattern pattern = problem.jacobian_structure();
  EXPECT_GT(pattern.size(), static_cast<std::size_t>(4 * m));
  std::cout << m << " segments: generate+write+parse+build " << Seconds(t0) << " s, "
            << text.size() / 1e6 << " MB of JSON\n";
}

TEST(Huge, AppSolveWithSmallTimeLimitEndsWithClearStatus) {
  const int m = HugeSolveSegments();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("slp-huge-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "huge.json").string();
  const std::string out = (dir / "result.json").string();
  slp::path::WritePathFile(slp::path::GenerateRandomPath(m, 9), file);
  const std::string cmd = std::string(SLP_PATHPLAN_EXE) + " solve " + file +
                          " --quiet --time-limit 2 --output " + out + " > " +
                          (dir / "log.txt").string() + " 2>&1";
  auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double seconds = Seconds(t0);
  ASSERT_TRUE(WIFEXITED(rc)) << "pathplan died: " << rc;
  const int code = WEXITSTATUS(rc);
  std::ifstream log(dir / "log.txt");
  std::stringstream log_text;
  log_text << log.rdbuf();
  EXPECT_TRUE(code == 0 || code == 2) << "exit " << code << "\n" << log_text.str();
  std::ifstream f(out);
  ASSERT_TRUE(f) << log_text.str();
  const nlohmann::json j = nlohmann::json::parse(f);
  const std::string status = j.at("status").get<std::string>();
  std::cout << m << " segments, --time-limit 2: status " << status << ", feasible "
            << j.at("feasible") << ", " << seconds << " s wall\n";
  EXPECT_TRUE(j.at("feasible").get<bool>()) << status;
  EXPECT_FALSE(j.at("message").get<std::string>().empty());
  if (!SLP_SANITIZED) {
    // The time limit (2 s) is honoured to within the cost of one iteration
    // plus reading and writing the files.
    EXPECT_LT(seconds, 30.0);
  }
  std::filesystem::remove_all(dir);
}

// Out of memory (a virtual-memory limit far below what the path needs):
// one clear line and exit status 1, never an abort. Before: nlohmann's
// destructor threw a second bad_alloc while unwinding, and terminate().
// Not under the sanitizers (their shadow memory needs a huge address
// space, which the limit forbids).
TEST(Huge, OutOfMemoryEndsWithAClearMessage) {
  if (SLP_SANITIZED) GTEST_SKIP() << "ulimit -v and ASan do not mix";
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("slp-oom-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "huge.json").string();
  slp::path::WritePathFile(slp::path::GenerateRandomPath(200000, 3), file);
  for (const char* limit_kb : {"250000", "600000"}) {  // while reading, while solving
    const std::string cmd = std::string("ulimit -v ") + limit_kb + "; " + SLP_PATHPLAN_EXE +
                            " solve " + file + " --quiet --time-limit 5 > " +
                            (dir / "log.txt").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc)) << "pathplan died: " << rc << " (limit " << limit_kb << " kB)";
    std::ifstream log(dir / "log.txt");
    std::stringstream text;
    text << log.rdbuf();
    const int code = WEXITSTATUS(rc);
    // Either it fits (0/2 with a schedule) or it says it ran out of memory.
    if (code == 1) {
      EXPECT_NE(text.str().find("pathplan: out of memory"), std::string::npos) << text.str();
    } else {
      EXPECT_TRUE(code == 0 || code == 2) << "exit " << code << "\n" << text.str();
    }
    EXPECT_EQ(text.str().find("terminate called"), std::string::npos) << text.str();
    std::cout << "limit " << limit_kb << " kB: exit " << code << "\n";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
