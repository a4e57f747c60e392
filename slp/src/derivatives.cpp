// derivatives.cpp — column colouring, finite-difference Jacobians and
// gradients, FiniteDifferenceProblem, and the derivative checker.
#include "slp/derivatives.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace slp {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double DefaultStep(DifferenceScheme scheme) {
  return scheme == DifferenceScheme::kForward ? std::sqrt(kEps) : std::cbrt(kEps);
}

bool AllFinite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

/// Central steps (forward hp, backward hm) for column j at xj inside
/// [lower, upper] when requested. Returns the actual steps as represented.
void CentralSteps(double xj, double h, double lower, double upper,
                  bool respect_bounds, double& xp, double& xm) {
  double hp = h;
  double hm = h;
  if (respect_bounds && lower < upper) {
    hp = std::min(h, std::max(0.0, upper - xj));
    hm = std::min(h, std::max(0.0, xj - lower));
    if (hp <= 0.0 && hm <= 0.0) hp = hm = h;
  }
  xp = xj + hp;
  xm = xj - hm;
}

/// Forward step for column j: +h unless that leaves the bounds.
double ForwardStep(double xj, double h, double lower, double upper,
                   bool respect_bounds) {
  if (!respect_bounds || lower >= upper || xj + h <= upper) return h;
  if (xj - h >= lower) return -h;
  const double up = upper - xj;
  const double down = xj - lower;
  const double s = up >= down ? up : -down;
  return s != 0.0 ? s : h;
}

std::string Fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6e", v);
  return buf;
}

}  // namespace

// ===========================================================================
// Patterns and colouring
// ===========================================================================

std::string ValidatePattern(const SparsityPattern& pattern, int num_variables,
                            int num_constraints) {
  if (pattern.rows.size() != pattern.cols.size()) {
    return "Jacobian structure: rows and cols differ in length";
  }
  std::vector<std::vector<int>> row_cols(std::max(0, num_constraints));
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    const int i = pattern.rows[k];
    const int j = pattern.cols[k];
    if (i < 0 || i >= num_constraints || j < 0 || j >= num_variables) {
      return "Jacobian structure entry " + std::to_string(k) + " (" +
             std::to_string(i) + ", " + std::to_string(j) + ") out of range";
    }
    row_cols[i].push_back(j);
  }
  for (int i = 0; i < num_constraints; ++i) {
    std::vector<int>& cols = row_cols[i];
    std::sort(cols.begin(), cols.end());
    if (std::adjacent_find(cols.begin(), cols.end()) != cols.end()) {
      return "Jacobian structure has a duplicate entry in row " + std::to_string(i);
    }
  }
  return {};
}

SparsityPattern DensePattern(int num_constraints, int num_variables) {
  SparsityPattern p;
  p.rows.reserve(static_cast<std::size_t>(num_constraints) * num_variables);
  p.cols.reserve(p.rows.capacity());
  for (int i = 0; i < num_constraints; ++i) {
    for (int j = 0; j < num_variables; ++j) {
      p.rows.push_back(i);
      p.cols.push_back(j);
    }
  }
  return p;
}

ColumnColoring ColorColumns(const SparsityPattern& pattern, int num_variables,
                            int num_constraints) {
  if (std::string msg = ValidatePattern(pattern, num_variables, num_constraints);
      !msg.empty()) {
    throw std::invalid_argument(msg);
  }
  const int n = num_variables;
  std::vector<std::vector<int>> col_rows(n);
  std::vector<std::vector<int>> row_cols(std::max(0, num_constraints));
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    col_rows[pattern.cols[k]].push_back(pattern.rows[k]);
    row_cols[pattern.rows[k]].push_back(pattern.cols[k]);
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return col_rows[a].size() > col_rows[b].size();
  });
  ColumnColoring result;
  result.color.assign(n, -1);
  std::vector<int> mark;  // mark[c] == j: colour c is taken by a neighbour of j
  int colors = 0;
  for (int j : order) {
    for (int i : col_rows[j]) {
      for (int k : row_cols[i]) {
        if (const int c = result.color[k]; c >= 0) mark[c] = j;
      }
    }
    int c = 0;
    while (c < colors && mark[c] == j) ++c;
    if (c == colors) {
      ++colors;
      mark.push_back(-1);
    }
    result.color[j] = c;
  }
  result.groups.assign(colors, {});
  for (int j = 0; j < n; ++j) result.groups[result.color[j]].push_back(j);
  return result;
}

// ===========================================================================
// FiniteDifferenceJacobian
// ===========================================================================

FiniteDifferenceJacobian::FiniteDifferenceJacobian(const Problem& problem,
                                                   SparsityPattern pattern,
                                                   FiniteDifferenceOptions options)
    : problem_(problem), pattern_(std::move(pattern)), options_(options) {
  n_ = problem_.num_variables();
  m_ = problem_.num_constraints();
  if (options_.relative_step <= 0.0) options_.relative_step = DefaultStep(options_.scheme);
  coloring_ = ColorColumns(pattern_, n_, m_);  // validates the pattern
  lower_.assign(n_, -kInfinity);
  upper_.assign(n_, kInfinity);
  problem_.variable_bounds(lower_, upper_);
  group_entries_.assign(coloring_.num_colors(), {});
  for (std::size_t k = 0; k < pattern_.size(); ++k) {
    group_entries_[coloring_.color[pattern_.cols[k]]].push_back(static_cast<int>(k));
  }
  xp_.resize(n_);
  xm_.resize(n_);
  hp_.resize(n_);
  hm_.resize(n_);
  gp_.resize(m_);
  gm_.resize(m_);
  g0_.resize(m_);
}

double FiniteDifferenceJacobian::Step(int j, double xj) const {
  (void)j;
  return options_.relative_step * std::max(1.0, std::abs(xj));
}

EvalStatus FiniteDifferenceJacobian::SafeConstraints(std::span<const double> x,
                                                     std::span<double> g) const {
  ++constraint_evals_;
  try {
    if (problem_.constraints(x, g) != EvalStatus::kOk) return EvalStatus::kFailed;
  } catch (...) {
    return EvalStatus::kFailed;
  }
  return AllFinite(g) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus FiniteDifferenceJacobian::SafeObjective(std::span<const double> x,
                                                   double& f) const {
  ++objective_evals_;
  try {
    if (problem_.objective(x, f) != EvalStatus::kOk) return EvalStatus::kFailed;
  } catch (...) {
    return EvalStatus::kFailed;
  }
  return std::isfinite(f) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus FiniteDifferenceJacobian::Jacobian(std::span<const double> x,
                                              std::span<double> values) const {
  if (pattern_.size() == 0) return EvalStatus::kOk;
  const bool central = options_.scheme == DifferenceScheme::kCentral;
  bool have_g0 = false;
  auto need_g0 = [&]() {
    if (!have_g0) {
      if (SafeConstraints(x, g0_) != EvalStatus::kOk) return false;
      have_g0 = true;
    }
    return true;
  };
  if (!central && !need_g0()) return EvalStatus::kFailed;
  std::copy(x.begin(), x.end(), xp_.begin());
  std::copy(x.begin(), x.end(), xm_.begin());

  for (int c = 0; c < coloring_.num_colors(); ++c) {
    if (group_entries_[c].empty()) continue;
    const std::vector<int>& cols = coloring_.groups[c];
    bool ok = true;
    if (central) {
      for (int j : cols) {
        CentralSteps(x[j], Step(j, x[j]), lower_[j], upper_[j],
                     options_.respect_bounds, xp_[j], xm_[j]);
        hp_[j] = xp_[j] - x[j];
        hm_[j] = x[j] - xm_[j];
      }
      const bool plus = SafeConstraints(xp_, gp_) == EvalStatus::kOk;
      const bool minus = SafeConstraints(xm_, gm_) == EvalStatus::kOk;
      if (plus && minus) {
        for (int k : group_entries_[c]) {
          const int i = pattern_.rows[k];
          const int j = pattern_.cols[k];
          values[k] = (gp_[i] - gm_[i]) / (hp_[j] + hm_[j]);
        }
      } else if ((plus || minus) && need_g0()) {
        for (int k : group_entries_[c]) {
          const int i = pattern_.rows[k];
          const int j = pattern_.cols[k];
          values[k] = plus ? (gp_[i] - g0_[i]) / hp_[j] : (g0_[i] - gm_[i]) / hm_[j];
          if (!std::isfinite(values[k])) ok = false;  // a zero one-sided step
        }
      } else {
        ok = false;
      }
    } else {
      for (int j : cols) {
        xp_[j] = x[j] + ForwardStep(x[j], Step(j, x[j]), lower_[j], upper_[j],
                                    options_.respect_bounds);
        hp_[j] = xp_[j] - x[j];
      }
      bool plus = SafeConstraints(xp_, gp_) == EvalStatus::kOk;
      if (!plus) {  // the other side
        for (int j : cols) {
          xp_[j] = x[j] - hp_[j];
          hp_[j] = xp_[j] - x[j];
        }
        plus = SafeConstraints(xp_, gp_) == EvalStatus::kOk;
      }
      if (plus) {
        for (int k : group_entries_[c]) {
          const int i = pattern_.rows[k];
          const int j = pattern_.cols[k];
          values[k] = (gp_[i] - g0_[i]) / hp_[j];
        }
      } else {
        ok = false;
      }
    }
    for (int j : cols) {
      xp_[j] = x[j];
      xm_[j] = x[j];
    }
    if (!ok) return EvalStatus::kFailed;
  }
  return AllFinite(values.first(pattern_.size())) ? EvalStatus::kOk : EvalStatus::kFailed;
}

EvalStatus FiniteDifferenceJacobian::Gradient(std::span<const double> x,
                                              std::span<double> gradient) const {
  const bool central = options_.scheme == DifferenceScheme::kCentral;
  double f0 = 0.0;
  bool have_f0 = false;
  auto need_f0 = [&]() {
    if (!have_f0) {
      if (SafeObjective(x, f0) != EvalStatus::kOk) return false;
      have_f0 = true;
    }
    return true;
  };
  if (!central && !need_f0()) return EvalStatus::kFailed;
  std::copy(x.begin(), x.end(), xp_.begin());
  for (int j = 0; j < n_; ++j) {
    const double h = Step(j, x[j]);
    double fp = 0.0;
    double fm = 0.0;
    if (central) {
      double up = 0.0;
      double down = 0.0;
      CentralSteps(x[j], h, lower_[j], upper_[j], options_.respect_bounds, up, down);
      xp_[j] = up;
      const bool plus = SafeObjective(xp_, fp) == EvalStatus::kOk;
      xp_[j] = down;
      const bool minus = SafeObjective(xp_, fm) == EvalStatus::kOk;
      const double hp = up - x[j];
      const double hm = x[j] - down;
      if (plus && minus) {
        gradient[j] = (fp - fm) / (hp + hm);
      } else if (plus && need_f0() && hp > 0.0) {
        gradient[j] = (fp - f0) / hp;
      } else if (minus && need_f0() && hm > 0.0) {
        gradient[j] = (f0 - fm) / hm;
      } else {
        return EvalStatus::kFailed;
      }
    } else {
      double s = ForwardStep(x[j], h, lower_[j], upper_[j], options_.respect_bounds);
      xp_[j] = x[j] + s;
      bool plus = SafeObjective(xp_, fp) == EvalStatus::kOk;
      if (!plus) {
        xp_[j] = x[j] - s;
        plus = SafeObjective(xp_, fp) == EvalStatus::kOk;
      }
      if (!plus) return EvalStatus::kFailed;
      gradient[j] = (fp - f0) / (xp_[j] - x[j]);
    }
    xp_[j] = x[j];
  }
  return AllFinite(gradient.first(n_)) ? EvalStatus::kOk : EvalStatus::kFailed;
}

// ===========================================================================
// FiniteDifferenceProblem
// ===========================================================================

FiniteDifferenceProblem::FiniteDifferenceProblem(const Problem& inner)
    : FiniteDifferenceProblem(nullptr, &inner, Settings{}) {}

FiniteDifferenceProblem::FiniteDifferenceProblem(const Problem& inner, Settings settings)
    : FiniteDifferenceProblem(nullptr, &inner, std::move(settings)) {}

FiniteDifferenceProblem::FiniteDifferenceProblem(std::unique_ptr<Problem> inner,
                                                 Settings settings)
    : FiniteDifferenceProblem(std::move(inner), nullptr, std::move(settings)) {}

namespace {
const Problem& Target(const std::unique_ptr<Problem>& owned, const Problem* borrowed) {
  if (borrowed != nullptr) return *borrowed;
  if (!owned) throw std::invalid_argument("FiniteDifferenceProblem: null problem");
  return *owned;
}
}  // namespace

FiniteDifferenceProblem::FiniteDifferenceProblem(std::unique_ptr<Problem> owned,
                                                 const Problem* borrowed, Settings settings)
    : owned_(std::move(owned)),
      inner_(Target(owned_, borrowed)),
      difference_gradient_(settings.difference_gradient),
      fd_(inner_,
          settings.pattern ? std::move(*settings.pattern) : inner_.jacobian_structure(),
          settings.differences) {}

EvalStatus FiniteDifferenceProblem::objective(std::span<const double> x, double& f) const {
  try {
    const EvalStatus st = inner_.objective(x, f);
    return st == EvalStatus::kOk && std::isfinite(f) ? EvalStatus::kOk : EvalStatus::kFailed;
  } catch (...) {
    return EvalStatus::kFailed;
  }
}

EvalStatus FiniteDifferenceProblem::constraints(std::span<const double> x,
                                                std::span<double> g) const {
  try {
    const EvalStatus st = inner_.constraints(x, g);
    return st == EvalStatus::kOk && AllFinite(g.first(num_constraints()))
               ? EvalStatus::kOk
               : EvalStatus::kFailed;
  } catch (...) {
    return EvalStatus::kFailed;
  }
}

EvalStatus FiniteDifferenceProblem::objective_gradient(std::span<const double> x,
                                                       std::span<double> gradient) const {
  if (difference_gradient_) return fd_.Gradient(x, gradient);
  try {
    return inner_.objective_gradient(x, gradient);
  } catch (...) {
    return EvalStatus::kFailed;
  }
}

// ===========================================================================
// CheckDerivatives
// ===========================================================================

namespace {

struct Evaluator {
  const Problem& p;
  std::string error;
  bool Objective(std::span<const double> x, double& f) {
    try {
      if (p.objective(x, f) == EvalStatus::kOk && std::isfinite(f)) return true;
      error = "objective evaluation failed";
    } catch (const std::exception& e) {
      error = std::string("objective threw: ") + e.what();
    } catch (...) {
      error = "objective threw";
    }
    return false;
  }
  bool Constraints(std::span<const double> x, std::span<double> g) {
    if (g.empty()) return true;
    try {
      if (p.constraints(x, g) == EvalStatus::kOk && AllFinite(g)) return true;
      error = "constraint evaluation failed";
    } catch (const std::exception& e) {
      error = std::string("constraints threw: ") + e.what();
    } catch (...) {
      error = "constraints threw";
    }
    return false;
  }
};

}  // namespace

DerivativeCheckReport CheckDerivatives(const Problem& problem, std::span<const double> x,
                                       const DerivativeCheckOptions& options) {
  DerivativeCheckReport report;
  auto fail = [&](std::string message) {
    report.status = EvalStatus::kFailed;
    report.message = std::move(message);
    return report;
  };
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  if (static_cast<int>(x.size()) != n) {
    return fail("point has " + std::to_string(x.size()) + " entries, problem has " +
                std::to_string(n) + " variables");
  }
  const double rel_step =
      options.relative_step > 0.0 ? options.relative_step : std::cbrt(kEps);
  std::vector<double> lower(n, -kInfinity), upper(n, kInfinity);
  problem.variable_bounds(lower, upper);

  Evaluator eval{problem, {}};
  double f0 = 0.0;
  std::vector<double> g0(m);
  if (!eval.Objective(x, f0)) return fail(eval.error + " at the check point");
  if (!eval.Constraints(x, g0)) return fail(eval.error + " at the check point");

  std::vector<double> grad(n, 0.0);
  if (options.check_gradient) {
    try {
      if (problem.objective_gradient(x, grad) != EvalStatus::kOk || !AllFinite(grad)) {
        return fail("objective gradient evaluation failed at the check point");
      }
    } catch (const std::exception& e) {
      return fail(std::string("objective_gradient threw: ") + e.what());
    }
  }
  SparsityPattern pattern;
  std::vector<double> jac;
  if (options.check_jacobian && m > 0) {
    try {
      pattern = problem.jacobian_structure();
    } catch (const std::exception& e) {
      return fail(std::string("jacobian_structure threw: ") + e.what());
    }
    if (std::string msg = ValidatePattern(pattern, n, m); !msg.empty()) return fail(msg);
    jac.assign(pattern.size(), 0.0);
    try {
      if (problem.jacobian_values(x, jac) != EvalStatus::kOk || !AllFinite(jac)) {
        return fail("Jacobian evaluation failed at the check point");
      }
    } catch (const std::exception& e) {
      return fail(std::string("jacobian_values threw: ") + e.what());
    }
  }
  // Entries of each column: (row, index into jac).
  std::vector<std::vector<std::pair<int, int>>> col_entries(n);
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    col_entries[pattern.cols[k]].push_back({pattern.rows[k], static_cast<int>(k)});
  }

  std::vector<double> xp(x.begin(), x.end());
  std::vector<double> gp(m), gm(m);
  std::vector<int> entry_of_row(m, -1);
  std::vector<DerivativeEntry> wrong;
  std::vector<DerivativeEntry> missing;
  const bool want_constraints = options.check_jacobian && m > 0;

  for (int j = 0; j < n; ++j) {
    const double h = rel_step * std::max(1.0, std::abs(x[j]));
    double up = 0.0;
    double down = 0.0;
    CentralSteps(x[j], h, lower[j], upper[j], options.respect_bounds, up, down);
    double fp = f0;
    double fm = f0;
    // + side
    xp[j] = up;
    bool plus = true;
    if (options.check_gradient) plus = eval.Objective(xp, fp);
    if (plus && want_constraints) plus = eval.Constraints(xp, gp);
    // - side
    xp[j] = down;
    bool minus = true;
    if (options.check_gradient) minus = eval.Objective(xp, fm);
    if (minus && want_constraints) minus = eval.Constraints(xp, gm);
    xp[j] = x[j];
    double hp = up - x[j];
    double hm = x[j] - down;
    if (!plus && !minus) {
      return fail(eval.error + " around the check point (variable " + std::to_string(j) +
                  ")");
    }
    if (!plus) {  // one-sided backward difference: use x as the + point
      fp = f0;
      gp = g0;
      hp = 0.0;
    } else if (!minus) {
      fm = f0;
      gm = g0;
      hm = 0.0;
    }
    const double width = hp + hm;
    if (!(width > 0.0)) continue;

    auto compare = [&](int row, double analytic, double fd, double vp, double vm, double v0,
                       bool counted_in_structure) {
      const double noise = 50.0 * kEps *
                           std::max({std::abs(vp), std::abs(vm), std::abs(v0)}) / width;
      const double diff = std::abs(analytic - fd);
      const double rel = diff / std::max({1.0, std::abs(analytic), std::abs(fd)});
      DerivativeEntry e{row, j, analytic, fd, rel, counted_in_structure};
      if (counted_in_structure) {
        report.max_relative_error = std::max(report.max_relative_error, rel);
        if (rel > options.tolerance && diff > noise) wrong.push_back(e);
      } else if (std::abs(fd) > std::max(options.nonzero_threshold, noise)) {
        missing.push_back(e);
      }
    };

    if (options.check_gradient) {
      ++report.gradient_entries_checked;
      compare(-1, grad[j], (fp - fm) / width, fp, fm, f0, true);
    }
    if (want_constraints) {
      for (const auto& [row, k] : col_entries[j]) entry_of_row[row] = k;
      for (int i = 0; i < m; ++i) {
        const double fd = (gp[i] - gm[i]) / width;
        if (entry_of_row[i] >= 0) {
          ++report.jacobian_entries_checked;
          compare(i, jac[entry_of_row[i]], fd, gp[i], gm[i], g0[i], true);
        } else {
          compare(i, 0.0, fd, gp[i], gm[i], g0[i], false);
        }
      }
      for (const auto& [row, k] : col_entries[j]) entry_of_row[row] = -1;
    }
  }
  for (const DerivativeEntry& e : wrong) {
    (e.row < 0 ? report.gradient_errors : report.jacobian_errors)++;
  }
  report.missing_structure = static_cast<int>(missing.size());
  std::sort(wrong.begin(), wrong.end(), [](const auto& a, const auto& b) {
    return a.relative_error > b.relative_error;
  });
  std::sort(missing.begin(), missing.end(), [](const auto& a, const auto& b) {
    return std::abs(a.finite_difference) > std::abs(b.finite_difference);
  });
  const std::size_t keep = static_cast<std::size_t>(std::max(0, options.max_reported));
  if (wrong.size() > keep) wrong.resize(keep);
  if (missing.size() > keep) missing.resize(keep);
  report.worst = std::move(wrong);
  report.missing = std::move(missing);
  return report;
}

std::string DerivativeCheckReport::ToString(const Problem* problem) const {
  std::ostringstream out;
  auto row_name = [&](int row) -> std::string {
    if (row < 0) return "objective";
    return problem ? problem->constraint_name(row) : "g" + std::to_string(row);
  };
  auto col_name = [&](int col) -> std::string {
    return problem ? problem->variable_name(col) : "x" + std::to_string(col);
  };
  if (status != EvalStatus::kOk) {
    out << "Derivative check failed: " << message << "\n";
    return out.str();
  }
  out << "Derivative check (central differences): " << gradient_entries_checked
      << " gradient and " << jacobian_entries_checked
      << " Jacobian entries compared, max relative error " << Fmt(max_relative_error)
      << "\n";
  auto table = [&](const std::vector<DerivativeEntry>& entries) {
    char line[256];
    std::snprintf(line, sizeof line, "  %-16s %-12s %15s %15s %12s\n", "row", "column",
                  "analytic", "finite diff", "rel. error");
    out << line;
    for (const DerivativeEntry& e : entries) {
      std::snprintf(line, sizeof line, "  %-16s %-12s %15.8e %15.8e %12.4e\n",
                    row_name(e.row).c_str(), col_name(e.col).c_str(), e.analytic,
                    e.finite_difference, e.relative_error);
      out << line;
    }
  };
  if (gradient_errors + jacobian_errors > 0) {
    out << "  " << gradient_errors << " gradient and " << jacobian_errors
        << " Jacobian entries are wrong; the worst:\n";
    table(worst);
  }
  if (missing_structure > 0) {
    out << "  " << missing_structure
        << " nonzero(s) are missing from the Jacobian structure; the largest:\n";
    table(missing);
  }
  out << (ok() ? "Derivatives look correct.\n" : "Derivative errors found.\n");
  return out.str();
}

}  // namespace slp
