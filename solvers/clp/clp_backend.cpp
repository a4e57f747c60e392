// solvers/clp/clp_backend.cpp — the COIN-OR CLP implementation of
// slp::LpBackend (see slp/lp_backend.h).
//
// One ClpSimplex lives for the backend's lifetime; Load() fills it once and
// every later change is written into CLP's own arrays, so the basis (CLP's
// status array) survives and a re-solve is a genuine dual simplex restart.
//
// Matrix layout. CLP must not hold explicit zeros: it either deletes them
// (shifting every later element) or, if told to keep them, trips assertions
// in Debian's build (pricing and factorization assume nonzeros). So CLP's
// CoinPackedMatrix holds only the entries with |a| >= CLP's small-element
// value, in the caller's CSC order, and slot_[position] says where each
// LpModel position lives in it (-1 when it is currently zero). The CLP
// arrays are allocated with room for every structural entry, so when an
// entry moves between zero and nonzero we repack them in place at the next
// Solve (O(nnz), no allocation); otherwise SetMatrixValues is an O(1) store
// per entry.
//
// Below kKeepStateRows rows, solves run with CLP's default
// startFinishOptions (0): CLP rebuilds its work arrays, scaling, row copy
// and factorization from the model arrays on every solve, which is what
// makes writing straight into those arrays safe. From kKeepStateRows on,
// CLP keeps them after each dual solve (bit 1) and a re-solve after bound
// or cost changes only reuses them (bits 2 | 4). That is safe for the same
// reason: CLP's startup always rebuilds bounds and costs from the model
// arrays (createRim with what = 63), it reuses a factorization only while
// whatsChanged has MATRIX_SAME and BASIS_SAME (cleared by every matrix
// change and RestoreBasis), and a matrix change drops the row copy and the
// scale factors here (InvalidateMatrixCaches), so they are rebuilt.
#include <atomic>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ClpModel.hpp"
#include "ClpPackedMatrix.hpp"
#include "ClpSimplex.hpp"
#include "ClpFactorization.hpp"
#include "ClpSolve.hpp"
#include "CoinError.hpp"
#include "CoinFinite.hpp"
#include "CoinPackedMatrix.hpp"
#include "slp/lp_backend.h"

namespace slp {
namespace {

// Bounds at or beyond this magnitude are infinite, as in CLP itself (CLP's
// infinity is COIN_DBL_MAX; OSI's getInfinity() for CLP is the same).
constexpr double kInfiniteBound = 1e30;
// CLP asserts |c_j| < 1e25 when it builds its work arrays (createRim; an
// abort in Debian's build, found by fuzz_nl): such a cost is refused.
constexpr double kMaxCost = 1e25;
bool CostInRange(double c) { return std::isfinite(c) && std::fabs(c) < kMaxCost; }

double ToClpBound(double value) {
  if (value >= kInfiniteBound) return COIN_DBL_MAX;
  if (value <= -kInfiniteBound) return -COIN_DBL_MAX;
  return value;
}

// CLP refactorizes the basis after this many pivots. Its default, 200, is
// meant for small LPs (CLP's own initialSolve raises it with the row count,
// but dual() called directly keeps it). Refactorizing costs O(rows) on the
// path LPs, so at 200 the cost per pivot grew with the LP's size and LU
// factorization took ~40 % of a 3e4-segment solve. Measured (pathplan solve,
// same ET on every path): 1e4 segments (4e4 rows) 8.4/7.5/7.2 s ->
// 6.0/5.6/5.1 s on seeds 1-3; 3e4 segments 50.1 s -> 26.7 s; the cold first
// LP at 3e4, 61 000 pivots: 9.5 s -> 1.9 s; 1e5 segments (seed 1) 245 s,
// peak memory 584 MB (the fifth session's benchmark: 829 s, 566 MB).
// 20 sqrt(rows) and 40 sqrt(rows) were no better; below 400 rows the rule
// keeps CLP's 200 (no change).
int FactorizationFrequency(int rows) {
  return std::max(200, static_cast<int>(10.0 * std::sqrt(static_cast<double>(rows))));
}

// From this many rows on, CLP's work areas, row copy, scaling and
// factorization are kept between solves, so that a re-solve after bound or
// cost changes only (the trust region's steering and second-order LPs,
// about half of its LPs) skips rebuilding them. A 0-pivot re-solve at 3e4
// segments (1.2e5 rows) costs 36 ms with the rebuild and 7.5 ms without
// (stand-alone CLP driver). Smaller LPs rebuild on every solve as before:
// there the rebuild is cheap, and a kept state changes which of several
// optimal vertices CLP returns, so every small path (the test suite, the
// validation set) would take another course for no gain in time.
constexpr int kKeepStateRows = 10000;

// CLP sizes its LU factorization's element areas from the basis: U gets
// 2 (3 basic + 3 nonzeros + 20 000) entries and L half that, times this
// factor (its default 1; it doubles the factor itself and factorizes again
// when the areas overflow, and grows it by 10 % when updates run out of
// room). The path LPs' bases are nearly triangular and fill in little, so
// a third of the areas still holds every factorization and its updates.
// Measured (pathplan solve, the same iterations, LPs and ET): 3e4 segments
// peak RSS 251 -> 208 MB and 1e5 814 -> 683 MB at 0.5; 0.3 then lowered
// the 1e5 benchmark's peaks (seeds 1-8) by 11-20 MB on average, with the
// same courses and times, though not on every path (alone, two of eight
// seeds peaked 18-20 MB higher, and 0.25 gave seed 6 a higher peak than
// 0.3: where a block falls against glibc's mmap threshold moves a peak as
// much as the areas' size does). The factor must stay above 1/6:
// CLP copies the basis (nonzeros + basic slacks, E entries) into U before
// it checks any size, and U holds 2 f (3 basic + 3 E + 20 000) >= E only
// for f > 1/6 whatever the basis; at 0.1 it wrote past the area (a crash).
constexpr double kFactorizationAreaFactor = 0.3;

// CLP basis status codes are ClpSimplex::Status, 0 (isFree) .. 5 (isFixed).
constexpr int kMaxStatusCode = ClpSimplex::isFixed;

// A fresh ClpSimplex per Load keeps no state of the previous model, but its
// constructor builds CLP's whole message table (ClpMessage: 11 % of the
// paper example's solve time, 3-4 objects per solve). A copy of an empty,
// never-used model is the same fresh object with the table copied in one
// block. One prototype per thread, so no two threads ever read one object.
class RimClpSimplex final : public ClpSimplex {
 public:
  explicit RimClpSimplex(const ClpSimplex& rhs) : ClpSimplex(rhs) {}
  // Frees the work areas and factorization a solve with startFinishOptions
  // bit 1 kept.
  void ReleaseWorkAreas() { deleteRim(2); }
};

std::unique_ptr<RimClpSimplex> NewClpSimplex() {
  thread_local const ClpSimplex prototype = [] {
    ClpSimplex m;
    m.setLogLevel(0);
    return m;
  }();
  return std::make_unique<RimClpSimplex>(prototype);
}

class ClpBackend final : public LpBackend {
 public:
  ClpBackend() = default;
  ClpBackend(const ClpBackend&) = delete;
  ClpBackend& operator=(const ClpBackend&) = delete;

  bool Load(const LpModel& model) override;
  bool SetObjective(std::span<const double> c) override;
  bool SetColumnBounds(std::span<const double> lower,
                       std::span<const double> upper) override;
  bool SetRowBounds(std::span<const double> lower,
                    std::span<const double> upper) override;
  bool SetMatrixValues(std::span<const int> positions,
                       std::span<const double> values) override;
  LpStatus Solve(const LpSolveOptions& options) override;

  std::span<const double> primal() const override {
    return Span(model_->primalColumnSolution(), num_cols_);
  }
  std::span<const double> row_duals() const override {
    return Span(model_->dualRowSolution(), num_rows_);
  }
  std::span<const double> reduced_costs() const override {
    return Span(model_->dualColumnSolution(), num_cols_);
  }
  double objective_value() const override { return model_->objectiveValue(); }
  int iterations() const override { return iterations_; }

  void ReleaseWorkspace() override;
  LpBasis SaveBasis() const override;
  bool RestoreBasis(const LpBasis& basis) override;
  bool SetStartingBasis(std::span<const BasisStatus> cols,
                        std::span<const BasisStatus> rows) override;
  bool GetBasisStatus(std::span<BasisStatus> cols, std::span<BasisStatus> rows) const override;
  std::unique_ptr<LpBackend> Spawn() const override;

  const std::string& last_error() const override { return last_error_; }
  std::string name() const override { return "clp"; }

 private:
  // CLP's result arrays are read in place (no copy); they exist once loaded.
  std::span<const double> Span(const double* data, int size) const {
    if (!loaded_ || data == nullptr) return {};
    return {data, static_cast<size_t>(size)};
  }

  bool Fail(std::string message) {
    last_error_ = std::move(message);
    return false;
  }
  // Runs body, turning any exception into false with last_error() set.
  template <class Body>
  bool Guarded(const char* what, Body&& body);

  bool ValidateModel(const LpModel& model);
  bool ValidateBounds(const char* what, std::span<const double> lower,
                      std::span<const double> upper, int size);
  void WriteColumnBounds(std::span<const double> lower,
                         std::span<const double> upper);
  void WriteRowBounds(std::span<const double> lower,
                      std::span<const double> upper);
  void MarkChanged(unsigned int same_bits) {
    model_->setWhatsChanged(model_->whatsChanged() & ~same_bits);
  }

  bool StoredInClp(double value) const {
    return std::fabs(value) >= small_element_;
  }
  CoinBigIndex PackNonzeros(double* element, int* index, CoinBigIndex* start,
                            int* length);
  void InstallMatrix();
  void RepackMatrix();
  bool LayoutIntact() const;
  void PrepareMatrix();
  void InvalidateMatrixCaches();

  void SetLimits(const LpSolveOptions& options);
  void RunAlgorithm(LpAlgorithm algorithm);
  LpStatus MapStatus();
  LpStatus SolveUnguarded(const LpSolveOptions& options);
  void DumpIfAsked();
  static void ReturnFreedMemory();

  // A fresh object for every Load, so that no state of the previous model
  // (of other dimensions) can reach the next one.
  std::unique_ptr<RimClpSimplex> model_ = NewClpSimplex();
  bool loaded_ = false;
  int num_cols_ = 0;
  int num_rows_ = 0;
  // The caller's CSC structure and current values, kept so that entries
  // returning from zero can be put back into CLP's matrix.
  std::vector<CoinBigIndex> col_start_;
  std::vector<int> row_index_;
  std::vector<double> values_;
  std::vector<CoinBigIndex> slot_;  // position -> CLP element index or -1
  double small_element_ = 1e-20;    // CLP deletes |a| below this itself
  // CLP's matrix as installed by us; owned by *model_. Compared after every
  // solve so that a CLP-side reallocation can never go unnoticed.
  ClpPackedMatrix* clp_matrix_ = nullptr;
  const double* clp_elements_ = nullptr;
  CoinBigIndex stored_count_ = 0;
  bool pattern_dirty_ = false;   // an entry moved between zero and nonzero
  bool matrix_changed_ = false;  // values changed since the last solve
  bool has_basis_ = false;       // status array holds a basis worth reusing
  bool keep_state_ = false;      // keep CLP's state between solves (large LPs)
  bool state_kept_ = false;      // CLP holds work areas and factorization
  bool state_reusable_ = false;  // ... of the optimal basis of the last solve
  int iterations_ = 0;
  std::string last_error_;
};

template <class Body>
bool ClpBackend::Guarded(const char* what, Body&& body) {
  try {
    return body();
  } catch (const CoinError& e) {
    return Fail(std::string(what) + ": CLP error in " + e.className() +
                "::" + e.methodName() + ": " + e.message());
  } catch (const std::exception& e) {
    return Fail(std::string(what) + ": " + e.what());
  } catch (...) {
    return Fail(std::string(what) + ": unknown exception");
  }
}

// ---------------------------------------------------------------- Load

bool ClpBackend::ValidateModel(const LpModel& m) {
  if (m.num_cols < 0 || m.num_rows < 0)
    return Fail("Load: negative num_cols or num_rows");
  const auto n = static_cast<size_t>(m.num_cols);
  if (m.objective.size() != n)
    return Fail("Load: objective has " + std::to_string(m.objective.size()) +
                " entries, expected " + std::to_string(n));
  for (size_t j = 0; j < n; ++j)
    if (!CostInRange(m.objective[j]))
      return Fail("Load: objective[" + std::to_string(j) + "] = " +
                  std::to_string(m.objective[j]) + " is not finite or beyond CLP's 1e25");
  if (!ValidateBounds("Load: column", m.col_lower, m.col_upper, m.num_cols) ||
      !ValidateBounds("Load: row", m.row_lower, m.row_upper, m.num_rows))
    return false;
  if (m.col_start.size() != n + 1 || m.col_start[0] != 0)
    return Fail("Load: col_start must have num_cols + 1 entries, from 0");
  const auto nnz = static_cast<size_t>(m.col_start[n]);
  if (m.col_start[n] < 0 || m.row_index.size() != nnz ||
      m.values.size() != nnz)
    return Fail("Load: col_start[num_cols], row_index and values disagree");
  for (int j = 0; j < m.num_cols; ++j)
    if (m.col_start[j + 1] < m.col_start[j])
      return Fail("Load: col_start decreases at column " + std::to_string(j));
  // mark[r] == j + 1 once row r was seen in column j: duplicates would be
  // merged by CLP, which would shift every later position.
  std::vector<int> mark(static_cast<size_t>(m.num_rows), 0);
  for (int j = 0; j < m.num_cols; ++j) {
    for (int p = m.col_start[j]; p < m.col_start[j + 1]; ++p) {
      const int r = m.row_index[p];
      if (r < 0 || r >= m.num_rows)
        return Fail("Load: row_index[" + std::to_string(p) + "] out of range");
      if (mark[r] == j + 1)
        return Fail("Load: duplicate entry (row " + std::to_string(r) +
                    ", column " + std::to_string(j) + ")");
      mark[r] = j + 1;
      if (!std::isfinite(m.values[p]))
        return Fail("Load: values[" + std::to_string(p) + "] is not finite");
    }
  }
  return true;
}

bool ClpBackend::ValidateBounds(const char* what,
                                std::span<const double> lower,
                                std::span<const double> upper, int size) {
  const auto n = static_cast<size_t>(size);
  if (lower.size() != n || upper.size() != n)
    return Fail(std::string(what) + " bounds have sizes " +
                std::to_string(lower.size()) + "/" +
                std::to_string(upper.size()) + ", expected " +
                std::to_string(n));
  for (size_t i = 0; i < n; ++i) {
    // lower > upper is a legal (infeasible) LP; NaN or +inf lower is not.
    // CLP reads |b| >= 1e30 as infinite: a lower bound of +1e30 or an upper
    // bound of -1e30 would be an infinite bound of the wrong sign, on which
    // CLP's primal (an assert in Debian's build) aborts the process.
    if (std::isnan(lower[i]) || std::isnan(upper[i]) || lower[i] >= kInfiniteBound ||
        upper[i] <= -kInfiniteBound)
      return Fail(std::string(what) + " bound " + std::to_string(i) +
                  " is NaN or an infinite bound of the wrong sign (|bound| >= 1e30 is "
                  "infinite): lower " + std::to_string(lower[i]) + ", upper " +
                  std::to_string(upper[i]));
  }
  return true;
}

bool ClpBackend::Load(const LpModel& model) {
  return Guarded("Load", [&] {
    if (!ValidateModel(model)) return false;
    loaded_ = false;
    num_cols_ = model.num_cols;
    num_rows_ = model.num_rows;
    col_start_.assign(model.col_start.begin(), model.col_start.end());
    row_index_ = model.row_index;
    values_ = model.values;
    slot_.assign(values_.size(), -1);

    // Load the rim with an empty matrix; the real matrix goes in through
    // InstallMatrix so that we control its layout and capacity. Bounds and
    // costs are written afterwards so +-inf maps to COIN_DBL_MAX in one place.
    clp_matrix_ = nullptr;  // loadProblem deletes the old one
    const std::vector<CoinBigIndex> empty_start(num_cols_ + 1, 0);
    const int no_index = 0;
    const double no_value = 0.0;
    model_ = NewClpSimplex();
    model_->loadProblem(num_cols_, num_rows_, empty_start.data(), &no_index,
                       &no_value, nullptr, nullptr, nullptr, nullptr, nullptr);
    model_->setLogLevel(0);
    model_->setOptimizationDirection(1.0);
    model_->factorization()->areaFactor(kFactorizationAreaFactor);
    small_element_ = model_->getSmallElementValue();
    std::copy(model.objective.begin(), model.objective.end(),
              model_->objective());
    WriteColumnBounds(model.col_lower, model.col_upper);
    WriteRowBounds(model.row_lower, model.row_upper);
    InstallMatrix();
    has_basis_ = false;
    keep_state_ = num_rows_ >= kKeepStateRows;
    state_kept_ = state_reusable_ = false;
    iterations_ = 0;
    loaded_ = true;
    return true;
  });
}

// ------------------------------------------------------------ matrix

// Writes the entries CLP may hold, in CSC order, and records their slots.
CoinBigIndex ClpBackend::PackNonzeros(double* element, int* index,
                                      CoinBigIndex* start, int* length) {
  CoinBigIndex k = 0;
  for (int j = 0; j < num_cols_; ++j) {
    start[j] = k;
    for (CoinBigIndex p = col_start_[j]; p < col_start_[j + 1]; ++p) {
      if (!StoredInClp(values_[p])) {
        slot_[p] = -1;
        continue;
      }
      element[k] = values_[p];
      index[k] = row_index_[p];
      slot_[p] = k++;
    }
    length[j] = static_cast<int>(k - start[j]);
  }
  start[num_cols_] = k;
  return k;
}

// Builds CLP's matrix with capacity for every structural entry and hands it
// to the model (which takes ownership). The basis is kept.
void ClpBackend::InstallMatrix() {
  const CoinBigIndex capacity = static_cast<CoinBigIndex>(values_.size());
  auto element = std::make_unique<double[]>(std::max<CoinBigIndex>(capacity, 1));
  auto index = std::make_unique<int[]>(std::max<CoinBigIndex>(capacity, 1));
  auto start = std::make_unique<CoinBigIndex[]>(num_cols_ + 1);
  auto length = std::make_unique<int[]>(std::max(num_cols_, 1));
  const CoinBigIndex count =
      PackNonzeros(element.get(), index.get(), start.get(), length.get());

  auto packed = std::make_unique<CoinPackedMatrix>();
  double* e = element.release();
  int* i = index.release();
  CoinBigIndex* s = start.release();
  int* l = length.release();
  // assignMatrix adopts the new[] arrays; maxsize records their capacity.
  packed->assignMatrix(true, num_rows_, num_cols_, count, e, i, s, l,
                       num_cols_, std::max<CoinBigIndex>(capacity, 1));
  auto matrix = std::make_unique<ClpPackedMatrix>(packed.release());
  matrix->checkGaps();
  clp_matrix_ = matrix.release();
  model_->replaceMatrix(clp_matrix_, true);
  clp_elements_ = clp_matrix_->getElements();
  stored_count_ = count;
  pattern_dirty_ = false;
  matrix_changed_ = true;
}

// Re-packs after zero <-> nonzero moves, inside the arrays InstallMatrix
// sized for the full structure.
void ClpBackend::RepackMatrix() {
  CoinPackedMatrix* packed = clp_matrix_->getPackedMatrix();
  const CoinBigIndex count = PackNonzeros(
      packed->getMutableElements(), packed->getMutableIndices(),
      packed->getMutableVectorStarts(), packed->getMutableVectorLengths());
  packed->setNumElements(count);
  clp_matrix_->checkGaps();
  stored_count_ = count;
  pattern_dirty_ = false;
  matrix_changed_ = true;
}

// True while CLP still uses our matrix object and arrays unchanged in size,
// i.e. slot_ is valid. O(1).
bool ClpBackend::LayoutIntact() const {
  if (clp_matrix_ == nullptr || model_->clpMatrix() != clp_matrix_)
    return false;
  const CoinPackedMatrix* packed = clp_matrix_->getPackedMatrix();
  return packed != nullptr && packed->getElements() == clp_elements_ &&
         packed->getNumElements() == stored_count_ && !packed->hasGaps();
}

void ClpBackend::PrepareMatrix() {
  if (!LayoutIntact())
    InstallMatrix();
  else if (pattern_dirty_)
    RepackMatrix();
  if (matrix_changed_) InvalidateMatrixCaches();
}

// CLP rebuilds these in every solve started with startFinishOptions 0, and
// none were seen alive between solves in 1.17.6; dropping any that exist
// makes sure no copy with old coefficients can be used.
void ClpBackend::InvalidateMatrixCaches() {
  MarkChanged(MATRIX_SAME);
  if (model_->rowCopy() != nullptr) model_->setNewRowCopy(nullptr);
  if (model_->clpScaledMatrix() != nullptr) model_->setClpScaledMatrix(nullptr);
  if ((clp_matrix_->flags() & 8) != 0) clp_matrix_->releaseSpecialColumnCopy();
  // CLP computes scale factors only when it has none, so without this the
  // factors of the first LP judged every later one. After the Jacobian had
  // changed (blend-time columns grown to ~3e3 from ~1), CLP's dual
  // tolerance in that stale scaling accepted a vertex whose true reduced
  // cost was 1: the trust region stopped on a 45-segment path 25 s (3.7e-5)
  // above the optimum, which a fresh CLP model of the same LP found. On 2000
  // validation paths: converged 1594 -> 1680, stalled 345 -> 225, but
  // iteration limit 58 -> 95 and +10 % solve time.
  model_->setRowScale(nullptr);
  model_->setColumnScale(nullptr);
  matrix_changed_ = false;
}

bool ClpBackend::SetMatrixValues(std::span<const int> positions,
                                 std::span<const double> values) {
  if (!loaded_) return Fail("SetMatrixValues: no model loaded");
  if (positions.size() != values.size())
    return Fail("SetMatrixValues: positions and values differ in size");
  const auto nnz = static_cast<CoinBigIndex>(values_.size());
  // Validate everything first so a bad call changes nothing.
  for (size_t k = 0; k < positions.size(); ++k) {
    if (positions[k] < 0 || positions[k] >= nnz)
      return Fail("SetMatrixValues: position " + std::to_string(positions[k]) +
                  " out of range");
    if (!std::isfinite(values[k]))
      return Fail("SetMatrixValues: value for position " +
                  std::to_string(positions[k]) + " is not finite");
  }
  const bool intact = LayoutIntact();
  double* element = intact ? clp_matrix_->getMutableElements() : nullptr;
  bool changed = false;
  for (size_t k = 0; k < positions.size(); ++k) {
    const int p = positions[k];
    const double v = values[k];
    if (keep_state_ && values_[p] == v) continue;  // e.g. relinearised at the same point
    changed = true;
    values_[p] = v;
    const CoinBigIndex slot = slot_[p];
    const bool store = StoredInClp(v);
    if (intact && slot >= 0 && store)
      element[slot] = v;  // the common case: O(1), in place
    else if (slot >= 0 || store)
      pattern_dirty_ = true;
  }
  if (changed || !keep_state_) matrix_changed_ = true;
  return true;
}

// ----------------------------------------------------- objective, bounds

bool ClpBackend::SetObjective(std::span<const double> c) {
  if (!loaded_) return Fail("SetObjective: no model loaded");
  if (c.size() != static_cast<size_t>(num_cols_))
    return Fail("SetObjective: size " + std::to_string(c.size()) +
                ", expected " + std::to_string(num_cols_));
  for (size_t j = 0; j < c.size(); ++j)
    if (!CostInRange(c[j]))
      return Fail("SetObjective: c[" + std::to_string(j) + "] = " + std::to_string(c[j]) +
                  " is not finite or beyond CLP's 1e25");
  std::copy(c.begin(), c.end(), model_->objective());
  MarkChanged(OBJECTIVE_SAME);
  return true;
}

void ClpBackend::WriteColumnBounds(std::span<const double> lower,
                                   std::span<const double> upper) {
  double* lo = model_->columnLower();
  double* up = model_->columnUpper();
  for (size_t j = 0; j < lower.size(); ++j) {
    lo[j] = ToClpBound(lower[j]);
    up[j] = ToClpBound(upper[j]);
  }
  MarkChanged(COLUMN_LOWER_SAME | COLUMN_UPPER_SAME);
}

void ClpBackend::WriteRowBounds(std::span<const double> lower,
                                std::span<const double> upper) {
  double* lo = model_->rowLower();
  double* up = model_->rowUpper();
  for (size_t i = 0; i < lower.size(); ++i) {
    lo[i] = ToClpBound(lower[i]);
    up[i] = ToClpBound(upper[i]);
  }
  MarkChanged(ROW_LOWER_SAME | ROW_UPPER_SAME);
}

bool ClpBackend::SetColumnBounds(std::span<const double> lower,
                                 std::span<const double> upper) {
  if (!loaded_) return Fail("SetColumnBounds: no model loaded");
  if (!ValidateBounds("SetColumnBounds: column", lower, upper, num_cols_))
    return false;
  WriteColumnBounds(lower, upper);
  return true;
}

bool ClpBackend::SetRowBounds(std::span<const double> lower,
                              std::span<const double> upper) {
  if (!loaded_) return Fail("SetRowBounds: no model loaded");
  if (!ValidateBounds("SetRowBounds: row", lower, upper, num_rows_))
    return false;
  WriteRowBounds(lower, upper);
  return true;
}

// ------------------------------------------------------------- solve

void ClpBackend::SetLimits(const LpSolveOptions& options) {
  model_->setMaximumIterations(options.iteration_limit);
  // CLP stores the limit as an absolute deadline taken when it is set, so
  // it is set immediately before each solve. Wall clock, not CPU time.
  const bool timed = options.time_limit < kInfiniteBound;
  model_->setMaximumWallSeconds(timed ? options.time_limit : -1.0);
  model_->setMaximumSeconds(-1.0);
}

// Solves with startFinishOptions 0 (the file comment): primal, barrier,
// and dual below kKeepStateRows. The second session kept CLP's state for
// every LP and the validator's process died of heap corruption (seed
// 8000001 from path 85 000; small LPs, which now never keep it).
void ClpBackend::RunAlgorithm(LpAlgorithm algorithm) {
  switch (algorithm) {
    case LpAlgorithm::kPrimal:
      model_->primal();
      return;
    case LpAlgorithm::kBarrier: {
      // ClpSolve rather than ClpSimplex::barrier() so presolve stays off
      // (positions and basis refer to this model), no SIGINT handler is
      // installed and the matrix is never swapped for a +-1 matrix.
      // Crossover (on by default for useBarrier) leaves a basis.
      ClpSolve solve;
      solve.setSolveType(ClpSolve::useBarrier);
      solve.setPresolveType(ClpSolve::presolveOff);
      solve.setSpecialOption(2, 1);  // no interrupt handling
      solve.setSpecialOption(3, 1);  // no +-1 matrix
      model_->initialSolve(solve);
      return;
    }
    case LpAlgorithm::kAuto:  // dual both warm and from the slack basis
    case LpAlgorithm::kDual:
      model_->dual();
      return;
  }
}

LpStatus ClpBackend::MapStatus() {
  const int status = model_->status();
  const int secondary = model_->secondaryStatus();
  switch (status) {
    case 0:
      return LpStatus::kOptimal;
    case 1:
      last_error_ = "CLP: primal infeasible";
      return LpStatus::kInfeasible;
    case 2:
      last_error_ = "CLP: dual infeasible (unbounded)";
      return LpStatus::kUnbounded;
    case 3:
      last_error_ = secondary == 9 ? "CLP: time limit reached after "
                                   : "CLP: iteration limit reached after ";
      last_error_ += std::to_string(iterations_) + " iterations";
      return LpStatus::kLimit;
    default:
      last_error_ = "CLP: stopped with status " + std::to_string(status) +
                    " (secondary " + std::to_string(secondary) +
                    "), numerical difficulties";
      return LpStatus::kError;
  }
}

// SLP_CLP_DUMP=PREFIX writes every LP, before it is solved, as
// PREFIX-<n>.mps (a debugging aid: replay it with clp or any LP solver).
void ClpBackend::DumpIfAsked() {
  static const char* prefix = std::getenv("SLP_CLP_DUMP");
  if (prefix == nullptr || *prefix == '\0') return;
  static std::atomic<int> counter{0};
  const std::string file = std::string(prefix) + "-" + std::to_string(counter++) + ".mps";
  model_->writeMps(file.c_str(), 0, 2);
}

LpStatus ClpBackend::SolveUnguarded(const LpSolveOptions& options) {
  if (!loaded_) {
    last_error_ = "Solve: no model loaded";
    return LpStatus::kError;
  }
  if (options.iteration_limit < 0 || std::isnan(options.time_limit) ||
      options.time_limit < 0.0) {
    last_error_ = "Solve: negative iteration or time limit";
    return LpStatus::kError;
  }
  const bool warm = options.warm_start && has_basis_;
  const bool dual = options.algorithm == LpAlgorithm::kDual || options.algorithm == LpAlgorithm::kAuto;
  const bool keep = keep_state_ && dual;
  // Same matrix, same basis as the last optimal dual solve, only bounds or
  // costs changed: reuse CLP's work areas, row copy, scaling and
  // factorization (startFinishOptions 2 | 4). Anything else rebuilds them.
  const bool reuse = keep && state_reusable_ && warm && !matrix_changed_ && !pattern_dirty_ &&
                     LayoutIntact();
  PrepareMatrix();
  if (!warm) model_->allSlackBasis(true);
  SetLimits(options);
  model_->setFactorizationFrequency(FactorizationFrequency(num_rows_));
  DumpIfAsked();
  state_kept_ = state_reusable_ = false;
  if (keep) {
    state_kept_ = true;  // bit 1: CLP keeps them after this solve
    model_->dual(0, reuse ? 1 | 2 | 4 : 1);
  } else {
    RunAlgorithm(options.algorithm);
  }
  iterations_ = model_->numberIterations();
  has_basis_ = model_->statusExists();
  const LpStatus status = MapStatus();
  state_reusable_ = state_kept_ && status == LpStatus::kOptimal;
  return status;
}

LpStatus ClpBackend::Solve(const LpSolveOptions& options) {
  LpStatus status = LpStatus::kError;
  const bool ok = Guarded("Solve", [&] {
    status = SolveUnguarded(options);
    return true;
  });
  if (!ok) {
    // CLP's state after an exception is unknown: next time start cold.
    has_basis_ = false;
    state_reusable_ = false;
    status = LpStatus::kError;
  }
  return status;
}

// Hands the heap pages CLP's kept state occupied back to the system. They
// are free but resident, and what runs next (the polish's SPQR, whose large
// blocks glibc always maps afresh) cannot reuse them: at 1e5 path segments
// the solve's peak was CLP's freed state plus SPQR's. Measured on the 1e5
// seed-1 benchmark: peak 626 -> 581 MB, the same course; the pages are
// faulted in again by the next rebuilding LP (kept state only: LPs of
// kKeepStateRows rows or more).
void ClpBackend::ReturnFreedMemory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

// Frees the work areas and factorization a solve kept (startFinishOptions
// bit 1). CLP's deleteRim unscales the solution into the model arrays once
// more: primal values and reduced costs come out the same, but the row duals
// are scaled in place and would be scaled twice, so they are put back.
void ClpBackend::ReleaseWorkspace() {
  if (!state_kept_) return;
  (void)Guarded("ReleaseWorkspace", [&] {
    const double* dual = model_->dualRowSolution();
    std::vector<double> saved(dual, dual + num_rows_);
    model_->ReleaseWorkAreas();
    std::copy(saved.begin(), saved.end(), model_->dualRowSolution());
    // The low bits say "work arrays exist" to CLP's setters.
    model_->setWhatsChanged(model_->whatsChanged() & ~0xffffU);
    return true;
  });
  state_kept_ = state_reusable_ = false;
  ReturnFreedMemory();
}

// ------------------------------------------------------------- basis

LpBasis ClpBackend::SaveBasis() const {
  LpBasis basis;
  if (!loaded_ || !has_basis_ || !model_->statusExists()) return basis;
  basis.col_status.resize(static_cast<size_t>(num_cols_));
  basis.row_status.resize(static_cast<size_t>(num_rows_));
  for (int j = 0; j < num_cols_; ++j)
    basis.col_status[j] = static_cast<int>(model_->getColumnStatus(j));
  for (int i = 0; i < num_rows_; ++i)
    basis.row_status[i] = static_cast<int>(model_->getRowStatus(i));
  return basis;
}

// An empty basis (both vectors empty) forgets the basis: the next solve
// starts from slacks. Otherwise CLP repairs a singular or wrongly sized
// basic set itself when it factorizes.
bool ClpBackend::RestoreBasis(const LpBasis& basis) {
  if (!loaded_) return Fail("RestoreBasis: no model loaded");
  if (basis.col_status.empty() && basis.row_status.empty()) {
    has_basis_ = false;
    return true;
  }
  if (basis.col_status.size() != static_cast<size_t>(num_cols_) ||
      basis.row_status.size() != static_cast<size_t>(num_rows_))
    return Fail("RestoreBasis: basis sizes do not match the model");
  auto bad = [](int s) { return s < 0 || s > kMaxStatusCode; };
  if (std::any_of(basis.col_status.begin(), basis.col_status.end(), bad) ||
      std::any_of(basis.row_status.begin(), basis.row_status.end(), bad))
    return Fail("RestoreBasis: status code outside 0..5");
  return Guarded("RestoreBasis", [&] {
    if (!model_->statusExists()) model_->createStatus();
    // Whole bytes are written so flags left from the last solve (fake
    // bounds, flagged variables) are cleared too.
    unsigned char* status = model_->statusArray();
    for (int j = 0; j < num_cols_; ++j)
      status[j] = static_cast<unsigned char>(basis.col_status[j]);
    for (int i = 0; i < num_rows_; ++i)
      status[num_cols_ + i] = static_cast<unsigned char>(basis.row_status[i]);
    MarkChanged(BASIS_SAME);
    has_basis_ = true;
    state_reusable_ = false;
    return true;
  });
}

bool ClpBackend::SetStartingBasis(std::span<const BasisStatus> cols,
                                  std::span<const BasisStatus> rows) {
  if (cols.size() != static_cast<size_t>(num_cols_) ||
      rows.size() != static_cast<size_t>(num_rows_))
    return Fail("SetStartingBasis: sizes do not match the model");
  const auto code = [](BasisStatus s) {
    switch (s) {
      case BasisStatus::kBasic: return static_cast<int>(ClpSimplex::basic);
      case BasisStatus::kAtLower: return static_cast<int>(ClpSimplex::atLowerBound);
      case BasisStatus::kAtUpper: return static_cast<int>(ClpSimplex::atUpperBound);
    }
    return static_cast<int>(ClpSimplex::basic);
  };
  LpBasis basis;
  basis.col_status.resize(cols.size());
  basis.row_status.resize(rows.size());
  std::transform(cols.begin(), cols.end(), basis.col_status.begin(), code);
  std::transform(rows.begin(), rows.end(), basis.row_status.begin(), code);
  return RestoreBasis(basis);
}

bool ClpBackend::GetBasisStatus(std::span<BasisStatus> cols, std::span<BasisStatus> rows) const {
  if (!loaded_ || !has_basis_ || !model_->statusExists() ||
      cols.size() != static_cast<size_t>(num_cols_) || rows.size() != static_cast<size_t>(num_rows_))
    return false;
  const auto neutral = [](ClpSimplex::Status s) {
    switch (s) {
      case ClpSimplex::basic: return BasisStatus::kBasic;
      case ClpSimplex::atUpperBound: return BasisStatus::kAtUpper;
      default: return BasisStatus::kAtLower;
    }
  };
  for (int j = 0; j < num_cols_; ++j) cols[j] = neutral(model_->getColumnStatus(j));
  for (int i = 0; i < num_rows_; ++i) rows[i] = neutral(model_->getRowStatus(i));
  return true;
}

std::unique_ptr<LpBackend> ClpBackend::Spawn() const { return std::make_unique<ClpBackend>(); }

}  // namespace

std::unique_ptr<LpBackend> MakeClpBackend() {
  return std::make_unique<ClpBackend>();
}

}  // namespace slp
