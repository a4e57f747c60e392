// ipopt_path.cpp — the path NLP as an Ipopt TNLP (see ipopt_path.h).
#include "ipopt_path.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>
#include <string>

#include "path_hessian.h"
#include "slp/path/path_problem.h"

namespace pathbench {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class PathTnlp final : public Ipopt::TNLP {
 public:
  explicit PathTnlp(const slp::path::PathSpec& spec)
      : problem_(spec, slp::path::RowForm::kScaled), hessian_(spec) {
    n_ = problem_.num_variables();
    m_ = problem_.num_constraints();
    pattern_ = problem_.jacobian_structure();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = static_cast<Index>(pattern_.size());
    nnz_h_lag = hessian_.num_entries();
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    std::span<double> xl(x_l, n), xu(x_u, n), gl(g_l, m), gu(g_u, m);
    problem_.variable_bounds(xl, xu);
    problem_.constraint_bounds(gl, gu);
    for (double& v : xu) if (std::isinf(v)) v = 2e19;
    for (double& v : gl) if (std::isinf(v)) v = -2e19;
    return true;
  }

  bool get_constraints_linearity(Index m, LinearityType* types) override {
    for (Index i = 0; i < m; ++i)
      types[i] = problem_.constraint_is_linear(i) ? Ipopt::TNLP::LINEAR : Ipopt::TNLP::NON_LINEAR;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*,
                          Index, bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    return problem_.start_point(std::span<double>(x, n));
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Timer t(eval_seconds_);
    return problem_.objective({x, static_cast<std::size_t>(n)}, f) == slp::EvalStatus::kOk;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Timer t(eval_seconds_);
    return problem_.objective_gradient({x, static_cast<std::size_t>(n)},
                                       {grad, static_cast<std::size_t>(n)}) ==
           slp::EvalStatus::kOk;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Timer t(eval_seconds_);
    return problem_.constraints({x, static_cast<std::size_t>(n)},
                                {g, static_cast<std::size_t>(m)}) == slp::EvalStatus::kOk;
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    const Timer t(eval_seconds_);
    if (values == nullptr) {
      std::copy(pattern_.rows.begin(), pattern_.rows.end(), rows);
      std::copy(pattern_.cols.begin(), pattern_.cols.end(), cols);
      return true;
    }
    return problem_.jacobian_values({x, static_cast<std::size_t>(n)},
                                    {values, static_cast<std::size_t>(nele)}) ==
           slp::EvalStatus::kOk;
  }
  bool eval_h(Index n, const Number* x, bool, Number, Index m, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    const Timer t(eval_seconds_);
    if (values == nullptr) {
      std::copy(hessian_.rows().begin(), hessian_.rows().end(), rows);
      std::copy(hessian_.cols().begin(), hessian_.cols().end(), cols);
      return true;
    }
    // The objective is linear: obj_factor contributes nothing.
    hessian_.Values({x, static_cast<std::size_t>(n)}, {lambda, static_cast<std::size_t>(m)},
                    {values, static_cast<std::size_t>(nele)});
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
  }

  [[nodiscard]] const std::vector<double>& x() const { return x_; }
  [[nodiscard]] double eval_seconds() const { return eval_seconds_; }
  [[nodiscard]] const slp::path::PathProblem& problem() const { return problem_; }

 private:
  struct Timer {
    explicit Timer(double& sink) : sink_(sink), t0_(std::chrono::steady_clock::now()) {}
    ~Timer() {
      sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    double& sink_;
    std::chrono::steady_clock::time_point t0_;
  };

  slp::path::PathProblem problem_;
  ScaledPathHessian hessian_;
  slp::SparsityPattern pattern_;
  int n_ = 0, m_ = 0;
  std::vector<double> x_;
  double eval_seconds_ = 0.0;
};

const char* StatusText(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    default: return "Ipopt_Error";
  }
}

}  // namespace

IpoptOutcome SolveWithIpopt(const slp::path::PathSpec& spec, const SolveSettings& settings) {
  IpoptOutcome out;
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<PathTnlp> tnlp = new PathTnlp(spec);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", settings.ipopt_tol);
  app->Options()->SetNumericValue("constr_viol_tol", settings.ipopt_constr_viol_tol);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("max_iter", settings.ipopt_max_iter);
  app->Options()->SetStringValue("hessian_approximation", "exact");
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(tnlp);
  out.measurement.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.measurement.ok = true;
  out.measurement.status = StatusText(status);
  if (Ipopt::IsValid(app->Statistics()))
    out.measurement.iterations = app->Statistics()->IterationCount();
  out.measurement.evaluation_seconds = tnlp->eval_seconds();
  out.x = tnlp->x();
  if (static_cast<int>(out.x.size()) == tnlp->problem().num_variables()) {
    double f = 0.0;
    (void)tnlp->problem().objective(out.x, f);
    out.measurement.et = f;
    out.measurement.relative_violation = tnlp->problem().MaxRelativeViolation(out.x);
  } else {
    out.measurement.et = std::nan("");
    out.measurement.relative_violation = std::nan("");
  }
  return out;
}

}  // namespace pathbench
