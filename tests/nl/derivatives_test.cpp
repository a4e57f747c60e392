// slp/derivatives.h: column colouring, finite-difference and AutoDiff
// adaptors against analytic derivatives, and the derivative checker.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include "nl_test_util.h"
#include "slp/derivatives.h"
#include "slp/nl/nl_problem.h"

namespace {

using slp::EvalStatus;
using slp::SparsityPattern;

// ---------------------------------------------------------------------------
// Test problems
// ---------------------------------------------------------------------------

// A banded problem: g_i = x_i^2 x_{i+1} + sin(x_{i+2}) - x_i, i < n - 2;
// f = sum (x_j - 1)^4 + x_0 x_{n-1}. Analytic derivatives.
class Banded : public slp::Problem {
 public:
  explicit Banded(int n) : n_(n) {}
  int num_variables() const override { return n_; }
  int num_constraints() const override { return n_ - 2; }
  void variable_bounds(std::span<double> l, std::span<double> u) const override {
    for (int j = 0; j < n_; ++j) {
      l[j] = -10;
      u[j] = 10;
    }
  }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override {
    for (int i = 0; i < n_ - 2; ++i) {
      l[i] = -1;
      u[i] = 1;
    }
  }
  bool start_point(std::span<double> x) const override {
    for (int j = 0; j < n_; ++j) x[j] = 0.3 + 0.1 * j;
    return true;
  }
  EvalStatus objective(std::span<const double> x, double& f) const override {
    ++objective_calls;
    f = x[0] * x[n_ - 1];
    for (int j = 0; j < n_; ++j) f += std::pow(x[j] - 1.0, 4);
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double> x, std::span<double> g) const override {
    for (int j = 0; j < n_; ++j) g[j] = 4.0 * std::pow(x[j] - 1.0, 3);
    g[0] += x[n_ - 1];
    g[n_ - 1] += x[0];
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    ++constraint_calls;
    for (int i = 0; i < n_ - 2; ++i) g[i] = x[i] * x[i] * x[i + 1] + std::sin(x[i + 2]) - x[i];
    return EvalStatus::kOk;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p;
    for (int i = 0; i < n_ - 2; ++i) {
      for (int d = 0; d < 3; ++d) {
        p.rows.push_back(i);
        p.cols.push_back(i + d);
      }
    }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    for (int i = 0; i < n_ - 2; ++i) {
      v[3 * i] = 2.0 * x[i] * x[i + 1] - 1.0;
      v[3 * i + 1] = x[i] * x[i];
      v[3 * i + 2] = std::cos(x[i + 2]);
    }
    return EvalStatus::kOk;
  }
  mutable long objective_calls = 0;
  mutable long constraint_calls = 0;

 protected:
  int n_;
};

// The same functions as a templated functor for AutoDiffProblem.
struct BandedFunctor {
  int n;
  template <class T>
  T objective(const T* x) const {
    using std::pow;
    T f = x[0] * x[n - 1];
    for (int j = 0; j < n; ++j) {
      T d = x[j] - 1.0;
      f += d * d * d * d;
    }
    return f;
  }
  template <class T>
  void operator()(const T* x, T* g) const {
    using std::sin;
    for (int i = 0; i < n - 2; ++i) g[i] = x[i] * x[i] * x[i + 1] + sin(x[i + 2]) - x[i];
  }
};

slp::ProblemSpec BandedSpec(int n) {
  slp::ProblemSpec s;
  s.name = "banded";
  s.variable_lower.assign(n, -10);
  s.variable_upper.assign(n, 10);
  s.constraint_lower.assign(n - 2, -1);
  s.constraint_upper.assign(n - 2, 1);
  for (int j = 0; j < n; ++j) s.start.push_back(0.3 + 0.1 * j);
  return s;
}

// Banded with one deliberately wrong Jacobian entry.
class BandedWrongJacobian final : public Banded {
 public:
  using Banded::Banded;
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    (void)Banded::jacobian_values(x, v);
    v[4] *= 1.5;  // row 1, column 2
    return EvalStatus::kOk;
  }
};

// Banded whose structure forgets the entry (0, 2).
class BandedMissingEntry final : public Banded {
 public:
  using Banded::Banded;
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p = Banded::jacobian_structure();
    p.rows.erase(p.rows.begin() + 2);
    p.cols.erase(p.cols.begin() + 2);
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    std::vector<double> full(3 * (n_ - 2));
    (void)Banded::jacobian_values(x, full);
    full.erase(full.begin() + 2);
    std::copy(full.begin(), full.end(), v.begin());
    return EvalStatus::kOk;
  }
};

// Values that throw / fail.
class Throwing final : public Banded {
 public:
  using Banded::Banded;
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    if (x[0] > 0.3 + 1e-12) throw std::runtime_error("boom");
    return Banded::constraints(x, g);
  }
};

std::vector<double> Start(const slp::Problem& p) {
  std::vector<double> x(p.num_variables());
  EXPECT_TRUE(p.start_point(x));
  return x;
}

void ExpectNear(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_NEAR(a[k], b[k], tol * std::max(1.0, std::abs(b[k]))) << "entry " << k;
  }
}

// ---------------------------------------------------------------------------
// Colouring
// ---------------------------------------------------------------------------

void ExpectValidColoring(const SparsityPattern& p, int n, int m,
                         const slp::ColumnColoring& c) {
  ASSERT_EQ(static_cast<int>(c.color.size()), n);
  std::map<std::pair<int, int>, int> seen;  // (row, colour) -> column
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int colour = c.color[p.cols[k]];
    ASSERT_GE(colour, 0);
    ASSERT_LT(colour, c.num_colors());
    auto [it, inserted] = seen.insert({{p.rows[k], colour}, p.cols[k]});
    EXPECT_TRUE(inserted) << "columns " << it->second << " and " << p.cols[k]
                          << " share row " << p.rows[k] << " and colour " << colour;
  }
  int total = 0;
  for (const auto& g : c.groups) total += static_cast<int>(g.size());
  EXPECT_EQ(total, n);
  (void)m;
}

TEST(Coloring, BandedNeedsThreeColours) {
  Banded b(40);
  const SparsityPattern p = b.jacobian_structure();
  const slp::ColumnColoring c = slp::ColorColumns(p, 40, 38);
  ExpectValidColoring(p, 40, 38, c);
  EXPECT_EQ(c.num_colors(), 3);
}

TEST(Coloring, DenseNeedsOneColourPerColumnAndEmptyNeedsOne) {
  const SparsityPattern dense = slp::DensePattern(3, 5);
  EXPECT_EQ(dense.size(), 15u);
  EXPECT_EQ(slp::ColorColumns(dense, 5, 3).num_colors(), 5);
  EXPECT_EQ(slp::ColorColumns(SparsityPattern{}, 5, 0).num_colors(), 1);
}

TEST(Coloring, EveryNlJacobianGetsAValidColouring) {
  for (const std::string& file : slp_nl_test::NlFiles()) {
    slp::nl::NlProblem p(file);
    const SparsityPattern s = p.jacobian_structure();
    ExpectValidColoring(s, p.num_variables(), p.num_constraints(),
                        slp::ColorColumns(s, p.num_variables(), p.num_constraints()));
  }
}

TEST(Coloring, InvalidPatternsAreRejected) {
  SparsityPattern dup{{0, 0}, {1, 1}};
  EXPECT_FALSE(slp::ValidatePattern(dup, 2, 1).empty());
  EXPECT_THROW((void)slp::ColorColumns(dup, 2, 1), std::invalid_argument);
  SparsityPattern out{{0}, {5}};
  EXPECT_FALSE(slp::ValidatePattern(out, 2, 1).empty());
  EXPECT_TRUE(slp::ValidatePattern(SparsityPattern{{0, 1}, {1, 0}}, 2, 2).empty());
}

// ---------------------------------------------------------------------------
// Finite differences
// ---------------------------------------------------------------------------

TEST(FiniteDifferences, CentralAndForwardMatchAnalyticOnBanded) {
  Banded b(30);
  const std::vector<double> x = Start(b);
  std::vector<double> exact(b.jacobian_structure().size()), grad(30);
  ASSERT_EQ(b.jacobian_values(x, exact), EvalStatus::kOk);
  ASSERT_EQ(b.objective_gradient(x, grad), EvalStatus::kOk);
  for (auto scheme : {slp::DifferenceScheme::kCentral, slp::DifferenceScheme::kForward}) {
    slp::FiniteDifferenceOptions o;
    o.scheme = scheme;
    slp::FiniteDifferenceJacobian fd(b, b.jacobian_structure(), o);
    std::vector<double> v(exact.size()), g(30);
    const long before = b.constraint_calls;
    ASSERT_EQ(fd.Jacobian(x, v), EvalStatus::kOk);
    // Three colours: 3 (forward, plus g(x)) or 6 (central) evaluations, not 30.
    const long used = b.constraint_calls - before;
    EXPECT_EQ(used, scheme == slp::DifferenceScheme::kCentral ? 6 : 4);
    ASSERT_EQ(fd.Gradient(x, g), EvalStatus::kOk);
    const double tol = scheme == slp::DifferenceScheme::kCentral ? 1e-8 : 2e-6;
    ExpectNear(v, exact, tol);
    ExpectNear(g, grad, tol);
  }
}

TEST(FiniteDifferences, StepsStayInsideBounds) {
  // f = sqrt(x) on [0, 1] evaluated at the bound x = 0 would fail outside.
  class Sqrt final : public slp::Problem {
   public:
    int num_variables() const override { return 1; }
    int num_constraints() const override { return 1; }
    void variable_bounds(std::span<double> l, std::span<double> u) const override {
      l[0] = 1.0;
      u[0] = 4.0;
    }
    void constraint_bounds(std::span<double> l, std::span<double> u) const override {
      l[0] = 0;
      u[0] = 10;
    }
    EvalStatus objective(std::span<const double> x, double& f) const override {
      if (x[0] < 1.0 || x[0] > 4.0) return EvalStatus::kFailed;
      f = std::sqrt(x[0] - 1.0 + 1e-3);
      return EvalStatus::kOk;
    }
    EvalStatus objective_gradient(std::span<const double>, std::span<double>) const override {
      return EvalStatus::kFailed;
    }
    EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
      if (x[0] < 1.0 || x[0] > 4.0) throw std::runtime_error("outside");
      g[0] = x[0] * x[0];
      return EvalStatus::kOk;
    }
    SparsityPattern jacobian_structure() const override { return {{0}, {0}}; }
    EvalStatus jacobian_values(std::span<const double>, std::span<double>) const override {
      return EvalStatus::kFailed;
    }
  } sqrt_problem;
  for (auto scheme : {slp::DifferenceScheme::kCentral, slp::DifferenceScheme::kForward}) {
    slp::FiniteDifferenceProblem::Settings s;
    s.differences.scheme = scheme;
    slp::FiniteDifferenceProblem p(sqrt_problem, s);
    for (double at : {1.0, 4.0, 2.5}) {
      std::vector<double> x = {at}, g(1), j(1);
      ASSERT_EQ(p.objective_gradient(x, g), EvalStatus::kOk) << at;
      ASSERT_EQ(p.jacobian_values(x, j), EvalStatus::kOk) << at;
      EXPECT_NEAR(g[0], 0.5 / std::sqrt(at - 1.0 + 1e-3), 2e-2 * std::abs(g[0])) << at;
      EXPECT_NEAR(j[0], 2.0 * at, 1e-4) << at;
    }
  }
}

TEST(FiniteDifferences, ProblemAdaptorMatchesNlAnalytic) {
  for (const char* stem : {"hs116", "hs108", "hs100", "hs268", "eigenals"}) {
    SCOPED_TRACE(stem);
    slp::nl::NlProblem nl(slp_nl_test::NlDir() + "/" + stem + ".nl");
    slp::FiniteDifferenceProblem fd(nl);
    std::vector<double> x = Start(nl);
    EXPECT_EQ(fd.num_variables(), nl.num_variables());
    EXPECT_EQ(fd.jacobian_structure().size(), nl.jacobian_structure().size());
    std::vector<double> a(nl.jacobian_structure().size()), b(a.size());
    ASSERT_EQ(nl.jacobian_values(x, a), EvalStatus::kOk);
    ASSERT_EQ(fd.jacobian_values(x, b), EvalStatus::kOk);
    ExpectNear(b, a, 1e-6);
    std::vector<double> ga(nl.num_variables()), gb(nl.num_variables());
    ASSERT_EQ(nl.objective_gradient(x, ga), EvalStatus::kOk);
    ASSERT_EQ(fd.objective_gradient(x, gb), EvalStatus::kOk);
    ExpectNear(gb, ga, 1e-6);
    double fa = 0, fb = 0;
    ASSERT_EQ(nl.objective(x, fa), EvalStatus::kOk);
    ASSERT_EQ(fd.objective(x, fb), EvalStatus::kOk);
    EXPECT_EQ(fa, fb);
  }
}

TEST(FiniteDifferences, ThrowingValuesBecomeFailed) {
  Throwing t(6);
  slp::FiniteDifferenceProblem fd(t);
  std::vector<double> x = Start(t), v(fd.jacobian_structure().size()), g(4);
  // The + step on x0 throws; central falls back to the backward side.
  EXPECT_EQ(fd.jacobian_values(x, v), EvalStatus::kOk);
  x[0] = 1.0;  // now everything throws
  EXPECT_EQ(fd.jacobian_values(x, v), EvalStatus::kFailed);
  EXPECT_EQ(fd.constraints(x, g), EvalStatus::kFailed);
}

TEST(FiniteDifferences, OwningConstructorAndDensePattern) {
  auto inner = std::make_unique<Banded>(5);
  slp::FiniteDifferenceProblem::Settings s;
  s.pattern = slp::DensePattern(3, 5);
  slp::FiniteDifferenceProblem fd(std::move(inner), s);
  EXPECT_EQ(fd.jacobian_structure().size(), 15u);
  EXPECT_EQ(fd.differences().coloring().num_colors(), 5);
  Banded ref(5);
  std::vector<double> x = Start(ref), v(15), exact(9);
  ASSERT_EQ(fd.jacobian_values(x, v), EvalStatus::kOk);
  ASSERT_EQ(ref.jacobian_values(x, exact), EvalStatus::kOk);
  const SparsityPattern band = ref.jacobian_structure();
  for (std::size_t k = 0; k < band.size(); ++k) {
    EXPECT_NEAR(v[band.rows[k] * 5 + band.cols[k]], exact[k], 1e-8);
  }
  EXPECT_NEAR(v[0 * 5 + 4], 0.0, 1e-12);  // structural zero stays zero
  EXPECT_THROW(slp::FiniteDifferenceProblem(std::unique_ptr<slp::Problem>()), std::invalid_argument);
}

// The adaptor answers for its inner problem's domain: an open lower bound
// the engine never steps onto (a derivative-free user problem with a log
// or a division by x_j would be evaluated at x_j = 0 otherwise).
TEST(FiniteDifferences, OpenLowerBoundsAreTheInnerProblems) {
  class OpenFirst final : public Banded {
   public:
    OpenFirst() : Banded(4) {}
    bool lower_bound_is_open(int j) const override { return j == 0; }
  };
  OpenFirst inner;
  slp::FiniteDifferenceProblem fd(inner);
  EXPECT_TRUE(fd.lower_bound_is_open(0));
  EXPECT_FALSE(fd.lower_bound_is_open(1));
}

// ---------------------------------------------------------------------------
// AutoDiff
// ---------------------------------------------------------------------------

TEST(AutoDiff, MatchesAnalyticWithDetectedPattern) {
  const int n = 25;
  Banded b(n);
  slp::AutoDiffProblem<BandedFunctor> ad(BandedFunctor{n}, BandedSpec(n));
  const SparsityPattern pa = ad.jacobian_structure();
  const SparsityPattern pb = b.jacobian_structure();
  // The detected structure is the banded one (same entries; order row-major).
  std::set<std::pair<int, int>> sa, sb;
  for (std::size_t k = 0; k < pa.size(); ++k) sa.insert({pa.rows[k], pa.cols[k]});
  for (std::size_t k = 0; k < pb.size(); ++k) sb.insert({pb.rows[k], pb.cols[k]});
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(ad.coloring().num_colors(), 3);
  std::vector<double> x = Start(b);
  x[3] = -0.7;
  std::vector<double> ja(pa.size()), jb(pb.size());
  ASSERT_EQ(ad.jacobian_values(x, ja), EvalStatus::kOk);
  ASSERT_EQ(b.jacobian_values(x, jb), EvalStatus::kOk);
  std::map<std::pair<int, int>, double> mb;
  for (std::size_t k = 0; k < pb.size(); ++k) mb[{pb.rows[k], pb.cols[k]}] = jb[k];
  for (std::size_t k = 0; k < pa.size(); ++k) {
    EXPECT_NEAR(ja[k], (mb[{pa.rows[k], pa.cols[k]}]), 1e-13);
  }
  std::vector<double> ga(n), gb(n);
  ASSERT_EQ(ad.objective_gradient(x, ga), EvalStatus::kOk);
  ASSERT_EQ(b.objective_gradient(x, gb), EvalStatus::kOk);
  ExpectNear(ga, gb, 1e-13);
  double fa = 0, fb = 0;
  ASSERT_EQ(ad.objective(x, fa), EvalStatus::kOk);
  ASSERT_EQ(b.objective(x, fb), EvalStatus::kOk);
  EXPECT_NEAR(fa, fb, 1e-13);
  std::vector<double> ca(n - 2), cb(n - 2);
  ASSERT_EQ(ad.constraints(x, ca), EvalStatus::kOk);
  ASSERT_EQ(b.constraints(x, cb), EvalStatus::kOk);
  ExpectNear(ca, cb, 1e-15);
  EXPECT_TRUE(slp::CheckDerivatives(ad, x).ok());
}

TEST(AutoDiff, GivenPatternIsUsedAndLinearRowsDeclared) {
  const int n = 6;
  slp::ProblemSpec spec = BandedSpec(n);
  Banded b(n);
  spec.pattern = b.jacobian_structure();
  spec.linear_rows = {1};
  slp::AutoDiffProblem<BandedFunctor> ad(BandedFunctor{n}, spec);
  const SparsityPattern p = ad.jacobian_structure();
  EXPECT_EQ(p.rows, spec.pattern->rows);
  EXPECT_EQ(p.cols, spec.pattern->cols);
  EXPECT_TRUE(ad.constraint_is_linear(1));
  EXPECT_FALSE(ad.constraint_is_linear(0));
  std::vector<double> x = Start(b), ja(p.size()), jb(p.size());
  ASSERT_EQ(ad.jacobian_values(x, ja), EvalStatus::kOk);
  ASSERT_EQ(b.jacobian_values(x, jb), EvalStatus::kOk);
  ExpectNear(ja, jb, 1e-14);
  // Inconsistent specs are rejected.
  slp::ProblemSpec bad = BandedSpec(n);
  bad.start.pop_back();
  EXPECT_THROW(slp::AutoDiffProblem<BandedFunctor>(BandedFunctor{n}, bad), std::invalid_argument);
}

// g0 = x0 * x1 with x1 = 0 at the start: d/dx0 vanishes there.
struct ProductFunctor {
  template <class T>
  T objective(const T* x) const {
    return x[0] + x[1];
  }
  template <class T>
  void operator()(const T* x, T* g) const {
    g[0] = x[0] * x[1];
  }
};

// Objective only (m = 0), throwing outside x0 <= 2.
struct ThrowingFunctor {
  template <class T>
  T objective(const T* x) const {
    if (x[0] > 2.0) throw std::domain_error("too big");
    return x[0] * x[0];
  }
};

TEST(AutoDiff, DetectionFindsEntriesThatVanishAtTheStart) {
  slp::ProblemSpec spec;
  spec.variable_lower = {-1, -1};
  spec.variable_upper = {1, 1};
  spec.constraint_lower = {-1};
  spec.constraint_upper = {1};
  spec.start = {0.5, 0.0};
  slp::AutoDiffProblem<ProductFunctor> ad(ProductFunctor{}, spec);
  EXPECT_EQ(ad.jacobian_structure().size(), 2u);
}

TEST(AutoDiff, ExceptionsBecomeFailed) {
  slp::ProblemSpec spec;
  spec.variable_lower = {-5};
  spec.variable_upper = {5};
  spec.start = {1.0};
  slp::AutoDiffProblem<ThrowingFunctor> ad(ThrowingFunctor{}, spec);  // m = 0
  std::vector<double> x = {3.0}, g(1);
  double f = 0;
  EXPECT_EQ(ad.objective(x, f), EvalStatus::kFailed);
  EXPECT_EQ(ad.objective_gradient(x, g), EvalStatus::kFailed);
  x[0] = 1.5;
  ASSERT_EQ(ad.objective_gradient(x, g), EvalStatus::kOk);
  EXPECT_DOUBLE_EQ(g[0], 3.0);
}

// ---------------------------------------------------------------------------
// The checker
// ---------------------------------------------------------------------------

TEST(CheckDerivatives, CorrectProblemsPass) {
  Banded b(12);
  const slp::DerivativeCheckReport r = slp::CheckDerivatives(b, Start(b));
  EXPECT_TRUE(r.ok()) << r.ToString(&b);
  EXPECT_EQ(r.gradient_entries_checked, 12);
  EXPECT_EQ(r.jacobian_entries_checked, 30);
  EXPECT_LT(r.max_relative_error, 1e-7);
  for (const std::string& file : slp_nl_test::NlFiles()) {
    slp::nl::NlProblem p(file);
    std::vector<double> x = Start(p);
    const slp::DerivativeCheckReport rn = slp::CheckDerivatives(p, x);
    EXPECT_TRUE(rn.ok()) << file << "\n" << rn.ToString(&p);
  }
}

TEST(CheckDerivatives, CatchesAWrongJacobianEntry) {
  BandedWrongJacobian w(12);
  const slp::DerivativeCheckReport r = slp::CheckDerivatives(w, Start(w));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.jacobian_errors, 1);
  EXPECT_EQ(r.gradient_errors, 0);
  EXPECT_EQ(r.missing_structure, 0);
  ASSERT_EQ(r.worst.size(), 1u);
  EXPECT_EQ(r.worst[0].row, 1);
  EXPECT_EQ(r.worst[0].col, 2);
  EXPECT_NEAR(r.worst[0].analytic, 1.5 * r.worst[0].finite_difference,
              1e-6 * std::abs(r.worst[0].analytic));
  EXPECT_GT(r.worst[0].relative_error, 0.05);
  const std::string text = r.ToString(&w);
  EXPECT_NE(text.find("1 Jacobian entries are wrong"), std::string::npos) << text;
  EXPECT_NE(text.find("Derivative errors found"), std::string::npos);
}

TEST(CheckDerivatives, CatchesAStructureMissingANonzero) {
  BandedMissingEntry w(8);
  const slp::DerivativeCheckReport r = slp::CheckDerivatives(w, Start(w));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.jacobian_errors, 0);
  ASSERT_EQ(r.missing_structure, 1);
  EXPECT_EQ(r.missing[0].row, 0);
  EXPECT_EQ(r.missing[0].col, 2);
  EXPECT_FALSE(r.missing[0].in_structure);
  EXPECT_NE(r.ToString().find("missing from the Jacobian structure"), std::string::npos);
}

TEST(CheckDerivatives, CatchesAWrongGradientAndReportsEvaluationFailure) {
  class WrongGradient final : public Banded {
   public:
    using Banded::Banded;
    EvalStatus objective_gradient(std::span<const double> x, std::span<double> g) const override {
      (void)Banded::objective_gradient(x, g);
      g[3] = -g[3] + 1.0;
      return EvalStatus::kOk;
    }
  } wg(6);
  const slp::DerivativeCheckReport r = slp::CheckDerivatives(wg, Start(wg));
  EXPECT_EQ(r.gradient_errors, 1);
  ASSERT_FALSE(r.worst.empty());
  EXPECT_EQ(r.worst[0].row, -1);
  EXPECT_EQ(r.worst[0].col, 3);

  Throwing t(6);
  std::vector<double> x = Start(t);
  x[0] = 2.0;
  const slp::DerivativeCheckReport rt = slp::CheckDerivatives(t, x);
  EXPECT_EQ(rt.status, EvalStatus::kFailed);
  EXPECT_NE(rt.message.find("boom"), std::string::npos) << rt.message;
  EXPECT_FALSE(rt.ok());
}

}  // namespace
