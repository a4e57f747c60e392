// sparse_kkt.h (internal) — sparse building blocks shared by the KKT polish
// (polish.cpp) and the trust region's second-order step (eqp_step.cpp):
// coordinate -> compressed columns, a scoped cholmod_common, an equilibrated
// SPQR solve of a square (possibly rank-deficient) system (band-ordered and
// damped for long chains), a CHOLMOD
// Cholesky that reports "not positive definite", and the coloured
// finite-difference Hessian of a Lagrangian.
#pragma once

#include <SuiteSparseQR.hpp>

#include <span>
#include <vector>

#include "nlp_model.h"

namespace slp::internal {

/// cholmod_common with start/finish tied to scope.
class CholmodCommon {
 public:
  CholmodCommon() {
    cholmod_l_start(&cc_);
    cc_.print = 0;
  }
  ~CholmodCommon() { cholmod_l_finish(&cc_); }
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &cc_; }

 private:
  cholmod_common cc_;
};

/// A matrix entry in coordinate form (duplicates are summed).
struct SparseEntry {
  long long col, row;
  double v;
};

/// Compressed columns of the coordinate entries (dim x dim), duplicates
/// summed, zeros dropped, rows sorted within each column.
void ToCompressedColumns(long long dim, const std::vector<SparseEntry>& ent,
                         std::vector<SuiteSparse_long>& colp,
                         std::vector<SuiteSparse_long>& rowi, std::vector<double>& val);

/// How SolveSquareQr orders and solves.
struct SquareQrOptions {
  /// Systems of at least this many unknowns whose column graph is a chain
  /// (every breadth-first level at most 64 columns wide, as on a path) are
  /// solved in breadth-first (band) column order, which SPQR then takes as
  /// it is, and damped (see SolveSquareQr); smaller or other systems get
  /// SPQR's fill-reducing order (COLAMD) and its basic solution. On the
  /// 1e5-segment seed-6 path COLAMD's ordering alone was 9.7 % of the whole
  /// solve, the band order's 1.0 %.
  long long band_min_dim = 20000;
};

/// Least-squares solution (SPQR) of the square system given by `ent` (dim
/// x dim) and rhs, after equilibrating rows (inf norm) and columns
/// (2-norm). A band-ordered system (see SquareQrOptions) is damped: u
/// minimizes |K u - b|^2 + delta^2 |u|^2, delta = 1e-9, by the QR of [K;
/// delta I]. On a rank-deficient K (the polish's KKT systems are, by 4-305
/// at 1e5 path segments) that is the minimum-norm solution to within
/// rounding whatever the column order, where SPQR's basic solution depends
/// on the order; the damping's bias is delta^2 / s^2 on a direction of
/// singular value s. Other systems get SPQR's basic solution. False on
/// failure or a non-finite solution. Takes `ent` (move it in) and frees it,
/// and its own compressed copy, before SPQR factorizes: held through the
/// factorization they were 40 bytes per entry of the polish's peak (37 MB
/// at 3e4 path segments).
[[nodiscard]] bool SolveSquareQr(long long dim, std::vector<SparseEntry> ent,
                                 const std::vector<double>& rhs, std::vector<double>& solution,
                                 const SquareQrOptions& options = {});

/// Column -> pattern entries of a model's Jacobian.
struct ColumnEntries {
  explicit ColumnEntries(const NlpModel& model);
  std::vector<int> start, entries;
};

/// `seeds` and every column within `rings` rows of them (ring r + 1: the
/// columns sharing a row with ring r), sorted.
[[nodiscard]] std::vector<int> ColumnsWithin(const NlpModel& model, const std::vector<int>& seeds,
                                             int rings);

/// Finite-difference Hessian of L = weight f - sum_i y_i g_i over the
/// columns with fpos[j] >= 0 (fpos maps a column to its index in the
/// result). Columns are coloured so that no nonlinear row with y_i != 0
/// contains two columns of a colour; a nonlinear objective (weight != 0) is
/// taken as dense (one colour per column).
class FdHessian {
 public:
  FdHessian(const NlpModel& model, const ColumnEntries& columns);
  /// Colours the columns in `free_cols` (fpos their positions, -1 for the
  /// others); returns the number of colours (derivative evaluations).
  int Colour(const std::vector<int>& free_cols, const std::vector<int>& fpos,
             std::span<const double> y, double weight);
  /// Appends (H + H^T)/2 at p (values and derivatives) to h, in fpos
  /// indices (unsummed entries). False if an evaluation failed.
  [[nodiscard]] bool Evaluate(const EvaluatedPoint& p, std::span<const double> y, double weight,
                              std::vector<SparseEntry>& h) const;
  [[nodiscard]] int colours() const { return num_colours_; }

 private:
  const NlpModel& model_;
  const ColumnEntries& columns_;
  std::vector<int> free_, fpos_, colour_;
  std::vector<char> curved_row_;
  bool dense_objective_ = false;
  int num_colours_ = 0;
};

}  // namespace slp::internal
