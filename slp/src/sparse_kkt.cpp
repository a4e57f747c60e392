// sparse_kkt.cpp — see sparse_kkt.h.
#include "sparse_kkt.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace slp::internal {

void ToCompressedColumns(long long dim, const std::vector<SparseEntry>& ent,
                         std::vector<SuiteSparse_long>& colp,
                         std::vector<SuiteSparse_long>& rowi, std::vector<double>& val) {
  std::vector<SuiteSparse_long> start(dim + 1, 0);
  for (const SparseEntry& e : ent) ++start[e.col + 1];
  for (long long c = 0; c < dim; ++c) start[c + 1] += start[c];
  std::vector<std::pair<SuiteSparse_long, double>> bucket(ent.size());
  {
    std::vector<SuiteSparse_long> fill(start.begin(), start.end() - 1);
    for (const SparseEntry& e : ent) bucket[fill[e.col]++] = {e.row, e.v};
  }
  colp.assign(dim + 1, 0);
  rowi.clear();
  val.clear();
  rowi.reserve(ent.size());
  val.reserve(ent.size());
  for (long long c = 0; c < dim; ++c) {
    auto first = bucket.begin() + start[c], last = bucket.begin() + start[c + 1];
    std::sort(first, last, [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto it = first; it != last;) {
      const SuiteSparse_long r = it->first;
      double v = 0.0;
      for (; it != last && it->first == r; ++it) v += it->second;
      if (v != 0.0) {
        rowi.push_back(r);
        val.push_back(v);
      }
    }
    colp[c + 1] = static_cast<SuiteSparse_long>(rowi.size());
  }
}

namespace {

// A breadth-first level wider than this: not a chain; COLAMD's ordering.
constexpr std::size_t kBandOrderMaxLevel = 64;
// The damped solve: delta on every equilibrated column (each of 2-norm 1),
// and SPQR's drop tolerance below it, so that SPQR keeps every column and
// the damping, not its rank detection, settles the dependent directions.
// Its bias on a direction of singular value s is delta^2 / s^2: 1e-18 / s^2,
// below the polish's 1e-12 residual target for every s above 1e-3.
constexpr double kDamping = 1e-9;
constexpr double kDampedDropTol = 1e-11;

// Columns in breadth-first order over "shares a row" (each component from
// its lowest column); false if dim < min_dim or some level is wide.
bool BandOrder(long long dim, long long min_dim, const std::vector<SuiteSparse_long>& colp,
               const std::vector<SuiteSparse_long>& rowi, std::vector<SuiteSparse_long>& perm) {
  if (dim < min_dim) return false;
  std::vector<SuiteSparse_long> rp(dim + 1, 0), rc(rowi.size());
  for (const SuiteSparse_long r : rowi) ++rp[r + 1];
  for (long long r = 0; r < dim; ++r) rp[r + 1] += rp[r];
  {
    std::vector<SuiteSparse_long> fill(rp.begin(), rp.end() - 1);
    for (long long c = 0; c < dim; ++c)
      for (SuiteSparse_long e = colp[c]; e < colp[c + 1]; ++e) rc[fill[rowi[e]]++] = c;
  }
  std::vector<char> seen_col(dim, 0), seen_row(dim, 0);
  perm.clear();
  perm.reserve(dim);
  for (long long root = 0; root < dim; ++root) {
    if (seen_col[root]) continue;
    seen_col[root] = 1;
    perm.push_back(root);
    // Level by level: [level_begin, level_end) is the current level.
    for (std::size_t level_begin = perm.size() - 1; level_begin < perm.size();) {
      const std::size_t level_end = perm.size();
      if (level_end - level_begin > kBandOrderMaxLevel) return false;
      for (std::size_t h = level_begin; h < level_end; ++h) {
        const SuiteSparse_long c = perm[h];
        for (SuiteSparse_long e = colp[c]; e < colp[c + 1]; ++e) {
          const SuiteSparse_long r = rowi[e];
          if (seen_row[r]) continue;
          seen_row[r] = 1;
          for (SuiteSparse_long q = rp[r]; q < rp[r + 1]; ++q)
            if (!seen_col[rc[q]]) {
              seen_col[rc[q]] = 1;
              perm.push_back(rc[q]);
            }
        }
      }
      level_begin = level_end;
    }
  }
  return true;
}

}  // namespace

bool SolveSquareQr(long long dim, std::vector<SparseEntry> ent, const std::vector<double>& rhs,
                   std::vector<double>& solution, const SquareQrOptions& options) {
  if (dim <= 0 || static_cast<long long>(rhs.size()) != dim) return false;
  std::vector<SuiteSparse_long> colp, rowi;
  std::vector<double> val;
  ToCompressedColumns(dim, ent, colp, rowi, val);
  std::vector<SparseEntry>().swap(ent);
  // Equilibrate: rows by their inf norm, then columns by their 2-norm.
  std::vector<double> rs(dim, 0.0), cs(dim, 0.0);
  for (std::size_t e = 0; e < val.size(); ++e)
    rs[rowi[e]] = std::max(rs[rowi[e]], std::abs(val[e]));
  for (double& s : rs) s = s > 0.0 && std::isfinite(s) ? 1.0 / s : 1.0;
  for (long long c = 0; c < dim; ++c) {
    double sum = 0.0;
    for (SuiteSparse_long e = colp[c]; e < colp[c + 1]; ++e) {
      val[e] *= rs[rowi[e]];
      sum += val[e] * val[e];
    }
    cs[c] = sum > 0.0 && std::isfinite(sum) ? 1.0 / std::sqrt(sum) : 1.0;
    for (SuiteSparse_long e = colp[c]; e < colp[c + 1]; ++e) val[e] *= cs[c];
  }

  // A chain (every breadth-first level narrow) is banded in breadth-first
  // column order, which SPQR then takes as it is, and its solve is damped,
  // [K; delta I] u = [b; 0]: K is rank deficient (the path polish's systems
  // by 4-305 at 1e5 segments), and its basic solution depends on the
  // column order while the damped one does not. Other systems keep SPQR's
  // fill-reducing order and its basic solution (damping them lost the
  // polish of two small validation paths, tests/reliability).
  std::vector<SuiteSparse_long> perm;
  const bool band = BandOrder(dim, options.band_min_dim, colp, rowi, perm);
  const long long rows = band ? 2 * dim : dim;
  CholmodCommon cc;
  cholmod_sparse* k = cholmod_l_allocate_sparse(
      static_cast<std::size_t>(rows), static_cast<std::size_t>(dim),
      val.size() + (band ? static_cast<std::size_t>(dim) : 0),
      /*sorted=*/1, /*packed=*/1, /*stype=*/0, CHOLMOD_REAL, cc.get());
  cholmod_dense* b = cholmod_l_allocate_dense(static_cast<std::size_t>(rows), 1,
                                              static_cast<std::size_t>(rows), CHOLMOD_REAL,
                                              cc.get());
  bool ok = k != nullptr && b != nullptr;
  if (ok) {
    auto* kp = static_cast<SuiteSparse_long*>(k->p);
    auto* ki = static_cast<SuiteSparse_long*>(k->i);
    auto* kx = static_cast<double*>(k->x);
    SuiteSparse_long out = 0;
    kp[0] = 0;
    for (long long c = 0; c < dim; ++c) {
      const SuiteSparse_long from = band ? perm[c] : c;
      for (SuiteSparse_long e = colp[from]; e < colp[from + 1]; ++e, ++out) {
        ki[out] = rowi[e];
        kx[out] = val[e];
      }
      if (band) {
        ki[out] = dim + c;  // below every row of K: the column stays sorted
        kx[out++] = kDamping;
      }
      kp[c + 1] = out;
    }
    std::vector<SuiteSparse_long>().swap(colp);
    std::vector<SuiteSparse_long>().swap(rowi);
    std::vector<double>().swap(val);
    double* bx = static_cast<double*>(b->x);
    for (long long r = 0; r < dim; ++r) bx[r] = rhs[r] * rs[r];
    for (long long r = dim; r < rows; ++r) bx[r] = 0.0;
    cholmod_dense* u =
        band ? SuiteSparseQR<double>(SPQR_ORDERING_FIXED, kDampedDropTol, k, b, cc.get())
             : SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, k, b, cc.get());
    ok = u != nullptr && u->nrow == static_cast<std::size_t>(dim);
    if (ok) {
      const double* ux = static_cast<const double*>(u->x);
      solution.assign(dim, 0.0);
      for (long long c = 0; c < dim && ok; ++c) {
        const long long col = band ? perm[c] : c;
        solution[col] = ux[c] * cs[col];
        if (!std::isfinite(solution[col])) ok = false;
      }
    }
    cholmod_l_free_dense(&u, cc.get());
  }
  cholmod_l_free_sparse(&k, cc.get());
  cholmod_l_free_dense(&b, cc.get());
  return ok;
}

ColumnEntries::ColumnEntries(const NlpModel& model) {
  const SparsityPattern& pat = model.pattern();
  const int n = model.n();
  start.assign(n + 1, 0);
  for (std::size_t k = 0; k < pat.size(); ++k) ++start[pat.cols[k] + 1];
  for (int j = 0; j < n; ++j) start[j + 1] += start[j];
  entries.assign(pat.size(), 0);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < pat.size(); ++k) entries[fill[pat.cols[k]]++] = static_cast<int>(k);
}

std::vector<int> ColumnsWithin(const NlpModel& model, const std::vector<int>& seeds, int rings) {
  const SparsityPattern& pat = model.pattern();
  const std::vector<int>& rstart = model.row_entry_start();
  const std::vector<int>& rentries = model.row_entries();
  const ColumnEntries columns(model);  // built here: callers are rare (a polish, a hook's move)
  std::vector<char> in(static_cast<std::size_t>(model.n()), 0);
  std::vector<int> layer, all;
  for (int j : seeds)
    if (!in[static_cast<std::size_t>(j)]) {
      in[static_cast<std::size_t>(j)] = 1;
      layer.push_back(j);
      all.push_back(j);
    }
  for (int r = 0; r < rings && !layer.empty(); ++r) {
    std::vector<int> next;
    for (int j : layer)
      for (int e = columns.start[j]; e < columns.start[j + 1]; ++e) {
        const int i = pat.rows[columns.entries[e]];
        for (int q = rstart[i]; q < rstart[i + 1]; ++q) {
          const int c = pat.cols[rentries[q]];
          if (!in[static_cast<std::size_t>(c)]) {
            in[static_cast<std::size_t>(c)] = 1;
            next.push_back(c);
            all.push_back(c);
          }
        }
      }
    layer = std::move(next);
  }
  std::sort(all.begin(), all.end());
  return all;
}

FdHessian::FdHessian(const NlpModel& model, const ColumnEntries& columns)
    : model_(model), columns_(columns) {}

int FdHessian::Colour(const std::vector<int>& free_cols, const std::vector<int>& fpos,
                      std::span<const double> y, double weight) {
  const SparsityPattern& pat = model_.pattern();
  const int n = model_.n(), m = model_.m();
  free_ = free_cols;
  fpos_ = fpos;
  curved_row_.assign(m, 0);
  for (int i = 0; i < m; ++i)
    if (!model_.row_is_linear(i) && y[i] != 0.0 && std::isfinite(y[i])) curved_row_[i] = 1;
  colour_.assign(n, -1);
  num_colours_ = 0;
  dense_objective_ = !model_.objective_is_linear() && weight != 0.0;
  if (dense_objective_) {
    for (std::size_t f = 0; f < free_.size(); ++f) colour_[free_[f]] = static_cast<int>(f);
    num_colours_ = static_cast<int>(free_.size());
    return num_colours_;
  }
  const std::vector<int>& rstart = model_.row_entry_start();
  const std::vector<int>& rentries = model_.row_entries();
  std::vector<int> stamp;  // stamp[c] == j: colour c is used by a neighbour of j
  for (int j : free_) {
    bool has_rows = false;
    for (int e = columns_.start[j]; e < columns_.start[j + 1]; ++e) {
      const int i = pat.rows[columns_.entries[e]];
      if (!curved_row_[i]) continue;
      has_rows = true;
      for (int q = rstart[i]; q < rstart[i + 1]; ++q) {
        const int c = colour_[pat.cols[rentries[q]]];
        if (c >= 0) stamp[c] = j;
      }
    }
    if (!has_rows) continue;  // no curvature: never perturbed
    int c = 0;
    while (c < static_cast<int>(stamp.size()) && stamp[c] == j) ++c;
    if (c == static_cast<int>(stamp.size())) stamp.push_back(-1);
    colour_[j] = c;
    num_colours_ = std::max(num_colours_, c + 1);
  }
  return num_colours_;
}

bool FdHessian::Evaluate(const EvaluatedPoint& p, std::span<const double> y, double weight,
                         std::vector<SparseEntry>& h) const {
  if (num_colours_ == 0) return true;
  const SparsityPattern& pat = model_.pattern();
  const std::vector<int>& rstart = model_.row_entry_start();
  const std::vector<int>& rentries = model_.row_entries();
  std::vector<std::vector<int>> groups(num_colours_);
  for (int j : free_)
    if (colour_[j] >= 0) groups[colour_[j]].push_back(j);
  std::vector<double> step(model_.n(), 0.0);
  constexpr double kRootEps = 1.4901161193847656e-08;  // sqrt(2^-52)
  EvaluatedPoint q;
  auto add = [&](int c, int j, double v) {
    if (v == 0.0 || !std::isfinite(v) || fpos_[c] < 0) return;
    const long long a = fpos_[c], b = fpos_[j];
    h.push_back({b, a, 0.5 * v});
    h.push_back({a, b, 0.5 * v});
  };
  for (const std::vector<int>& group : groups) {
    if (group.empty()) continue;
    q.x = p.x;
    for (int j : group) {
      double s = kRootEps * (1.0 + std::abs(p.x[j]));
      if (p.x[j] + s > model_.x_upper()[j]) s = -s;
      q.x[j] = p.x[j] + s;
      step[j] = q.x[j] - p.x[j];  // the step actually taken
      if (step[j] == 0.0) return false;
    }
    if (!model_.EvaluateDerivatives(q)) {
      for (int j : group) {  // the other side once (a domain edge just past x)
        q.x[j] = p.x[j] - step[j];
        step[j] = q.x[j] - p.x[j];
      }
      if (!model_.EvaluateDerivatives(q)) return false;
    }
    for (int j : group) {
      const double inv = 1.0 / step[j];
      if (dense_objective_)
        for (int c : free_) add(c, j, weight * (q.gradient[c] - p.gradient[c]) * inv);
      for (int e = columns_.start[j]; e < columns_.start[j + 1]; ++e) {
        const int i = pat.rows[columns_.entries[e]];
        if (!curved_row_[i]) continue;
        const double yi = y[i];
        for (int r = rstart[i]; r < rstart[i + 1]; ++r) {
          const int k = rentries[r];
          add(pat.cols[k], j, -yi * (q.jacobian[k] - p.jacobian[k]) * inv);
        }
      }
    }
  }
  return true;
}

}  // namespace slp::internal
