// nlp_model.h (internal) — the engine's view of a Problem.
//
// NlpModel validates a Problem once (sizes, bounds, Jacobian structure),
// caches its bounds and structure, and evaluates points with timing and
// failure handling: an evaluation that fails, throws, or produces a
// non-finite number marks the point as not evaluated, never as NaN data.
// It also owns the feasibility test every algorithm uses.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "slp/problem.h"
#include "slp/solver.h"

namespace slp::internal {

/// Values at one point. Derivatives are present when has_derivatives.
struct EvaluatedPoint {
  std::vector<double> x;
  double f = 0.0;
  std::vector<double> g;         ///< Row values, length m.
  std::vector<double> gradient;  ///< Length n.
  std::vector<double> jacobian;  ///< Values in structure order.
  bool has_values = false;
  bool has_derivatives = false;
};

class NlpModel {
 public:
  NlpModel(const Problem& problem, const FeasibilityTolerance& tolerance);

  /// Empty if the problem is well formed; otherwise what is wrong.
  [[nodiscard]] const std::string& error() const { return error_; }

  [[nodiscard]] int n() const { return n_; }
  [[nodiscard]] int m() const { return m_; }
  [[nodiscard]] const Problem& problem() const { return problem_; }
  [[nodiscard]] const SparsityPattern& pattern() const { return pattern_; }
  [[nodiscard]] const std::vector<double>& x_lower() const { return xl_; }
  [[nodiscard]] const std::vector<double>& x_upper() const { return xu_; }
  /// Problem::lower_bound_is_open(j) for a finite lower bound, else false.
  [[nodiscard]] bool lower_open(int j) const { return lower_open_[j] != 0; }
  [[nodiscard]] const std::vector<double>& g_lower() const { return gl_; }
  [[nodiscard]] const std::vector<double>& g_upper() const { return gu_; }
  [[nodiscard]] bool row_is_linear(int i) const { return row_linear_[i] != 0; }
  [[nodiscard]] bool objective_is_linear() const { return objective_linear_; }
  [[nodiscard]] int num_nonlinear_rows() const { return num_nonlinear_rows_; }
  /// Jacobian entry positions (into pattern order) of each row.
  [[nodiscard]] const std::vector<int>& row_entry_start() const {
    return row_entry_start_;
  }
  [[nodiscard]] const std::vector<int>& row_entries() const {
    return row_entries_;
  }

  /// The problem's start point projected on the column bounds.
  [[nodiscard]] std::vector<double> StartPoint() const;

  /// Evaluates f and g at p.x. Returns false on failure.
  [[nodiscard]] bool EvaluateValues(EvaluatedPoint& p) const;
  /// Evaluates the gradient and Jacobian at p.x. Returns false on failure.
  [[nodiscard]] bool EvaluateDerivatives(EvaluatedPoint& p) const;

  /// Violation of row i with value gi (0 if within bounds).
  [[nodiscard]] double RowViolation(int i, double gi) const;
  /// True if row i's violation is within the tolerance.
  [[nodiscard]] bool RowFeasible(int i, double gi) const;
  /// Largest absolute violation of rows and column bounds at p.
  [[nodiscard]] double MaxViolation(const EvaluatedPoint& p) const;
  /// l1 sum of row violations (columns are kept feasible by construction).
  [[nodiscard]] double L1Violation(const EvaluatedPoint& p) const;
  /// Every row and column within tolerance.
  [[nodiscard]] bool IsFeasible(const EvaluatedPoint& p) const;
  /// Rows outside tolerance.
  void ViolatedRows(const EvaluatedPoint& p, std::vector<int>& rows) const;
  /// Clamps x into the column bounds.
  void ProjectOnBounds(std::vector<double>& x) const;

  /// Seconds spent in problem evaluations so far.
  [[nodiscard]] double evaluation_seconds() const { return eval_seconds_; }
  [[nodiscard]] long evaluations() const { return evaluations_; }

  /// Seconds spent in KKT work on this model so far (ComputeKkt and
  /// PolishKkt: least-squares multipliers, Newton polishes, their sparse
  /// QR factorizations), without the problem evaluations they made, which
  /// evaluation_seconds() has. So the two never count the same second.
  [[nodiscard]] double kkt_seconds() const { return kkt_seconds_; }
  /// Times one KKT computation into kkt_seconds() while it lives; nested
  /// ones (a polish's own estimates) count once, in the outermost.
  class KktTimer {
   public:
    explicit KktTimer(const NlpModel& model);
    ~KktTimer();
    KktTimer(const KktTimer&) = delete;
    KktTimer& operator=(const KktTimer&) = delete;

   private:
    const NlpModel& model_;
    bool outermost_;
    double eval_start_;
    std::chrono::steady_clock::time_point start_;
  };

 private:
  std::string Validate();
  [[nodiscard]] double Tolerance(double bound) const;

  const Problem& problem_;
  FeasibilityTolerance tol_;
  std::string error_;
  int n_ = 0, m_ = 0;
  std::vector<double> xl_, xu_, gl_, gu_;
  std::vector<char> lower_open_;  // per variable, see lower_open()
  SparsityPattern pattern_;
  std::vector<char> row_linear_;
  bool objective_linear_ = false;
  int num_nonlinear_rows_ = 0;
  std::vector<int> row_entry_start_, row_entries_;
  mutable double eval_seconds_ = 0.0;
  mutable long evaluations_ = 0;
  mutable double kkt_seconds_ = 0.0;
  mutable int kkt_depth_ = 0;  // KktTimers alive
};

}  // namespace slp::internal
