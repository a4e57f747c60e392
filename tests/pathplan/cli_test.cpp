// cli_test.cpp — `pathplan` as a user runs it: exit codes, one-line errors,
// output files.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

namespace {

struct CliRun {
  int code;
  std::string out;
};

CliRun Exec(const std::string& args) {
  const std::string cmd = std::string(PATHPLAN_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::filesystem::path Tmp(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "pathplan_cli_test";
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::string Example() {
  return std::string(SLP_SOURCE_DIR) + "/problems/path/examples/luh-lin-1981.json";
}

void Write(const std::filesystem::path& f, const std::string& text) { std::ofstream(f) << text; }

TEST(Cli, SolveWritesJsonAndSampleChecksIt) {
  const auto out = Tmp("result.json");
  CliRun r = Exec("solve " + Example() + " --quiet --output " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(out);
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["algorithm"], "trust-region");
  EXPECT_LT(j["total_time"].get<double>(), 17.985);
  const auto csv = Tmp("samples.csv");
  CliRun s = Exec("sample " + Example() + " --schedule " + out.string() + " --dt 0.01 --csv " + csv.string());
  EXPECT_EQ(s.code, 0) << s.out;
  EXPECT_NE(s.out.find("within every limit (1e-9 relative): yes"), std::string::npos) << s.out;
  EXPECT_NE(s.out.find("orientation"), std::string::npos);
  EXPECT_TRUE(std::filesystem::file_size(csv) > 1000);
}

TEST(Cli, PaperPrintsAllFourTables) {
  CliRun r = Exec("paper --repeat 1 --file " + Example());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* s : {"Table 1", "Table 2", "Table 3", "Table 4", "trust-region"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(Cli, BadInputGivesOneLineNamingTheField) {
  struct Case {
    std::string name, text, field;
  };
  const char* base_wp = R"("waypoints": [{"position": [0,0,0]}, {"position": [1,0,0]}])";
  const std::string limits =
      R"("limits": {"linear_velocity": 40, "linear_acceleration": 20, "angular_velocity": 45, "angular_acceleration": 15})";
  const std::string ok_head = R"({"name": "x", "angle_unit": "deg", )" + limits + R"(, "blend_ratio": 4, )";
  const Case cases[] = {
      {"malformed", "{ not json", "JSON"},
      {"few", (ok_head + R"("waypoints": [{"position": [0,0,0]}], "rotations": []})"), "waypoints"},
      {"k", (std::string(R"({"name": "x", "angle_unit": "deg", )") + limits +
             R"(, "blend_ratio": 1, )" + base_wp + R"(, "rotations": [{"axis": [1,0,0], "angle": 0}]})"),
       "blend_ratio"},
      {"zero_segment", (ok_head + R"("waypoints": [{"position": [0,0,0]}, {"position": [0,0,0]}], "rotations": [{"axis": [1,0,0], "angle": 0}]})"), "segment"},
      {"zero_quaternion", (ok_head + R"("waypoints": [{"position": [0,0,0], "orientation": {"quaternion": [0,0,0,0]}}, {"position": [1,0,0], "orientation": {"quaternion": [1,0,0,0]}}]})"), "quaternion"},
  };
  for (const Case& c : cases) {
    const auto f = Tmp(c.name + ".json");
    Write(f, c.text);
    CliRun r = Exec("solve " + f.string() + " --quiet");
    EXPECT_NE(r.code, 0) << c.name;
    EXPECT_NE(r.out.find("pathplan: "), std::string::npos) << c.name << ": " << r.out;
    EXPECT_NE(r.out.find(c.field), std::string::npos) << c.name << ": [" << r.out << "]";
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.name << ": " << r.out;
  }
}

TEST(Cli, MissingFileAndBadOptions) {
  CliRun r = Exec("solve /nonexistent/path.json");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("path.json"), std::string::npos) << r.out;
  r = Exec("solve " + Example() + " --algorithm simplex");
  EXPECT_NE(r.code, 0);
  r = Exec("solve " + Example() + " --algorithm dapa --lambda 1.5");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("lambda"), std::string::npos) << r.out;
}

// A 1e5-segment path takes 60-120 s here; the default must not cut it off
// (it was 60 s). The help shows the value the option takes when omitted.
TEST(Cli, DefaultTimeLimitLeavesRoomForLongPaths) {
  CliRun r = Exec("solve --help");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto at = r.out.find("--time-limit FLOAT=");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double limit = std::stod(r.out.substr(at + std::string("--time-limit FLOAT=").size()));
  EXPECT_GE(limit, 600.0);
}

// A short segment between two long ones, started on its slow branch
// (docs/path-planning.md, "Slow branches"): by default the trust region
// leaves it after converging; --no-branch-jumps keeps the first answer.
TEST(Cli, NoBranchJumpsKeepsTheSlowBranch) {
  const auto f = Tmp("long-short-long.json");
  Write(f, R"({"angle_unit": "rad", "blend_ratio": 4,
    "limits": {"linear_velocity": 40, "linear_acceleration": 20,
               "angular_velocity": 1, "angular_acceleration": 1},
    "waypoints": [{"position": [0, 0, 0]}, {"position": [50, 0, 0]},
                  {"position": [55, 0, 0]}, {"position": [105, 0, 0]}],
    "rotations": [{"angle": 0, "axis": [0, 0, 1]}, {"angle": 0, "axis": [0, 0, 1]},
                  {"angle": 0, "axis": [0, 0, 1]}],
    "initial": {"segment_times": [3, 3, 3], "blend_half_times": [0.75, 0.75, 0.75, 0.75]}})");
  const auto jumped = Tmp("lsl-default.json"), kept = Tmp("lsl-no-jumps.json");
  CliRun a = Exec("solve " + f.string() + " --quiet --output " + jumped.string());
  ASSERT_EQ(a.code, 0) << a.out;
  CliRun b = Exec("solve " + f.string() + " --quiet --no-branch-jumps --output " + kept.string());
  ASSERT_EQ(b.code, 0) << b.out;
  std::ifstream fa(jumped), fb(kept);
  const auto ja = nlohmann::json::parse(fa), jb = nlohmann::json::parse(fb);
  EXPECT_EQ(ja["status"], "converged");
  EXPECT_EQ(jb["status"], "converged");
  EXPECT_LT(ja["total_time"].get<double>(), jb["total_time"].get<double>() - 0.5);
  EXPECT_LT(ja["segment_times"][1].get<double>(), 0.5);
  EXPECT_GT(jb["segment_times"][1].get<double>(), 0.5);
}

// Solves a generated 20-segment path with and without `flag`: the flag is
// accepted, and on a path this short (no windows below about 4000
// segments) the schedule is the default's.
void ExpectFlagKeepsShortPathSchedule(const std::string& flag, int seed, const std::string& tag) {
  const auto f = Tmp("generated-" + tag + ".json");
  ASSERT_EQ(Exec("generate --segments 20 --seed " + std::to_string(seed) + " --output " + f.string()).code, 0);
  const auto on = Tmp(tag + "-on.json"), off = Tmp(tag + "-off.json");
  CliRun a = Exec("solve " + f.string() + " --quiet --output " + on.string());
  ASSERT_EQ(a.code, 0) << a.out;
  CliRun b = Exec("solve " + f.string() + " --quiet " + flag + " --output " + off.string());
  ASSERT_EQ(b.code, 0) << b.out;
  std::ifstream fa(on), fb(off);
  const auto ja = nlohmann::json::parse(fa), jb = nlohmann::json::parse(fb);
  EXPECT_EQ(ja["status"], "converged");
  EXPECT_EQ(ja["total_time"].get<double>(), jb["total_time"].get<double>());
}

TEST(Cli, NoFirstLpWindowsFlag) { ExpectFlagKeepsShortPathSchedule("--no-first-lp-windows", 3, "windows"); }

TEST(Cli, NoRelinearizedLpWindowsFlag) {
  ExpectFlagKeepsShortPathSchedule("--no-relinearized-lp-windows", 4, "relin-windows");
}

TEST(Cli, GenerateThenSolve) {
  const auto f = Tmp("generated.json");
  CliRun g = Exec("generate --segments 20 --seed 7 --output " + f.string());
  ASSERT_EQ(g.code, 0) << g.out;
  CliRun r = Exec("solve " + f.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
