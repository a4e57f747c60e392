// test_problems.h — small NLPs with known answers for the engine tests.
#pragma once

#include <cmath>
#include <functional>
#include <span>
#include <vector>

#include "slp/problem.h"

namespace slp::testing {

/// A tiny problem with a dense Jacobian, defined by lambdas.
class SmallProblem : public Problem {
 public:
  using Fn = std::function<double(std::span<const double>)>;
  using GradFn = std::function<void(std::span<const double>, std::span<double>)>;

  int n = 2;
  std::vector<double> xl, xu, gl, gu, x0;
  Fn f;
  GradFn df;
  std::vector<Fn> g;
  std::vector<GradFn> dg;
  std::vector<bool> linear;
  bool linear_objective = false;
  std::function<bool(std::span<double>)> reset_fn;
  std::function<bool(std::span<double>)> leave_fn;  ///< leave_local_minimum
  std::function<bool(std::span<const double>)> domain;  ///< false = eval fails
  std::vector<bool> open_lower;  ///< lower_bound_is_open(j); empty = none

  int num_variables() const override { return n; }
  int num_constraints() const override { return static_cast<int>(g.size()); }
  void variable_bounds(std::span<double> lo, std::span<double> up) const override {
    for (int j = 0; j < n; ++j) { lo[j] = xl[j]; up[j] = xu[j]; }
  }
  void constraint_bounds(std::span<double> lo, std::span<double> up) const override {
    for (std::size_t i = 0; i < g.size(); ++i) { lo[i] = gl[i]; up[i] = gu[i]; }
  }
  bool start_point(std::span<double> x) const override {
    if (x0.empty()) return false;
    for (int j = 0; j < n; ++j) x[j] = x0[j];
    return true;
  }
  bool constraint_is_linear(int i) const override { return !linear.empty() && linear[i]; }
  bool objective_is_linear() const override { return linear_objective; }
  bool lower_bound_is_open(int j) const override { return !open_lower.empty() && open_lower[j]; }
  EvalStatus objective(std::span<const double> x, double& v) const override {
    if (domain && !domain(x)) return EvalStatus::kFailed;
    v = f(x);
    return EvalStatus::kOk;
  }
  EvalStatus objective_gradient(std::span<const double> x, std::span<double> d) const override {
    if (domain && !domain(x)) return EvalStatus::kFailed;
    df(x, d);
    return EvalStatus::kOk;
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> v) const override {
    if (domain && !domain(x)) return EvalStatus::kFailed;
    for (std::size_t i = 0; i < g.size(); ++i) v[i] = g[i](x);
    return EvalStatus::kOk;
  }
  SparsityPattern jacobian_structure() const override {
    SparsityPattern p;
    for (std::size_t i = 0; i < g.size(); ++i)
      for (int j = 0; j < n; ++j) { p.rows.push_back(static_cast<int>(i)); p.cols.push_back(j); }
    return p;
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    if (domain && !domain(x)) return EvalStatus::kFailed;
    std::vector<double> row(n);
    for (std::size_t i = 0; i < g.size(); ++i) {
      dg[i](x, row);
      for (int j = 0; j < n; ++j) v[i * n + j] = row[j];
    }
    return EvalStatus::kOk;
  }
  bool reset(std::span<double> x) const override { return reset_fn ? reset_fn(x) : false; }
  bool leave_local_minimum(std::span<double> x) const override {
    return leave_fn ? leave_fn(x) : false;
  }
};

/// min -x - y  s.t.  x^2 + y^2 <= 1, -2 <= x, y <= 2: optimum on the curved
/// constraint at (1/sqrt2, 1/sqrt2), f* = -sqrt2.
inline SmallProblem Disk(std::vector<double> start = {0.0, 0.0}) {
  SmallProblem p;
  p.n = 2;
  p.xl = {-2, -2};
  p.xu = {2, 2};
  p.x0 = start;
  p.linear_objective = true;
  p.f = [](auto x) { return -x[0] - x[1]; };
  p.df = [](auto, auto d) { d[0] = -1; d[1] = -1; };
  p.g = {[](auto x) { return x[0] * x[0] + x[1] * x[1]; }};
  p.dg = {[](auto x, auto d) { d[0] = 2 * x[0]; d[1] = 2 * x[1]; }};
  p.gl = {-kInfinity};
  p.gu = {1.0};
  return p;
}

/// min -x  s.t.  y - x^2 >= 0 ... a vertex optimum of two curved rows:
/// min x + y s.t. x*y >= 1, x + 2y <= 10 (linear), 0.1 <= x, y <= 10.
/// Optimum (1, 1), f* = 2 (on the hyperbola).
inline SmallProblem Hyperbola(std::vector<double> start = {4.0, 2.0}) {
  SmallProblem p;
  p.n = 2;
  p.xl = {0.1, 0.1};
  p.xu = {10, 10};
  p.x0 = start;
  p.linear_objective = true;
  p.f = [](auto x) { return x[0] + x[1]; };
  p.df = [](auto, auto d) { d[0] = 1; d[1] = 1; };
  p.g = {[](auto x) { return x[0] * x[1]; }, [](auto x) { return x[0] + 2 * x[1]; }};
  p.dg = {[](auto x, auto d) { d[0] = x[1]; d[1] = x[0]; },
          [](auto, auto d) { d[0] = 1; d[1] = 2; }};
  p.gl = {1.0, -kInfinity};
  p.gu = {kInfinity, 10.0};
  p.linear = {false, true};
  return p;
}

/// min (x-1)^2 + (y-2)^2  s.t.  x + y <= 2: optimum (0.5, 1.5), f* = 0.5,
/// not at a vertex of the linearisation.
inline SmallProblem QuadraticNonVertex(std::vector<double> start = {0.0, 0.0}) {
  SmallProblem p;
  p.n = 2;
  p.xl = {-10, -10};
  p.xu = {10, 10};
  p.x0 = start;
  p.f = [](auto x) { return (x[0] - 1) * (x[0] - 1) + (x[1] - 2) * (x[1] - 2); };
  p.df = [](auto x, auto d) { d[0] = 2 * (x[0] - 1); d[1] = 2 * (x[1] - 2); };
  p.g = {[](auto x) { return x[0] + x[1]; }};
  p.dg = {[](auto, auto d) { d[0] = 1; d[1] = 1; }};
  p.gl = {-kInfinity};
  p.gu = {2.0};
  p.linear = {true};
  return p;
}

}  // namespace slp::testing
