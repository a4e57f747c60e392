// tests/lp/lp_backend_test.cpp — tests of the CLP LpBackend.
//
// Small LPs with hand-computed solutions check primal values, duals and
// reduced costs against the sign convention of slp/lp_backend.h; a KKT
// checker that does not depend on CLP certifies optimality on random LPs;
// the rest covers updates (coefficients, structural zeros, bounds,
// objective), statuses, bad input, bases and warm-start efficiency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "slp/lp_backend.h"

namespace slp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTol = 1e-7;

// Builds a CSC model from a dense row-major matrix. Every entry of `dense`
// is structural (zeros included) unless drop_zeros is set.
LpModel Dense(const std::vector<std::vector<double>>& dense,
              std::vector<double> c, std::vector<double> col_lower,
              std::vector<double> col_upper, std::vector<double> row_lower,
              std::vector<double> row_upper, bool drop_zeros = true) {
  LpModel m;
  m.num_rows = static_cast<int>(dense.size());
  m.num_cols = static_cast<int>(c.size());
  m.objective = std::move(c);
  m.col_lower = std::move(col_lower);
  m.col_upper = std::move(col_upper);
  m.row_lower = std::move(row_lower);
  m.row_upper = std::move(row_upper);
  m.col_start.push_back(0);
  for (int j = 0; j < m.num_cols; ++j) {
    for (int i = 0; i < m.num_rows; ++i) {
      if (drop_zeros && dense[i][j] == 0.0) continue;
      m.row_index.push_back(i);
      m.values.push_back(dense[i][j]);
    }
    m.col_start.push_back(static_cast<int>(m.values.size()));
  }
  return m;
}

// Position of entry (row, col) in the CSC value array, or -1.
int PositionOf(const LpModel& m, int row, int col) {
  for (int p = m.col_start[col]; p < m.col_start[col + 1]; ++p)
    if (m.row_index[p] == row) return p;
  return -1;
}

// min -x - 2y  s.t.  x + y <= 4,  x + 3y <= 6,  x, y >= 0.
// Optimum (3, 1), objective -5, both rows tight with y = (-0.5, -0.5).
LpModel TwoByTwo() {
  return Dense({{1, 1}, {1, 3}}, {-1, -2}, {0, 0}, {kInf, kInf},
               {-kInf, -kInf}, {4, 6});
}

std::vector<double> RowActivity(const LpModel& m, std::span<const double> x) {
  std::vector<double> ax(m.num_rows, 0.0);
  for (int j = 0; j < m.num_cols; ++j)
    for (int p = m.col_start[j]; p < m.col_start[j + 1]; ++p)
      ax[m.row_index[p]] += m.values[p] * x[j];
  return ax;
}

// Sign of a multiplier for a value within [lower, upper]: at the lower bound
// it must be >= 0, at the upper <= 0, strictly inside 0 (header convention).
void ExpectComplementary(double value, double lower, double upper,
                         double multiplier, double tol, const char* what,
                         int index) {
  const double scale = 1.0 + std::fabs(value);
  const bool at_lower = value <= lower + tol * scale;
  const bool at_upper = value >= upper - tol * scale;
  if (at_lower && at_upper) return;  // fixed: any sign
  if (at_lower)
    EXPECT_GE(multiplier, -tol) << what << " " << index << " at lower";
  else if (at_upper)
    EXPECT_LE(multiplier, tol) << what << " " << index << " at upper";
  else
    EXPECT_NEAR(multiplier, 0.0, tol) << what << " " << index << " inside";
}

// Certifies an optimum without trusting CLP: primal feasibility,
// c = A^T y + d, complementary signs and the objective value.
void ExpectKkt(const LpModel& m, const LpBackend& lp, double tol = 1e-6) {
  const auto x = lp.primal();
  const auto y = lp.row_duals();
  const auto d = lp.reduced_costs();
  ASSERT_EQ(x.size(), static_cast<size_t>(m.num_cols));
  ASSERT_EQ(y.size(), static_cast<size_t>(m.num_rows));
  ASSERT_EQ(d.size(), static_cast<size_t>(m.num_cols));
  const auto ax = RowActivity(m, x);
  double objective = 0.0;
  for (int j = 0; j < m.num_cols; ++j) {
    EXPECT_GE(x[j], m.col_lower[j] - tol) << "column " << j;
    EXPECT_LE(x[j], m.col_upper[j] + tol) << "column " << j;
    double aty = 0.0;
    for (int p = m.col_start[j]; p < m.col_start[j + 1]; ++p)
      aty += m.values[p] * y[m.row_index[p]];
    EXPECT_NEAR(m.objective[j], aty + d[j], tol) << "c = A^T y + d, col " << j;
    ExpectComplementary(x[j], m.col_lower[j], m.col_upper[j], d[j], tol,
                        "column", j);
    objective += m.objective[j] * x[j];
  }
  for (int i = 0; i < m.num_rows; ++i) {
    EXPECT_GE(ax[i], m.row_lower[i] - tol) << "row " << i;
    EXPECT_LE(ax[i], m.row_upper[i] + tol) << "row " << i;
    ExpectComplementary(ax[i], m.row_lower[i], m.row_upper[i], y[i], tol,
                        "row", i);
  }
  EXPECT_NEAR(objective, lp.objective_value(), tol * (1 + std::fabs(objective)));
}

// A feasible, bounded random LP: x in [0, 10], rows a^T x <= b with b > 0,
// per_column entries per column (five by default), some of them structural
// zeros.
LpModel RandomLp(unsigned seed, int rows, int cols, double zero_share, std::size_t per_column = 5) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LpModel m;
  m.num_rows = rows;
  m.num_cols = cols;
  m.col_start.push_back(0);
  for (int j = 0; j < cols; ++j) {
    std::vector<int> picked;
    while (picked.size() < per_column) {
      const int r = static_cast<int>(gen() % rows);
      if (std::find(picked.begin(), picked.end(), r) == picked.end())
        picked.push_back(r);
    }
    for (int r : picked) {
      m.row_index.push_back(r);
      m.values.push_back(u(gen) < zero_share ? 0.0 : 2.0 * u(gen) - 0.5);
    }
    m.col_start.push_back(static_cast<int>(m.values.size()));
    m.objective.push_back(-u(gen));
    m.col_lower.push_back(0.0);
    m.col_upper.push_back(10.0);
  }
  for (int i = 0; i < rows; ++i) {
    m.row_lower.push_back(-kInf);
    m.row_upper.push_back(1.0 + 5.0 * u(gen));
  }
  return m;
}

LpSolveOptions Cold(LpAlgorithm algorithm = LpAlgorithm::kAuto) {
  LpSolveOptions o;
  o.algorithm = algorithm;
  o.warm_start = false;
  return o;
}

std::unique_ptr<LpBackend> Loaded(const LpModel& m) {
  auto lp = MakeClpBackend();
  EXPECT_TRUE(lp->Load(m)) << lp->last_error();
  return lp;
}

TEST(LpStatusTest, Names) {
  EXPECT_STREQ(ToString(LpStatus::kOptimal), "optimal");
  EXPECT_STREQ(ToString(LpStatus::kInfeasible), "infeasible");
  EXPECT_STREQ(ToString(LpStatus::kUnbounded), "unbounded");
  EXPECT_STREQ(ToString(LpStatus::kLimit), "limit");
  EXPECT_STREQ(ToString(LpStatus::kError), "error");
}

TEST(ClpBackendTest, Name) { EXPECT_EQ(MakeClpBackend()->name(), "clp"); }

TEST(ClpBackendTest, SmallLpPrimalDualsReducedCosts) {
  const LpModel m = TwoByTwo();
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -5.0, kTol);
  EXPECT_NEAR(lp->primal()[0], 3.0, kTol);
  EXPECT_NEAR(lp->primal()[1], 1.0, kTol);
  // Both rows at their upper bounds: y <= 0, c = A^T y.
  EXPECT_NEAR(lp->row_duals()[0], -0.5, kTol);
  EXPECT_NEAR(lp->row_duals()[1], -0.5, kTol);
  EXPECT_NEAR(lp->reduced_costs()[0], 0.0, kTol);
  EXPECT_NEAR(lp->reduced_costs()[1], 0.0, kTol);
  EXPECT_GT(lp->iterations(), 0);
  ExpectKkt(m, *lp);
}

TEST(ClpBackendTest, EveryAlgorithmSolvesTheSmallLp) {
  const LpModel m = TwoByTwo();
  for (LpAlgorithm a : {LpAlgorithm::kAuto, LpAlgorithm::kDual,
                        LpAlgorithm::kPrimal, LpAlgorithm::kBarrier}) {
    auto lp = Loaded(m);
    ASSERT_EQ(lp->Solve(Cold(a)), LpStatus::kOptimal)
        << static_cast<int>(a) << ": " << lp->last_error();
    EXPECT_NEAR(lp->objective_value(), -5.0, 1e-6);
    ExpectKkt(m, *lp);
  }
}

// min x0 + 2 x1 + 3 x2  s.t.  x0 + x1 + x2 = 10,  2 <= x0 - x1 <= 4,
// 0 <= x0 <= 5, x1, x2 >= 0.  Optimum (5, 3, 2), objective 17: the ranged
// row sits at its lower bound (y = 1), x0 at its upper bound (d = -3).
TEST(ClpBackendTest, EqualityAndRangedRows) {
  const LpModel m = Dense({{1, 1, 1}, {1, -1, 0}}, {1, 2, 3}, {0, 0, 0},
                          {5, kInf, kInf}, {10, 2}, {10, 4});
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), 17.0, kTol);
  EXPECT_NEAR(lp->primal()[0], 5.0, kTol);
  EXPECT_NEAR(lp->primal()[1], 3.0, kTol);
  EXPECT_NEAR(lp->primal()[2], 2.0, kTol);
  EXPECT_NEAR(lp->row_duals()[0], 3.0, kTol);
  EXPECT_NEAR(lp->row_duals()[1], 1.0, kTol);
  EXPECT_NEAR(lp->reduced_costs()[0], -3.0, kTol);
  EXPECT_NEAR(lp->reduced_costs()[1], 0.0, kTol);
  EXPECT_NEAR(lp->reduced_costs()[2], 0.0, kTol);
  ExpectKkt(m, *lp);
}

// min x0  s.t.  x0 - x1 >= -3,  x0 free,  0 <= x1 <= 1.  Optimum (-3, 0).
TEST(ClpBackendTest, FreeColumn) {
  const LpModel m =
      Dense({{1, -1}}, {1, 0}, {-kInf, 0}, {kInf, 1}, {-3}, {kInf});
  for (LpAlgorithm a : {LpAlgorithm::kDual, LpAlgorithm::kPrimal}) {
    auto lp = Loaded(m);
    ASSERT_EQ(lp->Solve(Cold(a)), LpStatus::kOptimal) << lp->last_error();
    EXPECT_NEAR(lp->primal()[0], -3.0, kTol);
    EXPECT_NEAR(lp->primal()[1], 0.0, kTol);
    EXPECT_NEAR(lp->row_duals()[0], 1.0, kTol);
    EXPECT_NEAR(lp->reduced_costs()[1], 1.0, kTol);
    ExpectKkt(m, *lp);
  }
}

TEST(ClpBackendTest, HugeBoundsAreInfinite) {
  // 1e30 is CLP's infinity; the LP is the same as with +-inf.
  const LpModel m =
      Dense({{1, -1}}, {1, 0}, {-1e30, 0}, {1e30, 1}, {-3}, {1e300});
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -3.0, kTol);
}

TEST(ClpBackendTest, InfeasibleLp) {
  // x0 + x1 <= 1 and x0 + x1 >= 3.
  const LpModel m = Dense({{1, 1}, {1, 1}}, {1, 1}, {0, 0}, {kInf, kInf},
                          {-kInf, 3}, {1, kInf});
  for (LpAlgorithm a : {LpAlgorithm::kAuto, LpAlgorithm::kDual,
                        LpAlgorithm::kPrimal}) {
    auto lp = Loaded(m);
    EXPECT_EQ(lp->Solve(Cold(a)), LpStatus::kInfeasible)
        << static_cast<int>(a);
    EXPECT_FALSE(lp->last_error().empty());
  }
}

TEST(ClpBackendTest, InfeasibleBounds) {
  LpModel m = TwoByTwo();
  m.col_lower[0] = 2.0;
  m.col_upper[0] = 1.0;  // legal input, infeasible LP
  auto lp = Loaded(m);
  EXPECT_EQ(lp->Solve({}), LpStatus::kInfeasible);
}

TEST(ClpBackendTest, UnboundedLp) {
  // min -x0  s.t.  x0 - x1 <= 1, x >= 0: unbounded along x0 = x1.
  const LpModel m =
      Dense({{1, -1}}, {-1, 0}, {0, 0}, {kInf, kInf}, {-kInf}, {1});
  for (LpAlgorithm a : {LpAlgorithm::kAuto, LpAlgorithm::kDual,
                        LpAlgorithm::kPrimal}) {
    auto lp = Loaded(m);
    EXPECT_EQ(lp->Solve(Cold(a)), LpStatus::kUnbounded)
        << static_cast<int>(a);
  }
}

TEST(ClpBackendTest, EmptyModel) {
  LpModel m;
  m.col_start = {0};
  auto lp = Loaded(m);
  EXPECT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_EQ(lp->objective_value(), 0.0);
  EXPECT_TRUE(lp->primal().empty());
}

TEST(ClpBackendTest, RejectsBadModels) {
  auto lp = MakeClpBackend();
  EXPECT_EQ(lp->Solve({}), LpStatus::kError);  // nothing loaded
  EXPECT_FALSE(lp->last_error().empty());

  auto expect_rejected = [&](LpModel m, const char* what) {
    EXPECT_FALSE(lp->Load(m)) << what;
    EXPECT_FALSE(lp->last_error().empty()) << what;
  };
  LpModel m = TwoByTwo();
  m.objective.pop_back();
  expect_rejected(m, "objective size");
  m = TwoByTwo();
  m.row_upper.push_back(1.0);
  expect_rejected(m, "row bound size");
  m = TwoByTwo();
  m.values.pop_back();
  expect_rejected(m, "values size");
  m = TwoByTwo();
  m.values[1] = std::nan("");
  expect_rejected(m, "NaN coefficient");
  m = TwoByTwo();
  m.values[1] = kInf;
  expect_rejected(m, "infinite coefficient");
  m = TwoByTwo();
  m.objective[0] = std::nan("");
  expect_rejected(m, "NaN cost");
  m = TwoByTwo();
  m.col_upper[1] = std::nan("");
  expect_rejected(m, "NaN bound");
  m = TwoByTwo();
  m.row_lower[0] = kInf;
  expect_rejected(m, "+inf lower bound");
  // |b| >= 1e30 is infinite to CLP: an upper bound of -1.5e30 (a row value
  // of 1.5e30 at a trial point, seed 5 index 593 of the validation) made
  // CLP's primal abort on an assertion instead of returning.
  m = TwoByTwo();
  m.row_upper[0] = -1.5e30;
  expect_rejected(m, "-1e30 upper bound");
  m = TwoByTwo();
  m.col_lower[0] = 1e30;
  expect_rejected(m, "+1e30 lower bound");
  // CLP asserts |c| < 1e25 (fuzz_nl: a gradient of 1e26 in a certificate LP).
  m = TwoByTwo();
  m.objective[1] = -1e26;
  expect_rejected(m, "cost beyond 1e25");
  {
    auto loaded = Loaded(TwoByTwo());
    std::vector<double> c = TwoByTwo().objective;
    c[0] = 3e25;
    EXPECT_FALSE(loaded->SetObjective(c));
    EXPECT_NE(loaded->last_error().find("1e25"), std::string::npos) << loaded->last_error();
    EXPECT_EQ(loaded->Solve({}), LpStatus::kOptimal) << "the old objective is kept";
  }
  {
    auto loaded = Loaded(TwoByTwo());
    std::vector<double> lo(2, -kInf), up(2, -2e30);
    EXPECT_FALSE(loaded->SetRowBounds(lo, up));
    EXPECT_NE(loaded->last_error().find("1e30"), std::string::npos) << loaded->last_error();
    EXPECT_EQ(loaded->Solve({}), LpStatus::kOptimal) << "the old bounds are kept";
  }
  m = TwoByTwo();
  m.row_index[0] = 2;
  expect_rejected(m, "row index out of range");
  m = TwoByTwo();
  m.row_index[1] = m.row_index[0];
  expect_rejected(m, "duplicate entry");
  m = TwoByTwo();
  m.col_start = {0, 3, 2};
  expect_rejected(m, "decreasing col_start");
  m = TwoByTwo();
  m.col_start[0] = 1;
  expect_rejected(m, "col_start not from 0");
  m = TwoByTwo();
  m.num_cols = -1;
  expect_rejected(m, "negative size");
}

TEST(ClpBackendTest, FailedLoadKeepsPreviousModel) {
  auto lp = Loaded(TwoByTwo());
  LpModel bad = TwoByTwo();
  bad.values[0] = std::nan("");
  EXPECT_FALSE(lp->Load(bad));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -5.0, kTol);
}

TEST(ClpBackendTest, RejectsBadUpdates) {
  auto unloaded = MakeClpBackend();
  const std::vector<double> two = {1, 2};
  EXPECT_FALSE(unloaded->SetObjective(two));
  EXPECT_FALSE(unloaded->SetColumnBounds(two, two));

  auto lp = Loaded(TwoByTwo());
  const std::vector<double> three = {1, 2, 3};
  const std::vector<double> with_nan = {1, std::nan("")};
  const std::vector<double> with_inf = {1, kInf};
  EXPECT_FALSE(lp->SetObjective(three));
  EXPECT_FALSE(lp->SetObjective(with_nan));
  EXPECT_FALSE(lp->SetObjective(with_inf));
  EXPECT_FALSE(lp->SetColumnBounds(two, three));
  EXPECT_FALSE(lp->SetColumnBounds(with_nan, two));
  EXPECT_FALSE(lp->SetRowBounds(three, three));
  EXPECT_FALSE(lp->SetRowBounds(two, with_nan));
  const std::vector<int> pos_ok = {0, 1};
  const std::vector<int> pos_bad = {0, 4};
  const std::vector<int> pos_neg = {-1, 0};
  EXPECT_FALSE(lp->SetMatrixValues(pos_ok, three));
  EXPECT_FALSE(lp->SetMatrixValues(pos_bad, two));
  EXPECT_FALSE(lp->SetMatrixValues(pos_neg, two));
  EXPECT_FALSE(lp->SetMatrixValues(pos_ok, with_nan));
  EXPECT_FALSE(lp->last_error().empty());
  // Nothing was applied.
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_NEAR(lp->objective_value(), -5.0, kTol);
}

TEST(ClpBackendTest, CoefficientChangeMovesTheOptimum) {
  LpModel m = TwoByTwo();
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  // x + 3y <= 6 becomes x + y <= 6: now (0, 4) with objective -8.
  const int pos = PositionOf(m, 1, 1);
  const std::vector<int> positions = {pos};
  const std::vector<double> values = {1.0};
  ASSERT_TRUE(lp->SetMatrixValues(positions, values)) << lp->last_error();
  m.values[pos] = 1.0;
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -8.0, kTol);
  EXPECT_NEAR(lp->primal()[0], 0.0, kTol);
  EXPECT_NEAR(lp->primal()[1], 4.0, kTol);
  ExpectKkt(m, *lp);
}

TEST(ClpBackendTest, StructuralZerosKeepTheirPositions) {
  // Same LP as TwoByTwo plus a column z (cost -3) whose two entries are
  // structural zeros: z is unbounded until its coefficients are set.
  LpModel m = Dense({{1, 1, 0}, {1, 3, 0}}, {-1, -2, -3}, {0, 0, 0},
                    {kInf, kInf, 1}, {-kInf, -kInf}, {4, 6},
                    /*drop_zeros=*/false);
  ASSERT_EQ(m.values.size(), 6u);
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -5.0 - 3.0, kTol);  // z = 1 for free
  ExpectKkt(m, *lp);

  // z now uses capacity of row 0: x + y + 4z <= 4.
  const std::vector<int> z0 = {PositionOf(m, 0, 2)};
  const std::vector<double> four = {4.0};
  ASSERT_TRUE(lp->SetMatrixValues(z0, four));
  m.values[z0[0]] = 4.0;
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  ExpectKkt(m, *lp);
  const double with_z = lp->objective_value();

  // A later nonzero -> zero move and a value change in one call.
  const std::vector<int> two = {PositionOf(m, 1, 1), PositionOf(m, 0, 0)};
  const std::vector<double> vals = {0.0, 2.0};
  ASSERT_TRUE(lp->SetMatrixValues(two, vals));
  m.values[two[0]] = 0.0;
  m.values[two[1]] = 2.0;
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  ExpectKkt(m, *lp);

  // The positions still address the same entries: a fresh load of the same
  // arrays gives the same optimum.
  auto fresh = Loaded(m);
  ASSERT_EQ(fresh->Solve(Cold()), LpStatus::kOptimal);
  EXPECT_NEAR(lp->objective_value(), fresh->objective_value(), 1e-7);
  EXPECT_NE(lp->objective_value(), with_z);
}

TEST(ClpBackendTest, ManyCoefficientChangesMatchAFreshSolve) {
  LpModel m = RandomLp(11, 200, 300, 0.1);
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int round = 0; round < 3; ++round) {
    std::vector<int> positions;
    std::vector<double> values;
    for (int p = round; p < static_cast<int>(m.values.size()); p += 7) {
      // Every fifth touched entry becomes a structural zero, every eleventh
      // a value below CLP's small-element threshold (1e-20).
      double v = u(gen);
      if (positions.size() % 5 == 4) v = 0.0;
      if (positions.size() % 11 == 10) v = 1e-25;
      positions.push_back(p);
      values.push_back(v);
      m.values[p] = v;
    }
    ASSERT_TRUE(lp->SetMatrixValues(positions, values));
    ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
    ExpectKkt(m, *lp);
    auto fresh = Loaded(m);
    ASSERT_EQ(fresh->Solve(Cold()), LpStatus::kOptimal);
    EXPECT_NEAR(lp->objective_value(), fresh->objective_value(),
                1e-7 * (1 + std::fabs(fresh->objective_value())));
  }
}

// From 10 000 rows on the backend keeps CLP's work areas and factorization
// between solves and reuses them when only bounds or costs changed. Every
// kind of change is followed by a warm solve that must agree with a fresh
// backend's cold solve of the same LP, and be a certified optimum.
TEST(ClpBackendTest, LargeLpReSolvesMatchFreshSolves) {
  LpModel m = RandomLp(23, 10000, 2500, 0.05);
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  const auto expect_fresh = [&](const char* what) {
    ExpectKkt(m, *lp, 1e-6);
    auto fresh = Loaded(m);
    ASSERT_EQ(fresh->Solve(Cold()), LpStatus::kOptimal) << what;
    EXPECT_NEAR(lp->objective_value(), fresh->objective_value(),
                1e-7 * (1 + std::fabs(fresh->objective_value())))
        << what;
  };
  // Row bounds only (a second-order correction's kind of change).
  for (int i = 0; i < m.num_rows; i += 13) m.row_upper[i] *= 0.7;
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("row bounds");
  // Costs only (steering).
  for (int j = 0; j < m.num_cols; j += 3) m.objective[j] *= 1.5;
  ASSERT_TRUE(lp->SetObjective(m.objective));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("objective");
  // Column bounds only (a smaller trust region).
  for (int j = 0; j < m.num_cols; j += 2) m.col_upper[j] = 2.0;
  ASSERT_TRUE(lp->SetColumnBounds(m.col_lower, m.col_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("column bounds");
  // Matrix values, some of them to and from zero: the kept factorization
  // must not be used.
  std::vector<int> positions;
  std::vector<double> values;
  for (int p = 0; p < static_cast<int>(m.values.size()); p += 17) {
    const double v = m.values[p] == 0.0 ? 0.8 : (positions.size() % 4 == 3 ? 0.0 : m.values[p] * 1.3);
    positions.push_back(p);
    values.push_back(v);
    m.values[p] = v;
  }
  ASSERT_TRUE(lp->SetMatrixValues(positions, values));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("matrix values");
  // The same values again (relinearised at the same point), then bounds.
  ASSERT_TRUE(lp->SetMatrixValues(positions, values));
  for (int i = 1; i < m.num_rows; i += 11) m.row_upper[i] *= 1.2;
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("same matrix values and row bounds");
  // Releasing the kept state leaves the results as they were.
  const std::vector<double> x(lp->primal().begin(), lp->primal().end());
  const std::vector<double> y(lp->row_duals().begin(), lp->row_duals().end());
  const std::vector<double> d(lp->reduced_costs().begin(), lp->reduced_costs().end());
  lp->ReleaseWorkspace();
  lp->ReleaseWorkspace();  // twice is harmless
  EXPECT_EQ(std::vector<double>(lp->primal().begin(), lp->primal().end()), x);
  EXPECT_EQ(std::vector<double>(lp->row_duals().begin(), lp->row_duals().end()), y);
  EXPECT_EQ(std::vector<double>(lp->reduced_costs().begin(), lp->reduced_costs().end()), d);
  for (int j = 1; j < m.num_cols; j += 2) m.col_upper[j] = 3.0;
  ASSERT_TRUE(lp->SetColumnBounds(m.col_lower, m.col_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("after release");
  // A restored basis replaces the kept one.
  const LpBasis basis = lp->SaveBasis();
  for (int i = 2; i < m.num_rows; i += 7) m.row_upper[i] *= 0.9;
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  ASSERT_TRUE(lp->RestoreBasis(basis));
  for (int i = 3; i < m.num_rows; i += 7) m.row_upper[i] *= 0.9;
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  expect_fresh("restored basis");
}

TEST(ClpBackendTest, ColumnAndRowBoundChanges) {
  LpModel m = TwoByTwo();
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  // x <= 2: then y = 4/3 from x + 3y <= 6.
  m.col_upper[0] = 2.0;
  ASSERT_TRUE(lp->SetColumnBounds(m.col_lower, m.col_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->primal()[0], 2.0, kTol);
  EXPECT_NEAR(lp->primal()[1], 4.0 / 3.0, kTol);
  EXPECT_NEAR(lp->reduced_costs()[0], -1.0 + 2.0 / 3.0, kTol);
  ExpectKkt(m, *lp);
  // Row 1 becomes an equality x + 3y = 3 and x is free again:
  // -x - 2y = -3 + y on that row, so y = 0 and x = 3.
  m.col_lower[0] = -kInf;
  m.col_upper[0] = kInf;
  m.row_lower[1] = 3.0;
  m.row_upper[1] = 3.0;
  ASSERT_TRUE(lp->SetColumnBounds(m.col_lower, m.col_upper));
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->primal()[0], 3.0, kTol);
  EXPECT_NEAR(lp->primal()[1], 0.0, kTol);
  EXPECT_NEAR(lp->objective_value(), -3.0, kTol);
  ExpectKkt(m, *lp);
}

TEST(ClpBackendTest, ObjectiveChange) {
  LpModel m = TwoByTwo();
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  m.objective = {-3, -1};  // now (4, 0), objective -12
  ASSERT_TRUE(lp->SetObjective(m.objective));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -12.0, kTol);
  EXPECT_NEAR(lp->primal()[0], 4.0, kTol);
  ExpectKkt(m, *lp);
}

TEST(ClpBackendTest, SaveAndRestoreBasis) {
  const LpModel m = RandomLp(3, 200, 300, 0.0);
  auto lp = Loaded(m);
  EXPECT_TRUE(lp->SaveBasis().empty());  // nothing solved yet
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  const double optimum = lp->objective_value();
  const LpBasis basis = lp->SaveBasis();
  ASSERT_EQ(basis.col_status.size(), 300u);
  ASSERT_EQ(basis.row_status.size(), 200u);

  // Move to a different optimum, then go back through the saved basis.
  std::vector<double> c(m.objective);
  for (double& v : c) v = -v;
  ASSERT_TRUE(lp->SetObjective(c));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  ASSERT_TRUE(lp->SetObjective(m.objective));
  ASSERT_TRUE(lp->RestoreBasis(basis)) << lp->last_error();
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_EQ(lp->iterations(), 0) << "the restored basis is optimal";
  EXPECT_NEAR(lp->objective_value(), optimum, 1e-9);

  // Bases carry over to another backend holding the same model.
  auto other = Loaded(m);
  ASSERT_TRUE(other->RestoreBasis(basis));
  ASSERT_EQ(other->Solve({}), LpStatus::kOptimal);
  EXPECT_EQ(other->iterations(), 0);

  LpBasis bad = basis;
  bad.row_status.pop_back();
  EXPECT_FALSE(lp->RestoreBasis(bad));
  bad = basis;
  bad.col_status[0] = 9;
  EXPECT_FALSE(lp->RestoreBasis(bad));
  // An empty basis forgets the basis: the next solve is cold.
  ASSERT_TRUE(lp->RestoreBasis(LpBasis{}));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_GT(lp->iterations(), 0);
}

// A guessed starting basis in backend-neutral terms: the optimal basis
// itself needs no pivots; a wrong guess (singular, too many or too few
// basic variables) is repaired and the solve still ends at the optimum.
TEST(ClpBackendTest, StartingBasisGuess) {
  const LpModel m = RandomLp(5, 200, 300, 0.0);
  auto reference = Loaded(m);
  ASSERT_EQ(reference->Solve(Cold()), LpStatus::kOptimal);
  const double optimum = reference->objective_value();
  const int cold = reference->iterations();
  ASSERT_GT(cold, 0);

  // The optimal basis in BasisStatus terms (CLP's codes: 1 basic,
  // 2 at upper, 3 at lower, 5 fixed).
  const LpBasis optimal = reference->SaveBasis();
  const auto neutral = [](int code) {
    return code == 1 ? BasisStatus::kBasic : code == 2 ? BasisStatus::kAtUpper : BasisStatus::kAtLower;
  };
  std::vector<BasisStatus> cols(m.num_cols), rows(m.num_rows);
  std::transform(optimal.col_status.begin(), optimal.col_status.end(), cols.begin(), neutral);
  std::transform(optimal.row_status.begin(), optimal.row_status.end(), rows.begin(), neutral);

  auto lp = Loaded(m);
  ASSERT_TRUE(lp->SetStartingBasis(cols, rows)) << lp->last_error();
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), optimum, 1e-9 * (1.0 + std::fabs(optimum)));
  EXPECT_EQ(lp->iterations(), 0) << "the guess is the optimal basis";
  ExpectKkt(m, *lp);

  // Wrong guesses: every column basic and every row nonbasic (too many
  // basic variables); everything nonbasic (none basic); every row basic with
  // the columns at their upper bounds (a slack basis on the other side).
  const std::vector<std::vector<BasisStatus>> col_guesses = {
      std::vector<BasisStatus>(m.num_cols, BasisStatus::kBasic),
      std::vector<BasisStatus>(m.num_cols, BasisStatus::kAtLower),
      std::vector<BasisStatus>(m.num_cols, BasisStatus::kAtUpper)};
  const std::vector<std::vector<BasisStatus>> row_guesses = {
      std::vector<BasisStatus>(m.num_rows, BasisStatus::kAtUpper),
      std::vector<BasisStatus>(m.num_rows, BasisStatus::kAtLower),
      std::vector<BasisStatus>(m.num_rows, BasisStatus::kBasic)};
  for (std::size_t g = 0; g < col_guesses.size(); ++g) {
    auto other = Loaded(m);
    ASSERT_TRUE(other->SetStartingBasis(col_guesses[g], row_guesses[g]));
    ASSERT_EQ(other->Solve({}), LpStatus::kOptimal) << "guess " << g << ": " << other->last_error();
    EXPECT_NEAR(other->objective_value(), optimum, 1e-7 * (1.0 + std::fabs(optimum))) << "guess " << g;
    ExpectKkt(m, *other);
  }

  // Sizes must match.
  EXPECT_FALSE(lp->SetStartingBasis(std::span(cols).first(10), rows));
  EXPECT_FALSE(lp->last_error().empty());
}

// GetBasisStatus is SetStartingBasis's inverse: the statuses of a solved
// LP, given to a spawned backend holding the same model, need no pivots.
TEST(ClpBackendTest, BasisStatusCarriesOverToASpawnedBackend) {
  const LpModel m = RandomLp(6, 200, 300, 0.0);
  auto lp = Loaded(m);
  std::vector<BasisStatus> cols(m.num_cols), rows(m.num_rows);
  EXPECT_FALSE(lp->GetBasisStatus(cols, rows));  // nothing solved yet
  ASSERT_EQ(lp->Solve(Cold()), LpStatus::kOptimal);
  ASSERT_GT(lp->iterations(), 0);
  ASSERT_TRUE(lp->GetBasisStatus(cols, rows));
  EXPECT_EQ(std::count(cols.begin(), cols.end(), BasisStatus::kBasic) +
                std::count(rows.begin(), rows.end(), BasisStatus::kBasic),
            m.num_rows);
  EXPECT_FALSE(lp->GetBasisStatus(std::span(cols).first(10), rows));

  std::unique_ptr<LpBackend> other = lp->Spawn();
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(other->name(), "clp");
  ASSERT_TRUE(other->Load(m));
  ASSERT_TRUE(other->SetStartingBasis(cols, rows)) << other->last_error();
  ASSERT_EQ(other->Solve({}), LpStatus::kOptimal);
  EXPECT_EQ(other->iterations(), 0);
  EXPECT_NEAR(other->objective_value(), lp->objective_value(),
              1e-9 * (1.0 + std::fabs(lp->objective_value())));
}

// The point of the backend: after a small change, restarting from the old
// basis must be cheaper than solving the changed LP from scratch.
TEST(ClpBackendTest, WarmStartTakesFewerIterationsThanCold) {
  LpModel m = RandomLp(2024, 200, 300, 0.05);
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  const int first = lp->iterations();

  // Small change: tighten the ten tightest-activity rows by 10% and perturb
  // a handful of coefficients, as one SLP step would.
  const auto ax = RowActivity(m, lp->primal());
  std::vector<int> rows(m.num_rows);
  for (int i = 0; i < m.num_rows; ++i) rows[i] = i;
  std::sort(rows.begin(), rows.end(), [&](int a, int b) {
    return m.row_upper[a] - ax[a] < m.row_upper[b] - ax[b];
  });
  for (int k = 0; k < 10; ++k) m.row_upper[rows[k]] *= 0.9;
  ASSERT_TRUE(lp->SetRowBounds(m.row_lower, m.row_upper));
  std::vector<int> positions;
  std::vector<double> values;
  for (int p = 3; p < static_cast<int>(m.values.size()); p += 97) {
    m.values[p] *= 1.05;
    positions.push_back(p);
    values.push_back(m.values[p]);
  }
  ASSERT_TRUE(lp->SetMatrixValues(positions, values));

  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  const int warm = lp->iterations();
  const double warm_objective = lp->objective_value();
  ExpectKkt(m, *lp);

  auto fresh = Loaded(m);
  ASSERT_EQ(fresh->Solve(Cold()), LpStatus::kOptimal);
  const int cold = fresh->iterations();
  EXPECT_NEAR(warm_objective, fresh->objective_value(),
              1e-7 * (1 + std::fabs(warm_objective)));

  // warm_start = false on the warm backend is a genuine cold start too.
  ASSERT_EQ(lp->Solve(Cold()), LpStatus::kOptimal);
  const int cold_same_backend = lp->iterations();

  std::cout << "[ iters    ] first " << first << ", warm " << warm
            << ", cold (fresh backend) " << cold << ", cold (same backend) "
            << cold_same_backend << "\n";
  EXPECT_GT(warm, 0) << "the change should move the optimum";
  EXPECT_LT(warm, cold);
  EXPECT_LT(warm, cold_same_backend);
}

TEST(ClpBackendTest, IterationLimit) {
  const LpModel m = RandomLp(7, 200, 300, 0.0);
  auto lp = Loaded(m);
  LpSolveOptions o;
  o.iteration_limit = 5;
  EXPECT_EQ(lp->Solve(o), LpStatus::kLimit);
  EXPECT_LE(lp->iterations(), 5);
  EXPECT_FALSE(lp->last_error().empty());
  // Continuing from where the limit stopped finishes the job.
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  ExpectKkt(m, *lp);
}

TEST(ClpBackendTest, TimeLimit) {
  auto lp = Loaded(RandomLp(7, 200, 300, 0.0));
  LpSolveOptions o;
  o.time_limit = 0.0;
  EXPECT_EQ(lp->Solve(o), LpStatus::kLimit);
  o.time_limit = -1.0;
  EXPECT_EQ(lp->Solve(o), LpStatus::kError);
  EXPECT_FALSE(lp->last_error().empty());
}

TEST(ClpBackendTest, BarrierLeavesABasis) {
  const LpModel m = RandomLp(9, 200, 300, 0.1);
  auto lp = Loaded(m);
  ASSERT_EQ(lp->Solve(Cold(LpAlgorithm::kBarrier)), LpStatus::kOptimal)
      << lp->last_error();
  EXPECT_GT(lp->iterations(), 0);
  ExpectKkt(m, *lp, 1e-6);
  const LpBasis basis = lp->SaveBasis();
  ASSERT_FALSE(basis.empty());
  const int basic =
      static_cast<int>(std::count(basis.col_status.begin(),
                                  basis.col_status.end(), 1) +
                       std::count(basis.row_status.begin(),
                                  basis.row_status.end(), 1));
  EXPECT_EQ(basic, m.num_rows) << "crossover gives a basis";
  // The crossover basis is optimal for a dual simplex restart.
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  EXPECT_EQ(lp->iterations(), 0);
}

// Random sparse bases fill in badly under LU. The backend starts CLP's
// factorization areas at a fraction of CLP's size (kFactorizationAreaFactor
// in clp_backend.cpp); on this LP the fill outgrows them and CLP grows its
// area factor during the solve (0.5 -> 0.605 for the dual when the
// fraction was 0.5, seen with a temporary print), which must still end at
// a KKT point.
TEST(ClpBackendTest, FillHeavyBasisOutgrowsTheSmallAreas) {
  const LpModel m = RandomLp(7, 1000, 1000, 0.0, 10);
  for (LpAlgorithm a : {LpAlgorithm::kDual, LpAlgorithm::kPrimal}) {
    auto lp = Loaded(m);
    ASSERT_EQ(lp->Solve(Cold(a)), LpStatus::kOptimal) << lp->last_error();
    ExpectKkt(m, *lp);
  }
}

// CLP copies the basis into its U area before it checks any size, and U
// holds 2 f (3 basic + 3 E + 20 000) entries for E basis nonzeros: below
// f = 1/6 a basis of long columns does not fit. Here every column is dense
// (400 rows) and the solve starts from 400 of them basic, E = 160 000,
// more than a factor of 0.15 leaves room for (a crash inside CLP; with 0.1
// the 3e4-segment path LP crashed it too).
TEST(ClpBackendTest, DenseColumnsFitTheAreas) {
  constexpr int kRows = 400, kCols = 600;
  const LpModel m = RandomLp(3, kRows, kCols, 0.0, kRows);
  std::vector<BasisStatus> cols(kCols, BasisStatus::kAtLower), rows(kRows, BasisStatus::kAtUpper);
  std::fill(cols.begin(), cols.begin() + kRows, BasisStatus::kBasic);
  for (LpAlgorithm a : {LpAlgorithm::kDual, LpAlgorithm::kPrimal}) {
    auto lp = Loaded(m);
    ASSERT_TRUE(lp->SetStartingBasis(cols, rows)) << lp->last_error();
    LpSolveOptions warm;
    warm.algorithm = a;
    ASSERT_EQ(lp->Solve(warm), LpStatus::kOptimal) << lp->last_error();
    ExpectKkt(m, *lp);
  }
}

TEST(ClpBackendTest, RandomLpsSatisfyKkt) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const LpModel m = RandomLp(seed, 60, 90, 0.1);
    for (LpAlgorithm a : {LpAlgorithm::kDual, LpAlgorithm::kPrimal}) {
      auto lp = Loaded(m);
      ASSERT_EQ(lp->Solve(Cold(a)), LpStatus::kOptimal) << lp->last_error();
      ExpectKkt(m, *lp);
    }
  }
}

TEST(ClpBackendTest, ReloadReplacesTheModel) {
  auto lp = Loaded(RandomLp(1, 50, 80, 0.0));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal);
  const LpModel m = TwoByTwo();
  ASSERT_TRUE(lp->Load(m));
  ASSERT_EQ(lp->Solve({}), LpStatus::kOptimal) << lp->last_error();
  EXPECT_NEAR(lp->objective_value(), -5.0, kTol);
  EXPECT_EQ(lp->primal().size(), 2u);
  ExpectKkt(m, *lp);
}

}  // namespace
}  // namespace slp
