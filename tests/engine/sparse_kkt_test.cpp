// Tests of slp::internal::SolveSquareQr, the least-squares solve of the
// polish's and the second-order step's square KKT systems: exact on a
// full-rank system in SPQR's fill-reducing order and in the band order
// that long paths get; in the band order (damped) the minimum-norm
// solution of a rank-deficient system, whatever the order of the unknowns.
#include "sparse_kkt.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace {

using slp::internal::SolveSquareQr;
using slp::internal::SparseEntry;
using slp::internal::SquareQrOptions;

// A square system with its dense copy (for reference solutions).
struct System {
  long long dim = 0;
  std::vector<SparseEntry> entries;
  Eigen::MatrixXd dense;
};

// A diagonally dominant tridiagonal system (a chain, as a path's KKT
// system is) of dim unknowns; with `duplicates`, every 10th column from
// column 5 on is made a copy of its left neighbour: the rank falls by one
// per copy.
System Chain(long long dim, bool duplicates, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> off(-1.0, 1.0);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(dim, dim);
  for (long long i = 0; i < dim; ++i) {
    k(i, i) = 4.0 + off(rng);
    if (i > 0) k(i, i - 1) = off(rng);
    if (i + 1 < dim) k(i, i + 1) = off(rng);
  }
  if (duplicates)
    for (long long c = 5; c < dim; c += 10) k.col(c) = k.col(c - 1);
  System s;
  s.dim = dim;
  s.dense = k;
  for (long long c = 0; c < dim; ++c)
    for (long long r = 0; r < dim; ++r)
      if (k(r, c) != 0.0) s.entries.push_back({c, r, k(r, c)});
  return s;
}

// The same system with its unknowns relabelled: new unknown perm[j] is old
// unknown j.
System Relabelled(const System& s, const std::vector<long long>& perm) {
  System t;
  t.dim = s.dim;
  t.dense = Eigen::MatrixXd::Zero(s.dim, s.dim);
  for (const SparseEntry& e : s.entries) {
    t.entries.push_back({perm[e.col], e.row, e.v});
    t.dense(e.row, perm[e.col]) = e.v;
  }
  return t;
}

std::vector<double> Solve(const System& s, const std::vector<double>& rhs,
                          const SquareQrOptions& options) {
  std::vector<double> u;
  EXPECT_TRUE(SolveSquareQr(s.dim, s.entries, rhs, u, options));
  return u;
}

double MaxDiff(const std::vector<double>& a, const Eigen::VectorXd& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::abs(a[i] - b(static_cast<Eigen::Index>(i))));
  return worst;
}

// The band order (and the damped solve) forced on for a small system.
SquareQrOptions BandOrder() {
  SquareQrOptions band;
  band.band_min_dim = 1;
  return band;
}

// The two ways SolveSquareQr can take: SPQR's fill-reducing order and basic
// solution (the default below 20 000 unknowns), the damped band order.
std::vector<SquareQrOptions> BothOrders() { return {SquareQrOptions{}, BandOrder()}; }

TEST(SolveSquareQr, SolvesAFullRankSystem) {
  const System s = Chain(300, /*duplicates=*/false, 1);
  Eigen::VectorXd x(s.dim);
  for (long long i = 0; i < s.dim; ++i) x(i) = std::sin(0.1 * static_cast<double>(i)) + 2.0;
  const Eigen::VectorXd b = s.dense * x;
  const std::vector<double> rhs(b.data(), b.data() + b.size());
  for (const SquareQrOptions& options : BothOrders())
    EXPECT_LT(MaxDiff(Solve(s, rhs, options), x), 1e-10) << "band_min_dim " << options.band_min_dim;
}

TEST(SolveSquareQr, BandOrderGivesARankDeficientSystemItsMinimumNormSolution) {
  const System s = Chain(300, /*duplicates=*/true, 2);
  Eigen::VectorXd x(s.dim);
  for (long long i = 0; i < s.dim; ++i) x(i) = std::cos(0.07 * static_cast<double>(i));
  const Eigen::VectorXd b = s.dense * x;  // consistent
  const std::vector<double> rhs(b.data(), b.data() + b.size());
  const Eigen::VectorXd min_norm = s.dense.completeOrthogonalDecomposition().solve(b);
  ASSERT_LT((s.dense * min_norm - b).lpNorm<Eigen::Infinity>(), 1e-10);
  // A basic solution puts each duplicated pair's sum on one of the two
  // unknowns; the minimum-norm one splits it evenly.
  const std::vector<double> u = Solve(s, rhs, BandOrder());
  EXPECT_LT(MaxDiff(u, min_norm), 1e-7);
  const Eigen::VectorXd ue = Eigen::Map<const Eigen::VectorXd>(u.data(), s.dim);
  EXPECT_LT((s.dense * ue - b).lpNorm<Eigen::Infinity>(), 1e-8);
  // SPQR's basic solution (the default here) also solves the system.
  const std::vector<double> basic = Solve(s, rhs, SquareQrOptions{});
  const Eigen::VectorXd be = Eigen::Map<const Eigen::VectorXd>(basic.data(), s.dim);
  EXPECT_LT((s.dense * be - b).lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(SolveSquareQr, BandOrderSolutionDoesNotDependOnTheOrderOfTheUnknowns) {
  const System s = Chain(400, /*duplicates=*/true, 3);
  Eigen::VectorXd x(s.dim);
  for (long long i = 0; i < s.dim; ++i) x(i) = 1.0 + 0.01 * static_cast<double>(i % 7);
  const Eigen::VectorXd b = s.dense * x;  // consistent
  const std::vector<double> rhs(b.data(), b.data() + b.size());
  std::vector<long long> perm(static_cast<std::size_t>(s.dim));
  std::iota(perm.begin(), perm.end(), 0LL);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(4));
  const System t = Relabelled(s, perm);
  const std::vector<double> u = Solve(s, rhs, BandOrder());
  const std::vector<double> v = Solve(t, rhs, BandOrder());
  ASSERT_EQ(u.size(), v.size());
  double worst = 0.0;
  for (std::size_t j = 0; j < u.size(); ++j)
    worst = std::max(worst, std::abs(u[j] - v[static_cast<std::size_t>(perm[j])]));
  // Rounding along the dependent directions is amplified up to 1/(2 delta)
  // there (3.4e-7 seen); a basic solution moves each duplicated pair's sum
  // from one unknown to the other (2.1 with the damping off).
  EXPECT_LT(worst, 1e-6);
}

TEST(SolveSquareQr, RefusesBadInput) {
  const System s = Chain(20, /*duplicates=*/false, 5);
  std::vector<double> u;
  EXPECT_FALSE(SolveSquareQr(0, {}, {}, u));
  EXPECT_FALSE(SolveSquareQr(s.dim, s.entries, std::vector<double>(5, 1.0), u));
  std::vector<SparseEntry> bad = s.entries;
  bad[3].v = std::numeric_limits<double>::quiet_NaN();
  for (const SquareQrOptions& options : BothOrders())
    EXPECT_FALSE(SolveSquareQr(s.dim, bad, std::vector<double>(20, 1.0), u, options));
}

}  // namespace
