// The `slp` executable end to end: -AMPL writes a .sol, JSON output
// parses, bad input gives one clear message and a non-zero exit.
#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nl_test_util.h"

#ifndef SLP_APP_PATH
#error "SLP_APP_PATH (the slp executable) is set by apps/slp/CMakeLists.txt"
#endif

namespace {

using namespace slp_nl_test;
using nlohmann::json;

struct RunResult {
  int code = -1;
  std::string out;
  std::string err;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

/// Runs `env slp args...` with stdout/stderr captured.
RunResult RunSlp(const std::vector<std::string>& args, const std::string& env = "") {
  static int counter = 0;
  const std::string dir = ScratchDir("app_runs");
  // ctest runs every test in its own process, two at a time: the pid keeps
  // their capture files apart (a shared counter alone made them collide).
  const std::string tag = std::to_string(getpid()) + "-" + std::to_string(counter);
  const std::string out = dir + "/out" + tag + ".txt";
  const std::string err = dir + "/err" + tag + ".txt";
  ++counter;
  std::string cmd = env.empty() ? "" : env + " ";
  cmd += Quote(SLP_APP_PATH);
  for (const std::string& a : args) cmd += " " + Quote(a);
  cmd += " >" + Quote(out) + " 2>" + Quote(err);
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFileText(out);
  r.err = ReadFileText(err);
  return r;
}

std::string Copy(const std::string& stem, const std::string& dir) {
  return WriteScratchFile(dir, stem + ".nl", ReadFileText(NlDir() + "/" + stem + ".nl"));
}

/// A text .sol file: message lines, blank, Options block, duals, primals,
/// "objno 0 <code>".
struct Sol {
  std::vector<std::string> message;
  std::vector<double> y, x;
  int code = -1;
};

Sol ReadSol(const std::string& path) {
  Sol sol;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && !line.empty()) sol.message.push_back(line);
  std::getline(in, line);
  EXPECT_EQ(line, "Options");
  std::getline(in, line);
  const int k = std::stoi(line);
  for (int i = 0; i < k; ++i) std::getline(in, line);
  long sizes[4];
  for (long& s : sizes) {
    std::getline(in, line);
    s = std::stol(line);
  }
  if (k >= 3) {
    // ampl_options[2] == 3 adds a vbtol line; the shared files use 0.
  }
  for (long i = 0; i < sizes[1]; ++i) {
    std::getline(in, line);
    sol.y.push_back(std::stod(line));
  }
  for (long i = 0; i < sizes[3]; ++i) {
    std::getline(in, line);
    sol.x.push_back(std::stod(line));
  }
  while (std::getline(in, line)) {
    if (line.rfind("objno ", 0) == 0) {
      std::istringstream s(line.substr(6));
      int objno = 0;
      s >> objno >> sol.code;
    }
  }
  return sol;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// ---------------------------------------------------------------------------
// -AMPL
// ---------------------------------------------------------------------------

TEST(App, AmplModeWritesASolFileWithPointMultipliersAndCode) {
  const std::string dir = ScratchDir("ampl");
  const std::string nl = Copy("hs022", "ampl");
  const std::string stub = nl.substr(0, nl.size() - 3);
  std::filesystem::remove(stub + ".sol");
  RunResult r = RunSlp({stub, "-AMPL", "outlev=0"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  ASSERT_TRUE(std::filesystem::exists(stub + ".sol"));
  Sol sol = ReadSol(stub + ".sol");
  ASSERT_FALSE(sol.message.empty());
  EXPECT_NE(sol.message[0].find("slp"), std::string::npos);
  EXPECT_NE(Joined(sol.message).find("Locally optimal"), std::string::npos) << Joined(sol.message);
  EXPECT_EQ(sol.code, 0);
  ASSERT_EQ(sol.x.size(), 2u);
  EXPECT_NEAR(sol.x[0], 1.0, 1e-6);
  EXPECT_NEAR(sol.x[1], 1.0, 1e-6);
  ASSERT_EQ(sol.y.size(), 2u);
  // HS22: min (x1-2)^2 + (x2-1)^2, x1 + x2 <= 2 (written -x1-x2 >= -2),
  // x2 >= x1^2 (written x2 - x1^2 >= 0 or similar): grad f = (-2, 0) at (1,1)
  // is sum y_i grad g_i with AMPL's sign convention; check stationarity
  // numerically through |y| > 0 and the quiet log.
  EXPECT_GT(std::abs(sol.y[0]) + std::abs(sol.y[1]), 0.1);
  EXPECT_EQ(r.out.find(" iter "), std::string::npos) << "outlev=0 prints no table";
}

TEST(App, AmplModeReadsSlpOptionsAndReportsLimits) {
  const std::string nl = Copy("rosenbr", "ampl");
  const std::string stub = nl.substr(0, nl.size() - 3);
  RunResult r = RunSlp({stub, "-AMPL"}, "slp_options='algorithm=map max_iter=3 outlev=1'");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("map on rosenbr"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" iter "), std::string::npos) << "outlev=1 prints the table";
  Sol sol = ReadSol(stub + ".sol");
  EXPECT_EQ(sol.code, 400);
  EXPECT_NE(Joined(sol.message).find("Iteration limit"), std::string::npos);
  // Command-line options override the environment.
  r = RunSlp({stub, "-AMPL", "max_iter=7", "outlev=0"}, "slp_options='max_iter=3'");
  sol = ReadSol(stub + ".sol");
  EXPECT_NE(Joined(sol.message).find("; 7 iterations"), std::string::npos) << Joined(sol.message);
}

TEST(App, AmplModeMaximisationReportsTheModelsSenseAndDuals) {
  const std::string nl = WriteScratchFile("ampl_max", "crafted.nl", kCraftedNl);
  const std::string stub = nl.substr(0, nl.size() - 3);
  RunResult r = RunSlp({stub, "-AMPL", "outlev=0"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  Sol sol = ReadSol(stub + ".sol");
  EXPECT_EQ(sol.code, 0) << Joined(sol.message);
  ASSERT_EQ(sol.x.size(), 2u);
  EXPECT_NEAR(sol.x[0], 1.25, 1e-7);
  EXPECT_NEAR(sol.x[1], 0.75, 1e-7);
  EXPECT_NE(Joined(sol.message).find("objective 2.875"), std::string::npos)
      << Joined(sol.message);
  // max f: grad f = (2.5, 2.5) = y0 (1, 1) + y1 (1, -1) -> y = (2.5, 0);
  // raising the range row's upper bound raises f, so y0 > 0 (AMPL sense).
  ASSERT_EQ(sol.y.size(), 2u);
  EXPECT_NEAR(sol.y[0], 2.5, 1e-6);
  EXPECT_NEAR(sol.y[1], 0.0, 1e-6);
}

TEST(App, AmplModeBadOptionWritesAFailureSol) {
  const std::string nl = Copy("hs065", "ampl_bad");
  const std::string stub = nl.substr(0, nl.size() - 3);
  RunResult r = RunSlp({stub, "-AMPL", "frobnicate=3"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown option 'frobnicate'"), std::string::npos) << r.out;
  Sol sol = ReadSol(stub + ".sol");
  EXPECT_GE(sol.code, 500);
  EXPECT_LT(sol.code, 600);
  EXPECT_NE(Joined(sol.message).find("unknown option"), std::string::npos);
  r = RunSlp({stub, "-AMPL", "max_iter=lots"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not a number"), std::string::npos) << r.out;
}

TEST(App, AmplModeMissingOrCorruptModelIsAClearError) {
  RunResult r = RunSlp({ScratchDir("ampl_bad") + "/nothere", "-AMPL"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
  const std::string data = ReadFileText(NlDir() + "/hs100.nl");
  const std::string nl = WriteScratchFile("ampl_bad", "cut.nl", data.substr(0, data.size() / 2));
  r = RunSlp({nl, "-AMPL"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("truncated or corrupt"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------------------
// Command line and JSON
// ---------------------------------------------------------------------------

void ExpectAllNumbersFinite(const json& j) {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>()));
  } else if (j.is_array() || j.is_object()) {
    for (const auto& v : j) ExpectAllNumbersFinite(v);
  }
}

TEST(App, JsonOutputParsesAndHoldsTheResult) {
  const std::string out = ScratchDir("cli") + "/hs065.json";
  RunResult r = RunSlp({NlDir() + "/hs065.nl", "--output", out, "--algorithm", "trust-region"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(" iter "), std::string::npos) << "iteration log";
  EXPECT_NE(r.out.find("Objective (minimize)"), std::string::npos) << "summary";
  const json j = json::parse(ReadFileText(out));
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_NEAR(j.at("objective").get<double>(), 0.9535288568, 1e-8);
  EXPECT_LE(j.at("max_violation").get<double>(), 1e-8);
  EXPECT_GT(j.at("iterations").get<int>(), 0);
  EXPECT_GE(j.at("lp_solves").get<int>(), j.at("iterations").get<int>());
  EXPECT_GE(j.at("solve_seconds").get<double>(), 0.0);
  for (const char* k : {"stationarity", "complementarity", "feasibility"}) {
    EXPECT_TRUE(j.at("kkt").contains(k)) << k;
  }
  EXPECT_EQ(j.at("x").size(), 3u);
  ExpectAllNumbersFinite(j);
}

TEST(App, JsonStatusNamesTheSolveStatusWhenNotConverged) {
  const std::string out = ScratchDir("cli") + "/rosenbr.json";
  RunResult r = RunSlp({NlDir() + "/rosenbr.nl", "--max-iterations", "2", "--quiet", "-o", out});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_TRUE(r.out.empty()) << "--quiet: " << r.out;
  const json j = json::parse(ReadFileText(out));
  EXPECT_EQ(j.at("status"), "iteration_limit");
  EXPECT_EQ(j.at("iterations"), 2);
  ExpectAllNumbersFinite(j);
}

TEST(App, MapDapaAndKeyValueOptionsRun) {
  for (const char* alg : {"map", "dapa"}) {
    const std::string out = ScratchDir("cli") + "/hs076_" + alg + ".json";
    RunResult r = RunSlp({NlDir() + "/hs076.nl", "-a", alg, "-q", "-o", out, "feas_tol=1e-9"});
    EXPECT_LE(r.code, 1) << r.err;
    const json j = json::parse(ReadFileText(out));
    EXPECT_EQ(j.at("algorithm"), alg);
  }
}

// The trust region's switches reach the solver: with the polish and the
// EQP step off, Rosenbrock takes more iterations than with them.
TEST(App, TrustRegionSwitchesChangeTheSolve) {
  const auto iterations = [](const std::vector<std::string>& options) {
    const std::string out = ScratchDir("cli") + "/rosenbr_switches.json";
    std::vector<std::string> args = {NlDir() + "/rosenbr.nl", "-q", "-o", out};
    args.insert(args.end(), options.begin(), options.end());
    RunResult r = RunSlp(args);
    EXPECT_LE(r.code, 1) << r.err;
    return json::parse(ReadFileText(out)).at("iterations").get<int>();
  };
  const int defaults = iterations({});
  const int plain = iterations({"tr_second_order=0", "tr_polish=0", "tr_box_scales=0",
                                "tr_slow_step_correction=0", "tr_restart=0"});
  EXPECT_GT(plain, defaults);
  RunResult bad = RunSlp({NlDir() + "/rosenbr.nl", "-q", "tr_box_scales=maybe"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("tr_box_scales"), std::string::npos) << bad.err;
}

// tr_crash=1: the first LP from the start point's active set (hs022 has as
// many rows as variables, so the guess is made) ends at the same optimum.
TEST(App, CrashSwitchKeepsTheOptimum) {
  const std::string out = ScratchDir("cli") + "/hs022_crash.json";
  RunResult r = RunSlp({NlDir() + "/hs022.nl", "-q", "-o", out, "tr_crash=1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json::parse(ReadFileText(out)).at("objective").get<double>(), 1.0, 1e-8);
  RunResult bad = RunSlp({NlDir() + "/hs022.nl", "-q", "tr_crash=2"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("tr_crash"), std::string::npos) << bad.err;
}

// tr_windows=1: the first LP's basis from window LPs of one column each
// (hs022's two variables: two windows, each with its neighbour as margin)
// ends at the same optimum; a negative count is refused.
TEST(App, WindowsSwitchKeepsTheOptimum) {
  const std::string out = ScratchDir("cli") + "/hs022_windows.json";
  RunResult r = RunSlp({NlDir() + "/hs022.nl", "-q", "-o", out, "tr_crash=1", "tr_windows=1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json::parse(ReadFileText(out)).at("objective").get<double>(), 1.0, 1e-8);
  RunResult bad = RunSlp({NlDir() + "/hs022.nl", "-q", "tr_windows=-1"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("first_lp_windows"), std::string::npos) << bad.err;
}

// tr_relin_windows=1 with tr_windows=1: window LPs also after a step
// (while the last LP at a new point took a pivot or more) end at the same
// optimum; a negative count is refused.
TEST(App, RelinearizedWindowsSwitchKeepsTheOptimum) {
  const std::string out = ScratchDir("cli") + "/hs022_relin_windows.json";
  RunResult r = RunSlp({NlDir() + "/hs022.nl", "-q", "-o", out, "tr_windows=1", "tr_relin_windows=1"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json::parse(ReadFileText(out)).at("objective").get<double>(), 1.0, 1e-8);
  RunResult bad = RunSlp({NlDir() + "/hs022.nl", "-q", "tr_relin_windows=-3"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("relinearized_window_pivots"), std::string::npos) << bad.err;
}

TEST(App, FiniteDifferencesFlagSolvesToo) {
  const std::string out = ScratchDir("cli") + "/hs022_fd.json";
  RunResult r = RunSlp({NlDir() + "/hs022.nl", "--finite-differences", "-q", "-o", out});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(json::parse(ReadFileText(out)).at("objective").get<double>(), 1.0, 1e-6);
}

TEST(App, BadInputGivesOneMessageAndExit2) {
  const std::string out = ScratchDir("cli") + "/error.json";
  struct Case {
    std::vector<std::string> args;
    std::string fragment;
  };
  const std::string data = ReadFileText(NlDir() + "/hs116.nl");
  const std::string truncated =
      WriteScratchFile("cli", "truncated.nl", data.substr(0, data.size() * 2 / 3));
  const std::string garbage = WriteScratchFile("cli", "garbage.nl", "\x01\x02 not a model\n");
  const std::vector<Case> cases = {
      {{ScratchDir("cli") + "/missing.nl"}, "no such file"},
      {{truncated}, "truncated or corrupt"},
      {{garbage}, "not a valid AMPL .nl file"},
      {{NlDir() + "/hs022.nl", "frobnicate=1"}, "unknown option 'frobnicate'"},
      {{NlDir() + "/hs022.nl", "--frobnicate"}, "frobnicate"},
      {{NlDir() + "/hs022.nl", "--algorithm", "simplex"}, "simplex"},
      {{}, "no model"},
      {{"--plugin", SomeSharedLibrary()}, "has no entry point slp_create_problem"},
      {{"--plugin", ScratchDir("cli") + "/none.so"}, "no such file"},
      {{"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args", "--throw-after 5"},
       "deliberate failure after 5"},
      {{"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args", "--nope"}, "unknown argument"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    std::filesystem::remove(out);
    args.push_back("--output");
    args.push_back(out);
    // Command-line syntax errors stop before --output is known.
    const bool json_out = c.fragment != "frobnicate" && c.fragment != "simplex";
    RunResult r = RunSlp(args);
    SCOPED_TRACE(Joined(args));
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    // One message: a single line on stderr (CLI11 adds a "Run with --help" hint).
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    if (json_out) {
      ASSERT_TRUE(std::filesystem::exists(out));
      const json j = json::parse(ReadFileText(out));
      EXPECT_EQ(j.at("status"), "error");
      EXPECT_NE(j.at("message").get<std::string>().find(c.fragment), std::string::npos);
    }
  }
}

TEST(App, CheckDerivativesExitsZeroOrThree) {
  RunResult r = RunSlp({NlDir() + "/hs100.nl", "--check-derivatives"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("Derivatives look correct"), std::string::npos) << r.out;
  const std::string out = ScratchDir("cli") + "/check.json";
  r = RunSlp({"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args", "--wrong-jacobian",
           "--check-derivatives", "-o", out});
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("1 Jacobian entries are wrong"), std::string::npos) << r.out;
  const json j = json::parse(ReadFileText(out));
  EXPECT_FALSE(j.at("derivative_check").at("ok").get<bool>());
  EXPECT_EQ(j.at("derivative_check").at("jacobian_errors"), 1);
  EXPECT_EQ(j.at("derivative_check").at("worst").at(0).at("row"), 1);
  EXPECT_EQ(j.at("derivative_check").at("worst").at(0).at("col"), 3);
}

// The app wraps the plug-in's problem to turn its exceptions into errors;
// the wrapper must pass on the optional calls too (it once dropped
// lower_bound_is_open and leave_local_minimum, so a plug-in's open bounds
// and hook were silently ignored through the app).
TEST(App, PluginOptionalCallsReachThePlugin) {
  const std::string record = ScratchDir("cli") + "/hs071-calls.txt";
  std::filesystem::remove(record);
  RunResult r = RunSlp({"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args", "--record " + record,
                        "-q"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  ASSERT_TRUE(std::filesystem::exists(record));
  const std::string calls = ReadFileText(record);
  for (int j = 0; j < 4; ++j)
    EXPECT_NE(calls.find("lower_bound_is_open " + std::to_string(j) + "\n"), std::string::npos)
        << calls;
  EXPECT_NE(calls.find("leave_local_minimum\n"), std::string::npos) << calls;
  // The record needs the analytic variant: a clear error otherwise.
  r = RunSlp({"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args",
              "--derivatives fd --record " + record});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("need analytic derivatives"), std::string::npos) << r.err;
}

TEST(App, PluginSolvesFromTheCommandLine) {
  const std::string out = ScratchDir("cli") + "/hs071.json";
  RunResult r = RunSlp({"--plugin", SLP_EXAMPLE_PLUGIN, "--plugin-args", "--derivatives autodiff",
                     "-q", "-o", out});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(ReadFileText(out));
  EXPECT_EQ(j.at("problem"), "hs071");
  EXPECT_NEAR(j.at("objective").get<double>(), 17.0140172891520, 1e-6);
}

TEST(App, VersionAndOptionList) {
  RunResult r = RunSlp({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("slp "), std::string::npos);
  r = RunSlp({"-="});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("max_iter"), std::string::npos);
  EXPECT_NE(r.out.find("algorithm"), std::string::npos);
}

}  // namespace
