// NlProblem: every shared .nl file reads with the right sizes and start
// objective, derivatives agree with finite differences, hand-written models
// exercise maximisation / ranges / equalities / bounds / evaluation errors,
// and bad files raise NlError instead of ending the process.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "nl_test_util.h"
#include "slp/nl/nl_problem.h"

namespace {

using slp::EvalStatus;
using slp::nl::NlError;
using slp::nl::NlProblem;
using namespace slp_nl_test;

std::string WriteFile(const std::string& dir, const std::string& name,
                      const std::string& text) {
  std::string path = ScratchDir(dir) + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// minimize log(x0) with x0 free; x0 = 2.
const char* kLogNl =
    "g3 1 1 0\t# problem logtest\n"
    " 1 0 1 0 0\n"
    " 0 1\n"
    " 0 0\n"
    " 0 1 0\n"
    " 0 0 0 1\n"
    " 0 0 0 0 0\n"
    " 0 1\n"
    " 0 0\n"
    " 0 0 0 0 0\n"
    "O0 0\no43\nv0\n"
    "x1\n0 2\n"
    "b\n3\n"
    "G0 1\n0 0\n";

TEST(NlProblem, EveryFileReadsWithReferenceSizesAndStartObjective) {
  const auto reference = ReadReference();
  const auto files = NlFiles();
  ASSERT_GE(files.size(), 37u) << "shared .nl files not found in " << NlDir();
  ASSERT_EQ(reference.size(), files.size());
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const std::string stem = std::filesystem::path(file).stem().string();
    ASSERT_TRUE(reference.count(stem));
    const auto& row = reference.at(stem);
    NlProblem problem(file);
    EXPECT_EQ(problem.name(), stem);
    EXPECT_EQ(problem.num_variables(), std::stoi(row.at("n")));
    EXPECT_EQ(problem.num_constraints(), std::stoi(row.at("m")));
    EXPECT_EQ(problem.num_nonlinear_constraints(), std::stoi(row.at("nlc")));
    EXPECT_EQ(problem.objective_is_linear(), std::stoi(row.at("nlo")) == 0);
    EXPECT_FALSE(problem.maximize());
    EXPECT_EQ(problem.num_equality_constraints(), std::stoi(row.at("n_eq")));
    EXPECT_EQ(problem.num_ranged_constraints(), std::stoi(row.at("n_range")));
    for (int i = 0; i < problem.num_constraints(); ++i) {
      EXPECT_EQ(problem.constraint_is_linear(i),
                i >= problem.num_nonlinear_constraints());
    }
    const int n = problem.num_variables();
    std::vector<double> x(n), lo(n), hi(n);
    ASSERT_TRUE(problem.start_point(x));
    problem.variable_bounds(lo, hi);
    int bounded = 0;
    for (int j = 0; j < n; ++j) {
      EXPECT_LE(lo[j], hi[j]);
      bounded += std::isfinite(lo[j]) || std::isfinite(hi[j]);
    }
    EXPECT_EQ(bounded, std::stoi(row.at("n_var_bounded")));
    double f = 0.0;
    ASSERT_EQ(problem.objective(x, f), EvalStatus::kOk);
    const double f_x0 = std::stod(row.at("f_x0"));
    EXPECT_LE(std::abs(problem.ModelObjective(f) - f_x0),
              1e-9 * std::max(1.0, std::abs(f_x0)))
        << "f(x0) = " << f << " reference " << f_x0;
    // The structure is valid: in range, no duplicates.
    const slp::SparsityPattern s = problem.jacobian_structure();
    std::set<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < s.size(); ++k) {
      EXPECT_GE(s.rows[k], 0);
      EXPECT_LT(s.rows[k], problem.num_constraints());
      EXPECT_GE(s.cols[k], 0);
      EXPECT_LT(s.cols[k], n);
      EXPECT_TRUE(seen.insert({s.rows[k], s.cols[k]}).second);
    }
  }
}

// Central differences in the test itself (independent of slp's helpers).
TEST(NlProblem, DerivativesMatchCentralDifferences) {
  for (const std::string& file : NlFiles()) {
    SCOPED_TRACE(file);
    NlProblem p(file);
    const int n = p.num_variables();
    const int m = p.num_constraints();
    std::vector<double> x(n);
    ASSERT_TRUE(p.start_point(x));
    // Move off the start point a little (x0 is often a symmetric point).
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    std::vector<double> lo(n), hi(n);
    p.variable_bounds(lo, hi);
    for (int j = 0; j < n; ++j) {
      x[j] = std::clamp(x[j] + u(rng) * (1.0 + std::abs(x[j])), lo[j], hi[j]);
    }
    std::vector<double> grad(n);
    ASSERT_EQ(p.objective_gradient(x, grad), EvalStatus::kOk);
    const slp::SparsityPattern s = p.jacobian_structure();
    std::vector<double> jac(s.size());
    ASSERT_EQ(p.jacobian_values(x, jac), EvalStatus::kOk);
    std::vector<std::vector<double>> dense(m, std::vector<double>(n, 0.0));
    for (std::size_t k = 0; k < s.size(); ++k) dense[s.rows[k]][s.cols[k]] = jac[k];

    std::vector<double> xp = x, gp(m), gm(m);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
      double fp = 0, fm = 0;
      xp[j] = x[j] + h;
      ASSERT_EQ(p.objective(xp, fp), EvalStatus::kOk);
      ASSERT_EQ(p.constraints(xp, gp), EvalStatus::kOk);
      xp[j] = x[j] - h;
      ASSERT_EQ(p.objective(xp, fm), EvalStatus::kOk);
      ASSERT_EQ(p.constraints(xp, gm), EvalStatus::kOk);
      xp[j] = x[j];
      const double fd = (fp - fm) / (2 * h);
      const double scale = std::max({1.0, std::abs(fp), std::abs(fm)});
      EXPECT_LE(std::abs(fd - grad[j]), 1e-6 * std::max(scale, std::abs(grad[j])))
          << "df/dx" << j << " analytic " << grad[j] << " fd " << fd;
      for (int i = 0; i < m; ++i) {
        const double fdi = (gp[i] - gm[i]) / (2 * h);
        const double si = std::max({1.0, std::abs(gp[i]), std::abs(gm[i])});
        EXPECT_LE(std::abs(fdi - dense[i][j]), 1e-6 * std::max(si, std::abs(fdi)))
            << "dg" << i << "/dx" << j;
      }
    }
  }
}

TEST(NlProblem, CraftedModelMaximisationRangesEqualitiesBounds) {
  const std::string path = WriteFile("crafted", "crafted.nl", kCraftedNl);
  NlProblem p(path);
  EXPECT_EQ(p.num_variables(), 2);
  EXPECT_EQ(p.num_constraints(), 2);
  EXPECT_TRUE(p.maximize());
  EXPECT_FALSE(p.objective_is_linear());
  EXPECT_TRUE(p.constraint_is_linear(0));
  EXPECT_TRUE(p.constraint_is_linear(1));
  EXPECT_EQ(p.num_equality_constraints(), 1);
  EXPECT_EQ(p.num_ranged_constraints(), 1);
  std::vector<double> lo(2), hi(2);
  p.variable_bounds(lo, hi);
  EXPECT_EQ(lo[0], -1.0);
  EXPECT_EQ(hi[0], 3.0);
  EXPECT_EQ(lo[1], 0.0);
  EXPECT_EQ(hi[1], slp::kInfinity);
  p.constraint_bounds(lo, hi);
  EXPECT_EQ(lo[0], 1.0);
  EXPECT_EQ(hi[0], 2.0);
  EXPECT_EQ(lo[1], 0.5);
  EXPECT_EQ(hi[1], 0.5);
  std::vector<double> x(2);
  ASSERT_TRUE(p.start_point(x));
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], 0.5);
  double f = 0;
  ASSERT_EQ(p.objective(x, f), EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(f, -1.75);  // internal: minimise -f
  EXPECT_DOUBLE_EQ(p.ModelObjective(f), 1.75);
  std::vector<double> g(2);
  ASSERT_EQ(p.objective_gradient(x, g), EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(g[0], -2.0);
  EXPECT_DOUBLE_EQ(g[1], -2.0);
  std::vector<double> c(2);
  ASSERT_EQ(p.constraints(x, c), EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(c[0], 1.5);
  EXPECT_DOUBLE_EQ(c[1], 0.5);
  const slp::SparsityPattern s = p.jacobian_structure();
  ASSERT_EQ(s.size(), 4u);
  std::vector<double> j(4);
  ASSERT_EQ(p.jacobian_values(x, j), EvalStatus::kOk);
  std::map<std::pair<int, int>, double> entries;
  for (std::size_t k = 0; k < 4; ++k) entries[{s.rows[k], s.cols[k]}] = j[k];
  EXPECT_EQ(entries.at({0, 0}), 1.0);
  EXPECT_EQ(entries.at({0, 1}), 1.0);
  EXPECT_EQ(entries.at({1, 0}), 1.0);
  EXPECT_EQ(entries.at({1, 1}), -1.0);
}

TEST(NlProblem, EvaluationErrorReturnsFailed) {
  const std::string path = WriteFile("crafted", "logtest.nl", kLogNl);
  NlProblem p(path);
  std::vector<double> x = {2.0};
  double f = 0;
  ASSERT_EQ(p.objective(x, f), EvalStatus::kOk);
  EXPECT_NEAR(f, std::log(2.0), 1e-15);
  x[0] = -1.0;
  EXPECT_EQ(p.objective(x, f), EvalStatus::kFailed);
  std::vector<double> g(1);
  EXPECT_EQ(p.objective_gradient(x, g), EvalStatus::kFailed);
  // And it recovers at a good point afterwards.
  x[0] = 1.0;
  ASSERT_EQ(p.objective(x, f), EvalStatus::kOk);
  EXPECT_NEAR(f, 0.0, 1e-15);
  ASSERT_EQ(p.objective_gradient(x, g), EvalStatus::kOk);
  EXPECT_NEAR(g[0], 1.0, 1e-15);
}

// ASL's reader sets the x87 precision to 53 bits for the whole process;
// the reader restores the caller's floating-point environment, so long
// double arithmetic (the LP's row bounds are summed in it) keeps its
// precision after a model is read, and evaluations still work.
TEST(NlProblem, ReadingAModelKeepsLongDoublePrecision) {
  if constexpr (std::numeric_limits<long double>::digits <= 53) {
    GTEST_SKIP() << "long double is no wider than double here";
  } else {
    const auto one_plus_tiny = [] {
      volatile long double one = 1.0L;
      volatile long double tiny = std::numeric_limits<long double>::epsilon();
      return one + tiny;
    };
    ASSERT_NE(one_plus_tiny(), 1.0L);
    NlProblem p(NlDir() + "/hs100.nl");
    EXPECT_NE(one_plus_tiny(), 1.0L);
    std::vector<double> x(p.num_variables());
    ASSERT_TRUE(p.start_point(x));
    double f = 0.0;
    EXPECT_EQ(p.objective(x, f), EvalStatus::kOk);
    EXPECT_NE(one_plus_tiny(), 1.0L);
  }
}

TEST(NlProblem, SeveralModelsAliveAtOnce) {
  const std::string dir = NlDir();
  NlProblem a(dir + "/hs100.nl");
  NlProblem b(dir + "/rosenbr.nl");
  NlProblem c(dir + "/hs022.nl");
  std::vector<double> xa(a.num_variables()), xb(b.num_variables()),
      xc(c.num_variables());
  ASSERT_TRUE(a.start_point(xa));
  ASSERT_TRUE(b.start_point(xb));
  ASSERT_TRUE(c.start_point(xc));
  double fa = 0, fb = 0, fc = 0;
  for (int round = 0; round < 3; ++round) {
    ASSERT_EQ(a.objective(xa, fa), EvalStatus::kOk);
    ASSERT_EQ(b.objective(xb, fb), EvalStatus::kOk);
    ASSERT_EQ(c.objective(xc, fc), EvalStatus::kOk);
    EXPECT_DOUBLE_EQ(fa, 714.0);
    EXPECT_DOUBLE_EQ(fb, 24.2);
    EXPECT_DOUBLE_EQ(fc, 1.0);
    std::vector<double> ga(a.num_constraints()), gc(c.num_constraints());
    ASSERT_EQ(a.constraints(xa, ga), EvalStatus::kOk);
    ASSERT_EQ(c.constraints(xc, gc), EvalStatus::kOk);
    std::vector<double> grad_b(2);
    ASSERT_EQ(b.objective_gradient(xb, grad_b), EvalStatus::kOk);
    EXPECT_NEAR(grad_b[0], -215.6, 1e-9);
    EXPECT_NEAR(grad_b[1], -88.0, 1e-9);
  }
  // Destroying one leaves the others usable.
  {
    NlProblem d(dir + "/hs116.nl");
    (void)d;
  }
  ASSERT_EQ(b.objective(xb, fb), EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(fb, 24.2);
}

TEST(NlProblem, StubWithoutExtensionIsAccepted) {
  NlProblem p(NlDir() + "/hs022");
  EXPECT_EQ(p.num_variables(), 2);
  EXPECT_EQ(p.stub(), NlDir() + "/hs022");
  EXPECT_EQ(p.DefaultSolutionPath(), NlDir() + "/hs022.sol");
}

void ExpectNlError(const std::string& path, const std::string& fragment) {
  try {
    NlProblem p(path);
    ADD_FAILURE() << path << ": no exception";
  } catch (const NlError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
        << "message: " << e.what();
  }
}

TEST(NlProblem, MissingFileIsAnException) {
  ExpectNlError(ScratchDir("bad") + "/does_not_exist.nl", "no such file");
  ExpectNlError(ScratchDir("bad"), "not a regular file");
  const std::string txt = WriteFile("bad", "model.txt", ReadAll(NlDir() + "/hs022.nl"));
  ExpectNlError(txt, "must end in");
}

TEST(NlProblem, GarbageAndEmptyFilesAreExceptions) {
  ExpectNlError(WriteFile("bad", "empty.nl", ""), "empty file");
  ExpectNlError(WriteFile("bad", "text.nl", "hello world\nthis is not a model\n"),
                "not a valid AMPL .nl file");
  std::string binary(4096, '\0');
  std::mt19937 rng(3);
  for (char& ch : binary) ch = static_cast<char>(rng() & 0xff);
  binary[0] = 'g';
  ExpectNlError(WriteFile("bad", "random.nl", binary), "AMPL .nl file");
  // A header that claims far more data than the file holds.
  std::string huge = ReadAll(NlDir() + "/hs022.nl");
  huge.replace(huge.find(" 2 2 1 0 0"), 10, " 200000000 2 1 0 0");
  ExpectNlError(WriteFile("bad", "huge.nl", huge), "");
  // Header only.
  std::string header_only = ReadAll(NlDir() + "/hs022.nl");
  std::size_t pos = 0;
  for (int line = 0; line < 10; ++line) pos = header_only.find('\n', pos) + 1;
  ExpectNlError(WriteFile("bad", "header_only.nl", header_only.substr(0, pos)),
                "truncated or corrupt");
  // Garbage in the body.
  std::string body = ReadAll(NlDir() + "/hs022.nl");
  body.replace(pos, 3, "Q?!");
  ExpectNlError(WriteFile("bad", "bad_body.nl", body), "corrupt");
}

// Issue 6 of docs/reliability.md: ASL's read_line ends a line at a run of
// '\r' (with or without '\n' after it) and keeps 79 characters of it, so a
// header that looked fine line by line to getline made jac0dim exit().
// Both fuzzed files (fuzz/crashers/nl) have a bare '\r' inside line 5 / 7.
TEST(NlProblem, HeaderLinesAreSplitAsAslSplitsThem) {
  const std::string crashers = std::string(SLP_SOURCE_DIR) + "/fuzz/crashers/nl/";
  ExpectNlError(crashers + "asl-jac0dim-exit.nl", "header line 8");
  ExpectNlError(crashers + "asl-jac0dim-exit-2.nl", "header line 6");
  // A bad number in the body: fg_read's ascanf_ASL called mainexit_ASL.
  ExpectNlError(crashers + "asl-fgread-exit.nl", "error reading line 26");

  const std::string log = kLogNl;
  auto with_line_ends = [&](const std::string& end) {
    std::string out;
    for (char ch : log) {
      if (ch == '\n') out += end; else out += ch;
    }
    return out;
  };
  // CRLF, CR CR LF and bare CR all end a line for ASL: the model reads.
  for (const char* end : {"\r\n", "\r\r\n", "\r"}) {
    NlProblem p(WriteFile("lines", "crlf.nl", with_line_ends(end)));
    EXPECT_EQ(p.num_variables(), 1);
  }
  // A bare CR before the comment of line 2 makes the comment line 3.
  std::string split = log;
  split.replace(split.find("\n 0 1\n"), 1, "\r# comment\n");
  ExpectNlError(WriteFile("lines", "split.nl", split), "header line 3");
  // Numbers past column 79 are cut off by ASL.
  std::string wide = log;
  wide.replace(wide.find(" 1 0 1 0 0\n"), 0, std::string(75, ' '));
  ExpectNlError(WriteFile("lines", "wide.nl", wide), "header line 2");
  // ...but a long comment after them is fine.
  std::string comment = log;
  comment.replace(comment.find(" 1 0 1 0 0\n") + 10, 0, "\t#" + std::string(200, 'c'));
  EXPECT_EQ(NlProblem(WriteFile("lines", "comment.nl", comment)).num_variables(), 1);
  // A header that ends in a bare CR at the end of the file.
  std::string cut = log.substr(0, log.find("O0 0"));
  cut.back() = '\r';
  ExpectNlError(WriteFile("lines", "cut.nl", cut), "");
}

// Random edits of the header with the characters that ASL's line reader
// and scanf treat specially: NlError or a model, never exit().
// fg_read accepts "v<k>" up to k == n_var + ncom, one past the last
// variable, and never checks the variable numbers of V linear terms or of J
// and G entries; obj1val_ASL then crashed. The body is checked first (text
// files) and such a reference is NlError naming the line and the segment.
TEST(NlProblem, OutOfRangeVariableReferencesAreExceptions) {
  const std::string crashers = std::string(SLP_SOURCE_DIR) + "/fuzz/crashers/nl/";
  // Fuzzed: 2 variables, the objective references v2.
  ExpectNlError(crashers + "asl-obj1val-var-out-of-range.nl",
                "line 15, O0 segment: reference v2 to a variable that does not exist");

  const std::string log = kLogNl;  // 1 variable; line 12 is "v0"
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string out = log;
    const std::size_t at = out.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    out.replace(at, from.size(), to);
    return out;
  };
  ExpectNlError(WriteFile("varref", "obj_v1.nl", replaced("o43\nv0\n", "o43\nv1\n")),
                "line 13, O0 segment: reference v1");
  ExpectNlError(WriteFile("varref", "obj_v7.nl", replaced("o43\nv0\n", "o43\nv7\n")),
                "O0 segment: reference v7");
  // ASL truncates the number to int: v4294967297 is v1.
  ExpectNlError(
      WriteFile("varref", "obj_wrap.nl", replaced("o43\nv0\n", "o43\nv4294967297\n")),
      "O0 segment: reference v1");
  ExpectNlError(WriteFile("varref", "grad.nl", replaced("G0 1\n0 0\n", "G0 1\n1 0\n")),
                "line 19, G0 segment: entry for variable 1");

  // A defined variable: 1 variable, 1 common expression (o1), so v1 is the
  // defined variable and v2 does not exist.
  const std::string defined =
      "g3 1 1 0\t# problem deftest\n"
      " 1 1 1 0 0\n"
      " 1 1\n"
      " 0 0\n"
      " 1 1 1\n"
      " 0 0 0 1\n"
      " 0 0 0 0 0\n"
      " 1 1\n"
      " 0 0\n"
      " 0 0 0 0 1\n"
      "V1 0 1\no43\nv0\n"
      "C0\no2\nv1\nv0\n"
      "O0 0\nv1\n"
      "x1\n0 2\n"
      "r\n1 10\n"
      "b\n2 0.5\n"
      "k0\n"
      "J0 1\n0 0\n"
      "G0 1\n0 0\n";
  {
    NlProblem p(WriteFile("varref", "defined.nl", defined));
    std::vector<double> x = {2.0}, g(1);
    double f = 0.0;
    ASSERT_EQ(p.objective(x, f), EvalStatus::kOk);
    EXPECT_NEAR(f, std::log(2.0), 1e-15);
    ASSERT_EQ(p.constraints(x, g), EvalStatus::kOk);
    EXPECT_NEAR(g[0], 2.0 * std::log(2.0), 1e-15);
  }
  auto defined_with = [&](const std::string& from, const std::string& to) {
    std::string out = defined;
    const std::size_t at = out.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    out.replace(at, from.size(), to);
    return out;
  };
  ExpectNlError(WriteFile("varref", "def_obj.nl", defined_with("O0 0\nv1\n", "O0 0\nv2\n")),
                "line 19, O0 segment: reference v2 to a variable that does not exist; "
                "the model has 1 variables (0..0) and 1 defined variables");
  ExpectNlError(WriteFile("varref", "def_con.nl", defined_with("o2\nv1\nv0\n", "o2\nv1\nv2\n")),
                "line 17, C0 segment: reference v2");
  ExpectNlError(WriteFile("varref", "def_self.nl", defined_with("V1 0 1\no43\nv0\n", "V1 0 1\no43\nv2\n")),
                "line 13, V1 segment: reference v2");
  ExpectNlError(WriteFile("varref", "def_index.nl", defined_with("V1 0 1\n", "V2 0 1\n")),
                "line 11, V2 segment: defines variable 2");
  ExpectNlError(
      WriteFile("varref", "def_linear.nl", defined_with("V1 0 1\n", "V1 1 1\n1 2.5\n")),
      "line 12, V1 segment: linear term in variable 1");
  ExpectNlError(WriteFile("varref", "jac.nl", defined_with("J0 1\n0 0\n", "J0 1\n1 0\n")),
                "J0 segment: entry for variable 1");
  // A parse error before the bad reference keeps ASL's own message.
  ExpectNlError(WriteFile("varref", "asl_first.nl",
                          defined_with("V1 0 1\no43\nv0\n", "V1 0 1\no43\nq0\n") + "O0 0\nv9\n"),
                "corrupt");
}

TEST(NlProblem, AslInternalPowerOpcodesAreRefused) {
  // Fuzzed: "o76" (x ^ constant). ASL reads it with one operand and its
  // evaluator then took the constant from the missing second one (SEGV at
  // address 8 in obj1val).
  ExpectNlError(std::string(SLP_SOURCE_DIR) + "/fuzz/crashers/nl/asl-obj1val-1pow-nonconstant-segv.nl",
                "line 36, O0 segment: opcode 76 (a power with a constant exponent) is ASL-internal");
  auto with_objective = [](const std::string& body) {
    std::string out = kLogNl;
    const std::string from = "O0 0\no43\nv0\n";
    out.replace(out.find(from), from.size(), "O0 0\n" + body);
    return out;
  };
  ExpectNlError(WriteFile("pow", "c_base.nl", with_objective("o78\nv0\n")),
                "line 12, O0 segment: opcode 78 (a power with a constant base)");
  ExpectNlError(WriteFile("pow", "nested.nl", with_objective("o0\nv0\no76\nv0\n")),
                "line 14, O0 segment: opcode 76");
  // What AMPL does write still reads and evaluates: x^3 (o5), x^2 (o77,
  // ASL's unary square) at x = 2.
  for (const auto& [body, value] : {std::pair<std::string, double>{"o5\nv0\nn3\n", 8.0},
                                    std::pair<std::string, double>{"o77\nv0\n", 4.0}}) {
    NlProblem p(WriteFile("pow", "ok.nl", with_objective(body)));
    std::vector<double> x = {2.0};
    double f = 0.0;
    ASSERT_EQ(p.objective(x, f), EvalStatus::kOk) << body;
    EXPECT_NEAR(f, value, 1e-14) << body;
  }
}

TEST(NlProblem, RandomHeaderCorruptionNeverExits) {
  std::mt19937 rng(17);
  const std::string alphabet = std::string("0123456789-+ \t\r\n\v\f\x01#.eD") + '\0';
  int errors = 0;
  for (const char* stem : {"hs022", "rosenbr", "hs116"}) {
    const std::string data = ReadAll(NlDir() + "/" + stem + ".nl");
    std::size_t header_end = 0;
    for (int line = 0; line < 10; ++line) header_end = data.find('\n', header_end) + 1;
    for (int trial = 0; trial < 300; ++trial) {
      std::string copy = data;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = rng() % header_end;
        const char ch = alphabet[rng() % alphabet.size()];
        switch (rng() % 3) {
          case 0: copy[at] = ch; break;
          case 1: copy.insert(copy.begin() + static_cast<long>(at), ch); break;
          default: copy.erase(at, 1); break;
        }
      }
      const std::string path = WriteFile("header", std::string(stem) + ".nl", copy);
      try {
        NlProblem p(path);
        std::vector<double> x(p.num_variables());
        (void)p.start_point(x);
      } catch (const NlError&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 200);
}

// Every truncation of several files either raises NlError or (when cut at
// a segment boundary after the required data, e.g. before an optional
// segment) loads a usable model; the process never exits.
int OpenDescriptors() {
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) {
    (void)e;
    ++count;
  }
  return count;
}

TEST(NlProblem, TruncatedCopiesAreExceptionsNotExits) {
  const int fds_before = OpenDescriptors();
  int errors = 0;
  int loaded = 0;
  for (const char* stem : {"hs022", "hs116", "rosenbr", "hs108", "gulf"}) {
    const std::string data = ReadAll(NlDir() + "/" + stem + ".nl");
    const std::size_t step = std::max<std::size_t>(1, data.size() / 60);
    for (std::size_t cut = 0; cut < data.size(); cut += step) {
      const std::string path =
          WriteFile("truncated", std::string(stem) + ".nl", data.substr(0, cut));
      try {
        NlProblem p(path);
        ++loaded;
        std::vector<double> x(p.num_variables());
        ASSERT_TRUE(p.start_point(x));
        double f = 0;
        (void)p.objective(x, f);
      } catch (const NlError& e) {
        ++errors;
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
      }
    }
  }
  EXPECT_GT(errors, 250);
  EXPECT_LT(loaded, 20) << "too many truncated files accepted";
  EXPECT_LE(OpenDescriptors(), fds_before + 2) << "failed reads leak file descriptors";
}

TEST(NlProblem, RandomCorruptionNeverCrashes) {
  std::mt19937 rng(11);
  const std::string alphabet = "0123456789-.+eovnxrbkJGCOdV \n\tg#";
  int errors = 0;
  for (const char* stem : {"hs022", "hs116", "rosenbr"}) {
    const std::string data = ReadAll(NlDir() + "/" + stem + ".nl");
    for (int trial = 0; trial < 60; ++trial) {
      std::string copy = data;
      const int edits = 1 + static_cast<int>(rng() % 5);
      for (int e = 0; e < edits; ++e) {
        copy[rng() % copy.size()] = alphabet[rng() % alphabet.size()];
      }
      const std::string path = WriteFile("corrupt", std::string(stem) + ".nl", copy);
      try {
        NlProblem p(path);
        std::vector<double> x(p.num_variables());
        (void)p.start_point(x);
        double f = 0;
        (void)p.objective(x, f);
        std::vector<double> g(p.num_constraints());
        (void)p.constraints(x, g);
        std::vector<double> jv(p.jacobian_structure().size());
        (void)p.jacobian_values(x, jv);
      } catch (const NlError&) {
        ++errors;
      }
    }
  }
  EXPECT_GT(errors, 40);
}

// .sol files written through ASL's write_sol, parsed back.
TEST(NlProblem, WriteSolutionWritesAnAmplSolFile) {
  const std::string path = WriteFile("sol", "crafted.nl", kCraftedNl);
  NlProblem p(path);
  const std::string sol = p.DefaultSolutionPath();
  std::filesystem::remove(sol);
  std::vector<double> x = {1.25, 0.75};
  std::vector<double> y = {-2.5, 0.125};
  p.WriteSolution("slp: converged\nsecond line", x, y, 0);
  std::ifstream in(sol);
  ASSERT_TRUE(in) << sol;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(lines[0], "slp: converged");
  EXPECT_EQ(lines[1], "second line");
  EXPECT_EQ(lines[2], "");
  EXPECT_EQ(lines[3], "Options");
  // After the options block: m duals, then n primals, then "objno 0 code".
  const int k = std::stoi(lines[4]);
  std::size_t at = 5 + k + 4;  // options values, then 4 size lines
  ASSERT_LT(at + 4, lines.size());
  EXPECT_EQ(std::stod(lines[at]), -2.5);
  EXPECT_EQ(std::stod(lines[at + 1]), 0.125);
  EXPECT_EQ(std::stod(lines[at + 2]), 1.25);
  EXPECT_EQ(std::stod(lines[at + 3]), 0.75);
  EXPECT_EQ(lines[at + 4], "objno 0 0");

  // Failure code, no duals, explicit target.
  const std::string other = ScratchDir("sol") + "/other.sol";
  p.WriteSolution("slp: failed", x, {}, 500, other);
  const std::string text = ReadAll(other);
  EXPECT_NE(text.find("slp: failed"), std::string::npos);
  EXPECT_NE(text.find("objno 0 500"), std::string::npos);
  // Wrong sizes and unwritable targets are exceptions.
  EXPECT_THROW(p.WriteSolution("x", std::vector<double>{1.0}, {}, 0), NlError);
  EXPECT_THROW(p.WriteSolution("x", x, {}, 0, "/nonexistent/dir/a.sol"), NlError);
}

}  // namespace
