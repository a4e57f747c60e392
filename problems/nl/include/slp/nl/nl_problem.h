// slp/nl/nl_problem.h — an AMPL .nl model as an slp::Problem.
//
//     slp::nl::NlProblem problem("model.nl");      // throws slp::nl::NlError
//     slp::SolveResult result = slp::Solve(problem, options);
//     double f = problem.ModelObjective(result.objective);  // model's sense
//
// The model is read with the AMPL Solver Library (ASL, fg_read). ASL's own
// error handling calls exit(); this class never lets it: the file is checked
// (exists, readable, well-formed header, sizes consistent with its length)
// before ASL sees it, and the reader runs with ASL_return_read_err and an
// err_jmp hook, so a missing, truncated or corrupt file raises NlError with
// ASL's message. Evaluations run with an nerror pointer: an evaluation error
// (log of a negative number, say) returns EvalStatus::kFailed.
//
// Conventions:
//  - Only the first objective is used. A model without an objective has
//    f = 0. A maximisation (objtype 1) is negated internally, so objective()
//    and objective_gradient() always describe a minimisation;
//    ModelObjective() converts back to the model's own sense.
//  - Rows are in ASL's order (nonlinear first): row i is linear iff
//    i >= num_nonlinear_constraints(). The objective is linear iff nlo == 0.
//  - +-Infinity bounds (and any |bound| >= 1e300) become +-slp::kInfinity.
//  - The start point is the model's x0 (variables without an initial value
//    start at 0, as in AMPL).
//  - Integer variables are read as continuous (integer_variables() counts
//    them so a caller can warn). Logical and complementarity constraints are
//    rejected with NlError.
//
// Several NlProblem objects may be alive at once: every ASL call first sets
// ASL's global cur_ASL to this object's ASL. Calls are not thread-safe
// (ASL keeps per-model evaluation state).
#pragma once

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "slp/problem.h"

namespace slp::nl {

/// Raised for any problem opening, reading or writing a .nl / .sol file.
class NlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// AMPL solve_result_num ranges (the codes written to the .sol file).
namespace solve_result {
inline constexpr int kSolved = 0;        ///< 0-99: optimal / converged.
inline constexpr int kSolvedMaybe = 100; ///< 100-199: solved, maybe not opt.
inline constexpr int kInfeasible = 200;  ///< 200-299: infeasible.
inline constexpr int kUnbounded = 300;   ///< 300-399: unbounded.
inline constexpr int kLimit = 400;       ///< 400-499: limit reached.
inline constexpr int kFailure = 500;     ///< 500-599: failure.
}  // namespace solve_result

class NlProblem final : public Problem {
 public:
  /// Reads `path`. If `path` does not exist but `path + ".nl"` does, that is
  /// read (AMPL passes the stub without ".nl"). The file name must end in
  /// ".nl". Throws NlError on any failure.
  explicit NlProblem(const std::string& path);
  ~NlProblem() override;
  NlProblem(const NlProblem&) = delete;
  NlProblem& operator=(const NlProblem&) = delete;

  // ---- slp::Problem -----------------------------------------------------
  [[nodiscard]] int num_variables() const override { return n_; }
  [[nodiscard]] int num_constraints() const override { return m_; }
  void variable_bounds(std::span<double> lower,
                       std::span<double> upper) const override;
  void constraint_bounds(std::span<double> lower,
                         std::span<double> upper) const override;
  [[nodiscard]] bool start_point(std::span<double> x) const override;
  [[nodiscard]] bool constraint_is_linear(int row) const override;
  [[nodiscard]] bool objective_is_linear() const override;
  [[nodiscard]] EvalStatus objective(std::span<const double> x,
                                     double& f) const override;
  [[nodiscard]] EvalStatus objective_gradient(
      std::span<const double> x, std::span<double> gradient) const override;
  [[nodiscard]] EvalStatus constraints(std::span<const double> x,
                                       std::span<double> g) const override;
  [[nodiscard]] SparsityPattern jacobian_structure() const override;
  [[nodiscard]] EvalStatus jacobian_values(
      std::span<const double> x, std::span<double> values) const override;
  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] std::string variable_name(int j) const override;
  [[nodiscard]] std::string constraint_name(int i) const override;

  // ---- model information ---------------------------------------------------
  /// The .nl file actually read.
  [[nodiscard]] const std::string& path() const { return path_; }
  /// path() without ".nl"; the default .sol file is stub() + ".sol".
  [[nodiscard]] const std::string& stub() const { return stub_; }
  /// True if the model maximises its objective.
  [[nodiscard]] bool maximize() const { return maximize_; }
  /// True if the model has an objective (n_obj > 0).
  [[nodiscard]] bool has_objective() const { return has_objective_; }
  /// Converts an internal (minimisation) objective value to the model's sense.
  [[nodiscard]] double ModelObjective(double internal) const {
    return maximize_ ? -internal : internal;
  }
  /// Rows [0, num_nonlinear_constraints()) are nonlinear, the rest linear.
  [[nodiscard]] int num_nonlinear_constraints() const { return nlc_; }
  /// Number of variables declared integer or binary (relaxed here).
  [[nodiscard]] int integer_variables() const { return integer_variables_; }
  /// Number of equality rows (lower == upper).
  [[nodiscard]] int num_equality_constraints() const;
  /// Number of ranged rows (finite lower < finite upper).
  [[nodiscard]] int num_ranged_constraints() const;

  // ---- AMPL solution file ------------------------------------------------
  /// Default .sol path: stub() + ".sol".
  [[nodiscard]] std::string DefaultSolutionPath() const { return stub_ + ".sol"; }
  /// Writes an AMPL .sol file through ASL's write_sol: `message` (the solve
  /// message AMPL shows), `solve_result_num` (see solve_result), the primal
  /// point x (length n, may be empty to write none) and the row multipliers
  /// `y` in AMPL's sign convention (length m, may be empty). AMPL's
  /// convention: for the model as written (either sense), y_i is the
  /// derivative of the optimal objective with respect to the row's active
  /// bound, i.e. grad f = sum_i y_i grad g_i + bound duals at a KKT point.
  /// Throws NlError if the file cannot be written.
  void WriteSolution(const std::string& message, std::span<const double> x,
                     std::span<const double> y, int solve_result_num,
                     const std::string& sol_path = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::string stub_;
  std::string name_;
  int n_ = 0;
  int m_ = 0;
  int nlc_ = 0;
  int nlo_ = 0;
  int integer_variables_ = 0;
  bool maximize_ = false;
  bool has_objective_ = false;
  std::vector<double> x_lower_, x_upper_, g_lower_, g_upper_, x0_;
  bool has_x0_ = false;
  SparsityPattern structure_;
};

}  // namespace slp::nl
