// slp/derivatives.h — derivatives for problems that do not supply them, and
// a derivative checker.
//
//  (a) Finite differences. FiniteDifferenceJacobian differences a problem's
//      values (objective(), constraints()) to get the gradient and the
//      Jacobian values. Columns that share no row are perturbed together
//      (a greedy colouring of the column-intersection graph), so a banded
//      Jacobian costs a few constraint evaluations, not n.
//      FiniteDifferenceProblem wraps a Problem that provides values only and
//      is itself a complete slp::Problem.
//
//          MyValuesOnlyProblem values;                 // gradient/Jacobian
//          slp::FiniteDifferenceProblem problem(values);  // never called
//          auto result = slp::Solve(problem, options);
//
//  (b) Automatic differentiation. AutoDiffProblem<F> turns a functor with
//      templated evaluation code into a complete slp::Problem, using Eigen's
//      forward-mode AutoDiffScalar (unsupported/Eigen/AutoDiff):
//
//          struct Hs071 {
//            template <class T> T objective(const T* x) const {
//              return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
//            }
//            template <class T> void operator()(const T* x, T* g) const {
//              g[0] = x[0] * x[1] * x[2] * x[3];
//              g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
//            }
//          };
//          slp::ProblemSpec spec;   // bounds, start, optional pattern
//          ...
//          slp::AutoDiffProblem<Hs071> problem(Hs071{}, spec);
//
//      Write math calls unqualified after `using std::sin;` etc. (or use
//      only operators), so Eigen's AutoDiff overloads are found for T =
//      AutoDiffScalar. The Jacobian sparsity is spec.pattern if given;
//      otherwise it is detected once by evaluating all n directional
//      derivatives at the start point and at a nearby point and keeping the
//      entries that are nonzero at either (an entry that happens to vanish
//      at both points would be missed: give the pattern, or check with
//      CheckDerivatives). The Jacobian is then evaluated with one
//      derivative direction per column colour (compressed forward mode).
//      AutoDiffProblem needs Eigen on the include path; this header only
//      declares it when <unsupported/Eigen/AutoDiff> is available.
//
//  (c) CheckDerivatives compares a problem's gradient and Jacobian with
//      central differences at a point (like Ipopt's derivative_test=
//      first-order) and reports the worst entries and nonzeros that the
//      Jacobian structure misses.
//
// Exceptions thrown by a wrapped problem or functor during evaluation are
// caught and reported as EvalStatus::kFailed, as are non-finite values.
// The adaptors keep scratch buffers: they are not safe to call from several
// threads at once.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "slp/problem.h"

namespace slp {

// ===========================================================================
// Column colouring
// ===========================================================================

/// A partition of the columns into groups with no two columns of a group
/// sharing a row (so one perturbation recovers all of a group's entries).
struct ColumnColoring {
  std::vector<int> color;               ///< Colour of each column, [0, k).
  std::vector<std::vector<int>> groups; ///< Columns of each colour.
  [[nodiscard]] int num_colors() const { return static_cast<int>(groups.size()); }
};

/// Greedy colouring, columns taken in decreasing order of their number of
/// entries (a cheap "largest first" heuristic). Columns with no entries get
/// colour 0. Throws std::invalid_argument on an out-of-range pattern.
[[nodiscard]] ColumnColoring ColorColumns(const SparsityPattern& pattern,
                                          int num_variables,
                                          int num_constraints);

/// Every (row, column) pair, row-major: for problems that cannot state
/// their structure.
[[nodiscard]] SparsityPattern DensePattern(int num_constraints,
                                           int num_variables);

/// Checks that a pattern is in range and has no duplicates; returns an
/// empty string if so, else a message.
[[nodiscard]] std::string ValidatePattern(const SparsityPattern& pattern,
                                          int num_variables,
                                          int num_constraints);

// ===========================================================================
// Finite differences
// ===========================================================================

enum class DifferenceScheme {
  kForward,  ///< (v(x + h e) - v(x)) / h: one evaluation per colour.
  kCentral,  ///< (v(x + h e) - v(x - h e)) / 2h: two per colour, O(h^2).
};

struct FiniteDifferenceOptions {
  DifferenceScheme scheme = DifferenceScheme::kCentral;
  /// Step for column j is relative_step * max(1, |x_j|). 0 chooses
  /// sqrt(machine eps) ~ 1.5e-8 (forward) or cbrt(eps) ~ 6e-6 (central).
  double relative_step = 0.0;
  /// Keep perturbed points inside the variable bounds: at a bound the step
  /// goes the other way (forward) or becomes one-sided (central). Fixed
  /// variables (lower == upper) are perturbed regardless.
  bool respect_bounds = true;
};

/// Differences the values of `problem`. The problem (and the pattern) must
/// outlive this object. If an evaluation fails at a perturbed point, that
/// group is retried on the other side; if that fails too, kFailed.
class FiniteDifferenceJacobian {
 public:
  FiniteDifferenceJacobian(const Problem& problem, SparsityPattern pattern,
                           FiniteDifferenceOptions options = {});

  [[nodiscard]] const SparsityPattern& pattern() const { return pattern_; }
  [[nodiscard]] const ColumnColoring& coloring() const { return coloring_; }
  [[nodiscard]] const FiniteDifferenceOptions& options() const { return options_; }

  /// Jacobian values in pattern() order at x (evaluates g(x) itself for
  /// the forward scheme).
  [[nodiscard]] EvalStatus Jacobian(std::span<const double> x,
                                    std::span<double> values) const;
  /// Dense objective gradient at x (n or 2n objective evaluations).
  [[nodiscard]] EvalStatus Gradient(std::span<const double> x,
                                    std::span<double> gradient) const;

  /// Evaluations made so far (for tests and logs).
  [[nodiscard]] long constraint_evaluations() const { return constraint_evals_; }
  [[nodiscard]] long objective_evaluations() const { return objective_evals_; }

 private:
  double Step(int j, double xj) const;
  EvalStatus SafeConstraints(std::span<const double> x, std::span<double> g) const;
  EvalStatus SafeObjective(std::span<const double> x, double& f) const;

  const Problem& problem_;
  SparsityPattern pattern_;
  FiniteDifferenceOptions options_;
  ColumnColoring coloring_;
  int n_ = 0;
  int m_ = 0;
  std::vector<double> lower_, upper_;
  /// Entries of each colour group: (entry index k in the pattern).
  std::vector<std::vector<int>> group_entries_;
  mutable std::vector<double> xp_, xm_, gp_, gm_, g0_, hp_, hm_;
  mutable long constraint_evals_ = 0;
  mutable long objective_evals_ = 0;
};

/// A complete Problem made from one that provides values only: everything
/// is forwarded to `inner` except objective_gradient() and
/// jacobian_values() (unless told to keep the inner's gradient), which are
/// finite differences. The Jacobian structure is `pattern` if given, else
/// inner.jacobian_structure(); use DensePattern() if the inner problem has
/// no idea.
struct FiniteDifferenceSettings {
  FiniteDifferenceOptions differences;
  /// Structure to use instead of inner.jacobian_structure().
  std::optional<SparsityPattern> pattern;
  /// Difference the objective too (false: forward inner's gradient).
  bool difference_gradient = true;
};

class FiniteDifferenceProblem final : public Problem {
 public:
  using Settings = FiniteDifferenceSettings;

  /// Wraps `inner`, which must outlive this object.
  explicit FiniteDifferenceProblem(const Problem& inner);
  FiniteDifferenceProblem(const Problem& inner, Settings settings);
  /// Takes ownership of `inner` (for plug-ins returning one object).
  explicit FiniteDifferenceProblem(std::unique_ptr<Problem> inner,
                                   Settings settings = {});

  [[nodiscard]] const FiniteDifferenceJacobian& differences() const { return fd_; }

  [[nodiscard]] int num_variables() const override { return inner_.num_variables(); }
  [[nodiscard]] int num_constraints() const override { return inner_.num_constraints(); }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override {
    inner_.variable_bounds(lower, upper);
  }
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override {
    inner_.constraint_bounds(lower, upper);
  }
  [[nodiscard]] bool start_point(std::span<double> x) const override {
    return inner_.start_point(x);
  }
  [[nodiscard]] bool constraint_is_linear(int row) const override {
    return inner_.constraint_is_linear(row);
  }
  [[nodiscard]] bool objective_is_linear() const override {
    return inner_.objective_is_linear();
  }
  [[nodiscard]] bool lower_bound_is_open(int j) const override {
    return inner_.lower_bound_is_open(j);
  }
  [[nodiscard]] EvalStatus objective(std::span<const double> x, double& f) const override;
  [[nodiscard]] EvalStatus objective_gradient(std::span<const double> x,
                                              std::span<double> gradient) const override;
  [[nodiscard]] EvalStatus constraints(std::span<const double> x,
                                       std::span<double> g) const override;
  [[nodiscard]] SparsityPattern jacobian_structure() const override { return fd_.pattern(); }
  [[nodiscard]] EvalStatus jacobian_values(std::span<const double> x,
                                           std::span<double> values) const override {
    return fd_.Jacobian(x, values);
  }
  bool reset(std::span<double> x) const override { return inner_.reset(x); }
  bool leave_local_minimum(std::span<double> x) const override {
    return inner_.leave_local_minimum(x);
  }
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  [[nodiscard]] std::string variable_name(int j) const override {
    return inner_.variable_name(j);
  }
  [[nodiscard]] std::string constraint_name(int i) const override {
    return inner_.constraint_name(i);
  }

 private:
  FiniteDifferenceProblem(std::unique_ptr<Problem> owned, const Problem* borrowed,
                          Settings settings);
  std::unique_ptr<Problem> owned_;
  const Problem& inner_;
  bool difference_gradient_ = true;
  FiniteDifferenceJacobian fd_;
};

// ===========================================================================
// Derivative checker
// ===========================================================================

struct DerivativeCheckOptions {
  /// Central-difference step relative_step * max(1, |x_j|); 0 = cbrt(eps).
  double relative_step = 0.0;
  /// An entry is wrong when |analytic - fd| > tolerance * max(1, |analytic|,
  /// |fd|) (and above the rounding noise of the difference).
  double tolerance = 1e-4;
  /// A difference outside the structure counts as a missed nonzero when
  /// |fd| exceeds this (and the rounding noise).
  double nonzero_threshold = 1e-7;
  /// How many worst / missed entries to keep in the report.
  int max_reported = 10;
  bool check_gradient = true;
  bool check_jacobian = true;
  /// Keep perturbed points inside the variable bounds (one-sided steps at
  /// a bound).
  bool respect_bounds = true;
};

/// One compared derivative.
struct DerivativeEntry {
  int row = -1;                  ///< Constraint row; -1 = objective gradient.
  int col = 0;                   ///< Variable.
  double analytic = 0.0;         ///< What the problem returned (0 if not in
                                 ///< the structure).
  double finite_difference = 0.0;
  double relative_error = 0.0;   ///< |analytic - fd| / max(1, |analytic|, |fd|)
  bool in_structure = true;      ///< False: a nonzero the structure misses.
};

struct DerivativeCheckReport {
  /// kFailed if the problem could not be evaluated at x or around it.
  EvalStatus status = EvalStatus::kOk;
  std::string message;                  ///< Why status is kFailed.
  int gradient_entries_checked = 0;
  int jacobian_entries_checked = 0;     ///< Structure entries compared.
  int gradient_errors = 0;              ///< Entries beyond tolerance.
  int jacobian_errors = 0;
  int missing_structure = 0;            ///< Nonzeros outside the structure.
  double max_relative_error = 0.0;      ///< Over compared entries.
  std::vector<DerivativeEntry> worst;   ///< Wrong entries, worst first.
  std::vector<DerivativeEntry> missing; ///< Missed nonzeros, largest first.

  /// No evaluation failure, no wrong entry, no missed nonzero.
  [[nodiscard]] bool ok() const {
    return status == EvalStatus::kOk && gradient_errors == 0 &&
           jacobian_errors == 0 && missing_structure == 0;
  }
  /// A human-readable table; names come from `problem` if given.
  [[nodiscard]] std::string ToString(const Problem* problem = nullptr) const;
};

/// Compares the problem's gradient and Jacobian at x with central
/// differences of its values (2n objective and 2n constraint evaluations).
[[nodiscard]] DerivativeCheckReport CheckDerivatives(
    const Problem& problem, std::span<const double> x,
    const DerivativeCheckOptions& options = {});

}  // namespace slp

// ===========================================================================
// Automatic differentiation (needs Eigen on the include path)
// ===========================================================================
#if __has_include(<unsupported/Eigen/AutoDiff>)
#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>
#define SLP_HAVE_AUTODIFF 1

namespace slp {

/// The data AutoDiffProblem needs besides the functor.
struct ProblemSpec {
  std::string name = "autodiff";
  std::vector<double> variable_lower;    ///< Length n (defines n).
  std::vector<double> variable_upper;    ///< Length n.
  std::vector<double> constraint_lower;  ///< Length m (defines m).
  std::vector<double> constraint_upper;  ///< Length m.
  std::vector<double> start;             ///< Length n, or empty for none.
  std::vector<int> linear_rows;          ///< Rows that are linear in x.
  bool linear_objective = false;
  /// Jacobian structure; absent = detected with AutoDiff at the start point.
  std::optional<SparsityPattern> pattern;
};

/// A Problem from a functor F with
///     template <class T> T objective(const T* x) const;
///     template <class T> void operator()(const T* x, T* g) const;  // m > 0
/// evaluated with T = double for values and T = Eigen::AutoDiffScalar for
/// derivatives. Throws std::invalid_argument on inconsistent spec sizes or
/// an invalid pattern.
template <class F>
class AutoDiffProblem final : public Problem {
 public:
  using Scalar = Eigen::AutoDiffScalar<Eigen::VectorXd>;

  AutoDiffProblem(F functor, ProblemSpec spec)
      : f_(std::move(functor)), spec_(std::move(spec)) {
    n_ = static_cast<int>(spec_.variable_lower.size());
    m_ = static_cast<int>(spec_.constraint_lower.size());
    if (static_cast<int>(spec_.variable_upper.size()) != n_ ||
        static_cast<int>(spec_.constraint_upper.size()) != m_ ||
        (!spec_.start.empty() && static_cast<int>(spec_.start.size()) != n_)) {
      throw std::invalid_argument("AutoDiffProblem: inconsistent ProblemSpec sizes");
    }
    linear_.assign(m_, false);
    for (int row : spec_.linear_rows) {
      if (row < 0 || row >= m_) {
        throw std::invalid_argument("AutoDiffProblem: linear row out of range");
      }
      linear_[row] = true;
    }
    if (spec_.pattern) {
      pattern_ = *spec_.pattern;
    } else {
      pattern_ = DetectPattern();
    }
    if (std::string msg = ValidatePattern(pattern_, n_, m_); !msg.empty()) {
      throw std::invalid_argument("AutoDiffProblem: " + msg);
    }
    coloring_ = ColorColumns(pattern_, n_, m_);
  }

  [[nodiscard]] const F& functor() const { return f_; }
  [[nodiscard]] const ColumnColoring& coloring() const { return coloring_; }

  [[nodiscard]] int num_variables() const override { return n_; }
  [[nodiscard]] int num_constraints() const override { return m_; }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override {
    std::copy(spec_.variable_lower.begin(), spec_.variable_lower.end(), lower.begin());
    std::copy(spec_.variable_upper.begin(), spec_.variable_upper.end(), upper.begin());
  }
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override {
    std::copy(spec_.constraint_lower.begin(), spec_.constraint_lower.end(), lower.begin());
    std::copy(spec_.constraint_upper.begin(), spec_.constraint_upper.end(), upper.begin());
  }
  [[nodiscard]] bool start_point(std::span<double> x) const override {
    if (spec_.start.empty()) return false;
    std::copy(spec_.start.begin(), spec_.start.end(), x.begin());
    return true;
  }
  [[nodiscard]] bool constraint_is_linear(int row) const override { return linear_[row]; }
  [[nodiscard]] bool objective_is_linear() const override { return spec_.linear_objective; }
  [[nodiscard]] std::string name() const override { return spec_.name; }

  [[nodiscard]] EvalStatus objective(std::span<const double> x, double& f) const override {
    try {
      double v = f_.objective(x.data());
      if (!std::isfinite(v)) return EvalStatus::kFailed;
      f = v;
      return EvalStatus::kOk;
    } catch (...) {
      return EvalStatus::kFailed;
    }
  }

  [[nodiscard]] EvalStatus objective_gradient(std::span<const double> x,
                                              std::span<double> gradient) const override {
    try {
      std::vector<Scalar>& ax = Seed(x, n_, nullptr);
      Scalar v = f_.objective(ax.data());
      if (!std::isfinite(v.value())) return EvalStatus::kFailed;
      const Eigen::VectorXd& d = v.derivatives();
      for (int j = 0; j < n_; ++j) {
        gradient[j] = j < d.size() ? d[j] : 0.0;
        if (!std::isfinite(gradient[j])) return EvalStatus::kFailed;
      }
      return EvalStatus::kOk;
    } catch (...) {
      return EvalStatus::kFailed;
    }
  }

  [[nodiscard]] EvalStatus constraints(std::span<const double> x,
                                       std::span<double> g) const override {
    if (m_ == 0) return EvalStatus::kOk;
    try {
      CallConstraints(x.data(), g.data());
      for (int i = 0; i < m_; ++i) {
        if (!std::isfinite(g[i])) return EvalStatus::kFailed;
      }
      return EvalStatus::kOk;
    } catch (...) {
      return EvalStatus::kFailed;
    }
  }

  [[nodiscard]] SparsityPattern jacobian_structure() const override { return pattern_; }

  [[nodiscard]] EvalStatus jacobian_values(std::span<const double> x,
                                           std::span<double> values) const override {
    if (pattern_.size() == 0) return EvalStatus::kOk;
    try {
      std::vector<Scalar>& ax = Seed(x, coloring_.num_colors(), &coloring_.color);
      std::vector<Scalar>& ag = ag_;
      ag.assign(m_, Scalar(0.0));
      CallConstraints(ax.data(), ag.data());
      for (std::size_t k = 0; k < pattern_.size(); ++k) {
        const Eigen::VectorXd& d = ag[pattern_.rows[k]].derivatives();
        const int c = coloring_.color[pattern_.cols[k]];
        values[k] = c < d.size() ? d[c] : 0.0;
        if (!std::isfinite(values[k])) return EvalStatus::kFailed;
      }
      return EvalStatus::kOk;
    } catch (...) {
      return EvalStatus::kFailed;
    }
  }

 private:
  template <class T>
  void CallConstraints(const T* x, T* g) const {
    if constexpr (requires(const F& f, const T* a, T* b) { f(a, b); }) {
      f_(x, g);
    } else {
      (void)x;
      (void)g;
      if (m_ > 0) {
        throw std::logic_error("AutoDiffProblem: the functor has no operator()(x, g)");
      }
    }
  }

  /// x as AutoDiff scalars: direction color[j] (or j) for column j.
  std::vector<Scalar>& Seed(std::span<const double> x, int directions,
                            const std::vector<int>* color) const {
    ax_.resize(n_);
    for (int j = 0; j < n_; ++j) {
      ax_[j] = Scalar(x[j], Eigen::VectorXd::Zero(directions));
      ax_[j].derivatives()[color ? (*color)[j] : j] = 1.0;
    }
    return ax_;
  }

  /// Nonzero derivative entries at the start point and at a nearby point,
  /// found 64 directions at a time (memory O(64 m), time O(n) evaluations
  /// of 64-direction derivatives in total).
  SparsityPattern DetectPattern() const {
    SparsityPattern p;
    if (m_ == 0) return p;
    std::vector<double> x0(n_, 0.0);
    if (!spec_.start.empty()) {
      x0 = spec_.start;
    } else {
      for (int j = 0; j < n_; ++j) {
        x0[j] = std::min(std::max(0.0, spec_.variable_lower[j]), spec_.variable_upper[j]);
      }
    }
    // The nearby point stays inside the bounds; its offsets differ per
    // column so that entries vanishing by symmetry at x0 show up.
    std::vector<double> x1 = x0;
    for (int j = 0; j < n_; ++j) {
      const double delta = 1e-3 * (1.0 + std::abs(x0[j])) * (1.0 + 0.37 * ((j * 7) % 5));
      double v = x0[j] + delta;
      if (v > spec_.variable_upper[j]) v = x0[j] - delta;
      if (v < spec_.variable_lower[j]) v = x0[j];
      x1[j] = v;
    }
    std::vector<std::vector<int>> row_cols(m_);
    constexpr int kChunk = 64;
    for (int c0 = 0; c0 < n_; c0 += kChunk) {
      const int width = std::min(kChunk, n_ - c0);
      for (int pass = 0; pass < 2; ++pass) {
        const std::vector<double>& x = pass == 0 ? x0 : x1;
        ax_.resize(n_);
        for (int j = 0; j < n_; ++j) {
          ax_[j] = Scalar(x[j], Eigen::VectorXd::Zero(width));
          if (j >= c0 && j < c0 + width) ax_[j].derivatives()[j - c0] = 1.0;
        }
        ag_.assign(m_, Scalar(0.0));
        try {
          CallConstraints(ax_.data(), ag_.data());
        } catch (...) {
          if (pass == 0) throw;  // the start point must evaluate
          continue;              // the nearby point is optional
        }
        for (int i = 0; i < m_; ++i) {
          const Eigen::VectorXd& d = ag_[i].derivatives();
          for (int c = 0; c < std::min<int>(width, static_cast<int>(d.size())); ++c) {
            if (d[c] != 0.0 || !std::isfinite(d[c])) row_cols[i].push_back(c0 + c);
          }
        }
      }
    }
    for (int i = 0; i < m_; ++i) {
      std::vector<int>& cols = row_cols[i];
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      for (int j : cols) {
        p.rows.push_back(i);
        p.cols.push_back(j);
      }
    }
    return p;
  }

  F f_;
  ProblemSpec spec_;
  int n_ = 0;
  int m_ = 0;
  std::vector<bool> linear_;
  SparsityPattern pattern_;
  ColumnColoring coloring_;
  mutable std::vector<Scalar> ax_;
  mutable std::vector<Scalar> ag_;
};

}  // namespace slp
#endif  // AutoDiff available
