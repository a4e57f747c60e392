// lp_windows.cpp — a starting basis for a long LP from small window LPs
// (LinearizedLp::WindowBasis).
//
// The path problem's LP is a chain: each segment time meets only the rows
// of its own two blends. Solved cold at 1e5 segments, CLP's dual simplex
// needs ~67 000 pivots at ~77 us each (every pivot prices and updates
// vectors as long as the LP), while the same pivots inside LPs of a few
// thousand columns cost a few microseconds each. Each window LP is the full
// LP restricted to a run of columns, the rest held at the current point, so
// it is feasible whenever the full one is at that point (the elastic
// columns of the window's rows absorb any violation) and bounded (the box).
// Its basis is right wherever the window's margin keeps the seam away.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "lp_subproblem.h"
#include "sparse_kkt.h"

namespace slp::internal {
namespace {

/// Columns in breadth-first order over "shares a row", each component from
/// its lowest-numbered column.
std::vector<int> BreadthFirstOrder(const NlpModel& model, const ColumnEntries& columns) {
  const int n = model.n();
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& rstart = model.row_entry_start();
  const std::vector<int>& rentries = model.row_entries();
  std::vector<char> seen_col(static_cast<std::size_t>(n), 0);
  std::vector<char> seen_row(static_cast<std::size_t>(model.m()), 0);
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(n));
  for (int root = 0; root < n; ++root) {
    if (seen_col[root]) continue;
    seen_col[root] = 1;
    order.push_back(root);
    for (std::size_t head = order.size() - 1; head < order.size(); ++head) {
      const int j = order[head];
      for (int e = columns.start[j]; e < columns.start[j + 1]; ++e) {
        const int i = pat.rows[columns.entries[e]];
        if (seen_row[i]) continue;
        seen_row[i] = 1;
        for (int r = rstart[i]; r < rstart[i + 1]; ++r) {
          const int c = pat.cols[rentries[r]];
          if (!seen_col[c]) {
            seen_col[c] = 1;
            order.push_back(c);
          }
        }
      }
    }
  }
  return order;
}

}  // namespace

bool LinearizedLp::WindowBasis(const EvaluatedPoint& p, std::span<const double> gradient,
                               double weight, double penalty, int window_columns, int margin,
                               WindowStart start, WindowBasisStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = model_.n(), m = model_.m();
  if (window_columns <= 0 || margin < 0 || n < 2 * window_columns ||
      static_cast<int>(p.x.size()) != n || p.jacobian.size() != model_.pattern().size() ||
      static_cast<int>(gradient.size()) != n)
    return false;
  std::unique_ptr<LpBackend> side = backend_.Spawn();
  if (!side) return false;
  const SparsityPattern& pat = model_.pattern();
  const std::vector<int>& rstart = model_.row_entry_start();
  const std::vector<int>& rentries = model_.row_entries();
  const ColumnEntries columns(model_);
  const std::vector<int> order = BreadthFirstOrder(model_, columns);
  std::vector<int> position(static_cast<std::size_t>(n));
  for (int q = 0; q < n; ++q) position[order[q]] = q;
  // Elastic columns by row (elastic_row_ is in row order).
  std::vector<int> elastic_start(static_cast<std::size_t>(m) + 1, 0);
  for (int r : elastic_row_) ++elastic_start[r + 1];
  for (int i = 0; i < m; ++i) elastic_start[i + 1] += elastic_start[i];
  // A row belongs to the window holding its first column in that order.
  std::vector<int> anchor(static_cast<std::size_t>(m), n);
  for (int i = 0; i < m; ++i)
    for (int r = rstart[i]; r < rstart[i + 1]; ++r)
      anchor[i] = std::min(anchor[i], position[pat.cols[rentries[r]]]);

  // Every column basic and every row basic is the guess where no window
  // says otherwise (rows without entries).
  std::vector<BasisStatus> col_status(static_cast<std::size_t>(num_cols_), BasisStatus::kAtLower);
  std::fill(col_status.begin(), col_status.begin() + n, BasisStatus::kBasic);
  std::vector<BasisStatus> row_status(static_cast<std::size_t>(m), BasisStatus::kBasic);

  // Each window starts from the crash guess (first LP) or the current
  // basis (a relinearized LP) restricted to it: CLP's full LP from the
  // crash guess ends at a vertex whose later warm starts are cheap, and the
  // windows should pick the same kind; after a relinearization the last
  // optimal basis is nearly right, as it is for the full LP's warm start.
  std::vector<BasisStatus> start_cols, start_rows;
  bool have_start = false;  // a start basis for the windows
  if (start == WindowStart::kCrash) {
    have_start = CrashStatuses(p, start_cols, start_rows);
  } else if (start == WindowStart::kCurrentBasis) {
    start_cols.resize(static_cast<std::size_t>(num_cols_));
    start_rows.resize(static_cast<std::size_t>(m));
    have_start = backend_.GetBasisStatus(start_cols, start_rows);
  }
  std::vector<int> local_col(static_cast<std::size_t>(n), -1), local_row(static_cast<std::size_t>(m), -1);
  std::vector<int> window_cols, window_rows;
  std::vector<BasisStatus> wcol, wrow;
  WindowBasisStats s;
  const int num_windows = (n + window_columns - 1) / window_columns;
  for (int w = 0; w < num_windows; ++w) {
    const int core_begin = w * window_columns, core_end = std::min(n, core_begin + window_columns);
    const int begin = std::max(0, core_begin - margin), end = std::min(n, core_end + margin);
    window_cols.assign(order.begin() + begin, order.begin() + end);
    window_rows.clear();
    for (std::size_t c = 0; c < window_cols.size(); ++c) {
      const int j = window_cols[c];
      local_col[j] = static_cast<int>(c);
      for (int e = columns.start[j]; e < columns.start[j + 1]; ++e) {
        const int i = pat.rows[columns.entries[e]];
        if (local_row[i] < 0) {
          local_row[i] = static_cast<int>(window_rows.size());
          window_rows.push_back(i);
        }
      }
    }
    const int nx = static_cast<int>(window_cols.size()), nr = static_cast<int>(window_rows.size());
    int ne = 0;
    for (int i : window_rows) ne += elastic_start[i + 1] - elastic_start[i];

    LpModel lp;
    lp.num_cols = nx + ne;
    lp.num_rows = nr;
    lp.objective.assign(static_cast<std::size_t>(nx + ne), penalty);
    lp.col_lower.assign(static_cast<std::size_t>(nx + ne), 0.0);
    lp.col_upper.assign(static_cast<std::size_t>(nx + ne), kInfinity);
    lp.col_start.assign(static_cast<std::size_t>(nx + ne) + 1, 0);
    for (int c = 0; c < nx; ++c) {
      const int j = window_cols[c];
      lp.objective[c] = weight * gradient[j];
      lp.col_lower[c] = box_lower_[j];
      lp.col_upper[c] = box_upper_[j];
      lp.col_start[c + 1] = lp.col_start[c] + (columns.start[j + 1] - columns.start[j]);
      for (int e = columns.start[j]; e < columns.start[j + 1]; ++e) {
        const int k = columns.entries[e];
        lp.row_index.push_back(local_row[pat.rows[k]]);
        lp.values.push_back(p.jacobian[k]);
      }
    }
    int c = nx;
    for (int i : window_rows)
      for (int q = elastic_start[i]; q < elastic_start[i + 1]; ++q, ++c) {
        lp.col_start[c + 1] = lp.col_start[c] + 1;
        lp.row_index.push_back(local_row[i]);
        lp.values.push_back(elastic_sign_[q]);
      }
    // Row bounds less the columns held outside the window.
    lp.row_lower.resize(static_cast<std::size_t>(nr));
    lp.row_upper.resize(static_cast<std::size_t>(nr));
    for (int r = 0; r < nr; ++r) {
      const int i = window_rows[r];
      long double held = 0.0L;
      for (int e = rstart[i]; e < rstart[i + 1]; ++e) {
        const int k = rentries[e];
        if (local_col[pat.cols[k]] < 0)
          held += static_cast<long double>(p.jacobian[k]) * p.x[pat.cols[k]];
      }
      lp.row_lower[r] = std::isfinite(row_lower_[i]) ? static_cast<double>(row_lower_[i] - held) : -kInfinity;
      lp.row_upper[r] = std::isfinite(row_upper_[i]) ? static_cast<double>(row_upper_[i] - held) : kInfinity;
    }

    LpSolveOptions cold;
    cold.warm_start = have_start;
    cold.algorithm = LpAlgorithm::kDual;
    wcol.resize(static_cast<std::size_t>(nx + ne));
    wrow.resize(static_cast<std::size_t>(nr));
    bool loaded = side->Load(lp);
    if (loaded && have_start) {
      for (int q = 0; q < nx; ++q) wcol[q] = start_cols[window_cols[q]];
      int ec = nx;
      for (int r = 0; r < nr; ++r) {
        const int i = window_rows[r];
        wrow[r] = start_rows[i];
        for (int q = elastic_start[i]; q < elastic_start[i + 1]; ++q) wcol[ec++] = start_cols[n + q];
      }
      (void)side->SetStartingBasis(wcol, wrow);
    }
    const bool solved = loaded && side->Solve(cold) == LpStatus::kOptimal;
    const bool have = solved && side->GetBasisStatus(wcol, wrow);
    if (have) {
      ++s.windows;
      s.pivots += side->iterations();
      for (int q = 0; q < nx; ++q)
        if (position[window_cols[q]] >= core_begin && position[window_cols[q]] < core_end)
          col_status[window_cols[q]] = wcol[q];
      int ec = nx;
      for (int r = 0; r < nr; ++r) {
        const int i = window_rows[r];
        const int count = elastic_start[i + 1] - elastic_start[i];
        if (anchor[i] >= core_begin && anchor[i] < core_end) {
          row_status[i] = wrow[r];
          for (int q = 0; q < count; ++q) col_status[n + elastic_start[i] + q] = wcol[ec + q];
        }
        ec += count;
      }
    }
    for (int j : window_cols) local_col[j] = -1;
    for (int i : window_rows) local_row[i] = -1;
    if (!have) return false;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats != nullptr) *stats = s;
  // The windows' work is LP work: it counts in this LP's time and pivots.
  seconds_ += s.seconds;
  total_iterations_ += static_cast<int>(s.pivots);
  return backend_.SetStartingBasis(col_status, row_status);
}

}  // namespace slp::internal
