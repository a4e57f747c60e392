// slp/plugin.h: loading the example HS071 plug-in, its three derivative
// variants, and clear errors for missing files and entry points.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "nl_test_util.h"
#include "slp/derivatives.h"
#include "slp/plugin.h"
#include "slp/solver.h"

#ifndef SLP_EXAMPLE_PLUGIN
#error "SLP_EXAMPLE_PLUGIN (path of libhs071.so) is set by apps/slp/CMakeLists.txt"
#endif

namespace {

constexpr double kHs071Optimum = 17.0140172891520;

std::string ErrorOf(const std::string& path, const std::vector<std::string>& args = {}) {
  try {
    slp::LoadedPlugin p = slp::LoadPlugin(path, args);
    return "(loaded)";
  } catch (const slp::PluginError& e) {
    return e.what();
  }
}

TEST(Plugin, ExampleLoadsAndEveryVariantSolvesHs071) {
  for (const char* variant : {"analytic", "autodiff", "fd"}) {
    SCOPED_TRACE(variant);
    slp::LoadedPlugin plugin = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN, {"--derivatives", variant});
    ASSERT_TRUE(plugin.loaded());
    const slp::Problem& p = plugin.problem();
    EXPECT_EQ(p.name(), "hs071");
    EXPECT_EQ(p.num_variables(), 4);
    EXPECT_EQ(p.num_constraints(), 2);
    slp::SolveResult r = slp::Solve(p, slp::SolverOptions{});
    EXPECT_TRUE(r.success()) << r.BriefReport();
    EXPECT_NEAR(r.objective, kHs071Optimum, 1e-6 * kHs071Optimum);
  }
}

TEST(Plugin, VariantsAgreeOnDerivatives) {
  slp::LoadedPlugin a = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN, {});
  slp::LoadedPlugin b = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN, {"--derivatives=autodiff"});
  slp::LoadedPlugin c = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN, {"--derivatives", "fd"});
  const std::vector<double> x = {1.5, 4.0, 3.5, 1.25};
  std::vector<std::vector<double>> grads, jacs;
  for (const slp::LoadedPlugin* p : {&a, &b, &c}) {
    const slp::SparsityPattern s = p->problem().jacobian_structure();
    std::vector<double> g(4), j(s.size());
    ASSERT_EQ(p->problem().objective_gradient(x, g), slp::EvalStatus::kOk);
    ASSERT_EQ(p->problem().jacobian_values(x, j), slp::EvalStatus::kOk);
    // Dense row-major order for comparison.
    std::vector<double> dense(8, 0.0);
    for (std::size_t k = 0; k < s.size(); ++k) dense[s.rows[k] * 4 + s.cols[k]] = j[k];
    grads.push_back(g);
    jacs.push_back(dense);
    EXPECT_TRUE(slp::CheckDerivatives(p->problem(), x).ok());
  }
  for (int v = 1; v < 3; ++v) {
    const double tol = v == 2 ? 1e-7 : 1e-13;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(grads[v][k], grads[0][k], tol * 50) << v << "," << k;
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(jacs[v][k], jacs[0][k], tol * 50) << v << "," << k;
  }
}

TEST(Plugin, WrongJacobianVariantIsCaughtByTheChecker) {
  slp::LoadedPlugin p = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN, {"--wrong-jacobian"});
  std::vector<double> x(4);
  ASSERT_TRUE(p.problem().start_point(x));
  const slp::DerivativeCheckReport r = slp::CheckDerivatives(p.problem(), x);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.jacobian_errors, 1);
  ASSERT_FALSE(r.worst.empty());
  EXPECT_EQ(r.worst[0].row, 1);
  EXPECT_EQ(r.worst[0].col, 3);
}

TEST(Plugin, MissingEntryPointIsAClearError) {
  const std::string lib = slp_nl_test::SomeSharedLibrary();
  ASSERT_FALSE(lib.empty());
  const std::string e = ErrorOf(lib);
  EXPECT_NE(e.find("has no entry point slp_create_problem"), std::string::npos) << e;
  EXPECT_NE(e.find(lib), std::string::npos) << e;
}

TEST(Plugin, MissingFileNotALibraryAndBadArgumentsAreClearErrors) {
  std::string e = ErrorOf(slp_nl_test::ScratchDir("plugin") + "/nothere.so");
  EXPECT_NE(e.find("no such file"), std::string::npos) << e;
  e = ErrorOf(slp_nl_test::WriteScratchFile("plugin", "fake.so", "not a library\n"));
  EXPECT_NE(e.find("cannot load"), std::string::npos) << e;
  e = ErrorOf(slp_nl_test::ScratchDir("plugin"));
  EXPECT_NE(e.find("not a regular file"), std::string::npos) << e;
  e = ErrorOf(SLP_EXAMPLE_PLUGIN, {"--frobnicate"});
  EXPECT_NE(e.find("returned no problem"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown argument '--frobnicate'"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(""), "plug-in path is empty");
}

TEST(Plugin, LoadedPluginMovesAndOutlivesItsSource) {
  slp::LoadedPlugin outer;
  EXPECT_FALSE(outer.loaded());
  {
    slp::LoadedPlugin inner = slp::LoadPlugin(SLP_EXAMPLE_PLUGIN);
    outer = std::move(inner);
    EXPECT_FALSE(inner.loaded());  // NOLINT(bugprone-use-after-move)
  }
  ASSERT_TRUE(outer.loaded());
  double f = 0;
  ASSERT_EQ(outer.problem().objective(std::vector<double>{1, 5, 5, 1}, f), slp::EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(f, 16.0);
  slp::LoadedPlugin moved(std::move(outer));
  EXPECT_TRUE(moved.loaded());
  EXPECT_EQ(moved.path(), SLP_EXAMPLE_PLUGIN);
}

TEST(Plugin, SplitPluginArgsHonoursQuotes) {
  using V = std::vector<std::string>;
  EXPECT_EQ(slp::SplitPluginArgs("  --a 1   --b\t2 "), (V{"--a", "1", "--b", "2"}));
  EXPECT_EQ(slp::SplitPluginArgs("--name 'two words' \"x \\\"y\\\"\" a\\ b"),
            (V{"--name", "two words", "x \"y\"", "a b"}));
  EXPECT_EQ(slp::SplitPluginArgs("''"), (V{""}));
  EXPECT_TRUE(slp::SplitPluginArgs("").empty());
  EXPECT_THROW((void)slp::SplitPluginArgs("'open"), std::invalid_argument);
}

}  // namespace
