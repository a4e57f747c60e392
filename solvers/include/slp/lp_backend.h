// slp/lp_backend.h — the narrow LP interface the SLP engine solves through.
//
// A backend holds one sparse LP
//
//     minimise    c^T x
//     subject to  row_lower <= A x <= row_upper
//                 col_lower <= x   <= col_upper
//
// loaded once. Between solves the engine changes only the objective, the
// bounds and matrix values at positions that were in the loaded structure,
// then solves again warm from the previous basis (a dual simplex restart
// after bound changes). Structure never changes after Load().
//
// The matrix is given in compressed sparse column (CSC) form; SetMatrixValues
// addresses entries by their position in that CSC value array, so an update
// costs O(changed entries) with no searching.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace slp {

/// Result of an LP solve (the model status). Call errors are kError.
enum class LpStatus {
  kOptimal,     ///< An optimal basic solution is available.
  kInfeasible,  ///< The LP has no feasible point.
  kUnbounded,   ///< The objective is unbounded below.
  kLimit,       ///< Iteration or time limit hit; no optimal point.
  kError,       ///< The backend failed (numerical trouble, exception).
};

[[nodiscard]] const char* ToString(LpStatus status);

/// A sparse LP in CSC form. All vectors are sized at Load() time.
struct LpModel {
  int num_cols = 0;                 ///< Number of columns (variables).
  int num_rows = 0;                 ///< Number of rows.
  std::vector<double> objective;    ///< c, length num_cols.
  std::vector<double> col_lower;    ///< Length num_cols; -inf allowed.
  std::vector<double> col_upper;    ///< Length num_cols; +inf allowed.
  std::vector<double> row_lower;    ///< Length num_rows; -inf allowed.
  std::vector<double> row_upper;    ///< Length num_rows; +inf allowed.
  std::vector<int> col_start;       ///< CSC starts, length num_cols + 1.
  std::vector<int> row_index;       ///< CSC row indices, length nnz.
  std::vector<double> values;       ///< CSC values, length nnz. Zeros are
                                    ///< kept as structural entries.
};

/// Which simplex variant a solve uses.
enum class LpAlgorithm {
  kAuto,    ///< Dual simplex when warm, otherwise the backend's choice.
  kDual,    ///< Dual simplex.
  kPrimal,  ///< Primal simplex.
  kBarrier, ///< Interior point (followed by crossover to a basis).
};

/// Per-solve settings.
struct LpSolveOptions {
  LpAlgorithm algorithm = LpAlgorithm::kAuto;  ///< Simplex variant.
  bool warm_start = true;        ///< Start from the current basis if any.
  int iteration_limit = 1000000; ///< Simplex iteration cap per solve.
  double time_limit = 1e30;      ///< Seconds per solve.
};

/// Backend-neutral status of a column or row in a starting basis
/// (SetStartingBasis). A row's status refers to its activity.
enum class BasisStatus { kBasic, kAtLower, kAtUpper };

/// An opaque saved basis (status per column and per row).
struct LpBasis {
  std::vector<int> col_status;  ///< Backend-specific status codes.
  std::vector<int> row_status;  ///< Backend-specific status codes.
  [[nodiscard]] bool empty() const { return col_status.empty(); }
};

class LpBackend {
 public:
  virtual ~LpBackend() = default;

  /// Loads a model, replacing any previous one. Returns false (and sets
  /// last_error()) on inconsistent sizes or non-finite coefficients.
  [[nodiscard]] virtual bool Load(const LpModel& model) = 0;

  /// Replaces the whole objective vector (length num_cols).
  [[nodiscard]] virtual bool SetObjective(std::span<const double> c) = 0;
  /// Replaces all column bounds.
  [[nodiscard]] virtual bool SetColumnBounds(std::span<const double> lower,
                                             std::span<const double> upper) = 0;
  /// Replaces all row bounds.
  [[nodiscard]] virtual bool SetRowBounds(std::span<const double> lower,
                                          std::span<const double> upper) = 0;
  /// Sets matrix values at the given positions of the loaded CSC value array.
  [[nodiscard]] virtual bool SetMatrixValues(std::span<const int> positions,
                                             std::span<const double> values) = 0;

  /// Solves the current model.
  [[nodiscard]] virtual LpStatus Solve(const LpSolveOptions& options) = 0;

  // Results of the last Solve (valid when it returned kOptimal). Signs:
  // c = A^T y + d at an optimum, with y = row_duals() and d = reduced_costs()
  // (y_i >= 0 on a row at its lower bound, <= 0 at its upper bound).
  [[nodiscard]] virtual std::span<const double> primal() const = 0;
  [[nodiscard]] virtual std::span<const double> row_duals() const = 0;
  [[nodiscard]] virtual std::span<const double> reduced_costs() const = 0;
  [[nodiscard]] virtual double objective_value() const = 0;
  /// Simplex (or barrier) iterations of the last Solve.
  [[nodiscard]] virtual int iterations() const = 0;

  /// Frees what the backend keeps between solves to make a re-solve cheap
  /// (CLP: its work areas and factorization). The last solve's results stay
  /// readable and the next solve rebuilds what it needs; callers use it
  /// before memory-hungry work between solves. Default: nothing is kept.
  virtual void ReleaseWorkspace() {}

  [[nodiscard]] virtual LpBasis SaveBasis() const = 0;
  [[nodiscard]] virtual bool RestoreBasis(const LpBasis& basis) = 0;
  /// Sets a guessed starting basis for the next solve, in backend-neutral
  /// terms (the caller's guess of the active set). The guess may be singular
  /// or have the wrong number of basic variables: the backend repairs it.
  /// Returns false if unsupported (the default) or on a size mismatch; the
  /// next solve then starts as it would have.
  [[nodiscard]] virtual bool SetStartingBasis(std::span<const BasisStatus> cols,
                                              std::span<const BasisStatus> rows) {
    (void)cols;
    (void)rows;
    return false;
  }

  /// The current basis in backend-neutral terms (the inverse of
  /// SetStartingBasis: a nonbasic variable between its bounds, free or
  /// fixed, counts as at its lower bound). Returns false if unsupported
  /// (the default), on a size mismatch or when there is no basis.
  [[nodiscard]] virtual bool GetBasisStatus(std::span<BasisStatus> cols,
                                            std::span<BasisStatus> rows) const {
    (void)cols;
    (void)rows;
    return false;
  }

  /// A new, empty backend of the same kind and settings, for side LPs
  /// that must not disturb this one's model and basis (the windows of
  /// TrustRegionOptions::first_lp_windows). Default: none (nullptr).
  [[nodiscard]] virtual std::unique_ptr<LpBackend> Spawn() const { return nullptr; }

  /// Text of the last failure.
  [[nodiscard]] virtual const std::string& last_error() const = 0;
  /// Backend name, e.g. "clp".
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Creates a COIN-OR CLP backend.
[[nodiscard]] std::unique_ptr<LpBackend> MakeClpBackend();

}  // namespace slp
