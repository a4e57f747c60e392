// hs071_plugin.cpp — Hock & Schittkowski problem 71 as an slp plug-in.
//
//     minimise    x1 x4 (x1 + x2 + x3) + x3
//     subject to  x1 x2 x3 x4 >= 25
//                 x1^2 + x2^2 + x3^2 + x4^2 = 40
//                 1 <= x1, x2, x3, x4 <= 5,     start (1, 5, 5, 1)
//
// optimum f* = 17.0140173 at (1, 4.7430, 3.8211, 1.3794).
//
// Plug-in arguments (slp --plugin libhs071.so --plugin-args "..."):
//     --derivatives analytic   hand-written gradient and Jacobian (default)
//     --derivatives autodiff   slp::AutoDiffProblem (Eigen forward mode)
//     --derivatives fd         slp::FiniteDifferenceProblem around a
//                              values-only class
//     --wrong-jacobian         (analytic only) a deliberate bug in one
//                              Jacobian entry, for the derivative checker
//     --throw-after N          (analytic only) the objective throws
//                              std::runtime_error after N evaluations, to
//                              exercise the caller's error path
//     --record FILE            (analytic only) each call of the optional
//                              lower_bound_is_open and leave_local_minimum
//                              appends a line to FILE (both answer "no"),
//                              to check that a host forwards them
//
// The entry points are written out by hand below to show the C interface;
// a plug-in with one problem class can use SLP_DEFINE_PLUGIN(Class) instead.
#include <cmath>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "slp/derivatives.h"
#include "slp/plugin.h"

namespace {

constexpr double kStart[4] = {1.0, 5.0, 5.0, 1.0};

// Bounds and sizes shared by the three variants.
class Hs071Base : public slp::Problem {
 public:
  int num_variables() const override { return 4; }
  int num_constraints() const override { return 2; }
  void variable_bounds(std::span<double> lower, std::span<double> upper) const override {
    for (int j = 0; j < 4; ++j) {
      lower[j] = 1.0;
      upper[j] = 5.0;
    }
  }
  void constraint_bounds(std::span<double> lower, std::span<double> upper) const override {
    lower[0] = 25.0;
    upper[0] = slp::kInfinity;
    lower[1] = 40.0;
    upper[1] = 40.0;
  }
  bool start_point(std::span<double> x) const override {
    std::copy(kStart, kStart + 4, x.begin());
    return true;
  }
  slp::EvalStatus objective(std::span<const double> x, double& f) const override {
    f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    return slp::EvalStatus::kOk;
  }
  slp::EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
    return slp::EvalStatus::kOk;
  }
  slp::SparsityPattern jacobian_structure() const override {
    slp::SparsityPattern p;
    for (int i = 0; i < 2; ++i) {
      for (int j = 0; j < 4; ++j) {
        p.rows.push_back(i);
        p.cols.push_back(j);
      }
    }
    return p;
  }
  std::string name() const override { return "hs071"; }
};

// 1. Hand-written derivatives.
class Hs071Analytic final : public Hs071Base {
 public:
  Hs071Analytic(bool wrong_jacobian, long throw_after, std::string record)
      : wrong_(wrong_jacobian), throw_after_(throw_after), record_(std::move(record)) {}
  // With --record the optional calls leave a line in the file (and change
  // nothing): what a host that wraps the problem forwards is seen there.
  bool lower_bound_is_open(int j) const override {
    Record("lower_bound_is_open " + std::to_string(j));
    return false;
  }
  bool leave_local_minimum(std::span<double> x) const override {
    (void)x;
    Record("leave_local_minimum");
    return false;
  }
  slp::EvalStatus objective(std::span<const double> x, double& f) const override {
    if (throw_after_ >= 0 && ++calls_ > throw_after_) {
      throw std::runtime_error("hs071: deliberate failure after " +
                               std::to_string(throw_after_) + " objective evaluations");
    }
    return Hs071Base::objective(x, f);
  }
  slp::EvalStatus objective_gradient(std::span<const double> x,
                                     std::span<double> g) const override {
    g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1.0;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
    return slp::EvalStatus::kOk;
  }
  slp::EvalStatus jacobian_values(std::span<const double> x,
                                  std::span<double> v) const override {
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    v[4] = 2.0 * x[0];
    v[5] = 2.0 * x[1];
    v[6] = 2.0 * x[2];
    v[7] = wrong_ ? 3.0 * x[3] : 2.0 * x[3];  // the deliberate bug
    return slp::EvalStatus::kOk;
  }

 private:
  void Record(const std::string& line) const {
    if (record_.empty()) return;
    std::ofstream(record_, std::ios::app) << line << '\n';
  }

  bool wrong_;
  long throw_after_;
  std::string record_;
  mutable long calls_ = 0;
};

// 2. Values only; FiniteDifferenceProblem supplies the derivatives.
class Hs071Values final : public Hs071Base {
 public:
  slp::EvalStatus objective_gradient(std::span<const double>,
                                     std::span<double>) const override {
    return slp::EvalStatus::kFailed;  // never called through the adaptor
  }
  slp::EvalStatus jacobian_values(std::span<const double>,
                                  std::span<double>) const override {
    return slp::EvalStatus::kFailed;
  }
};

// 3. A templated functor for AutoDiffProblem.
struct Hs071Functor {
  template <class T>
  T objective(const T* x) const {
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
  template <class T>
  void operator()(const T* x, T* g) const {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  }
};

slp::Problem* MakeAutoDiff() {
  slp::ProblemSpec spec;
  spec.name = "hs071";
  spec.variable_lower.assign(4, 1.0);
  spec.variable_upper.assign(4, 5.0);
  spec.constraint_lower = {25.0, 40.0};
  spec.constraint_upper = {slp::kInfinity, 40.0};
  spec.start.assign(kStart, kStart + 4);
  // No spec.pattern: the structure is detected with AutoDiff at the start.
  return new slp::AutoDiffProblem<Hs071Functor>(Hs071Functor{}, spec);
}

std::string& LastError() {
  static std::string error;
  return error;
}

slp::Problem* Create(int argc, const char* const* argv) {
  std::string derivatives = "analytic";
  bool wrong = false;
  long throw_after = -1;
  std::string record;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--derivatives" && i + 1 < argc) {
      derivatives = argv[++i];
    } else if (a.rfind("--derivatives=", 0) == 0) {
      derivatives = a.substr(14);
    } else if (a == "--wrong-jacobian") {
      wrong = true;
    } else if (a == "--throw-after" && i + 1 < argc) {
      throw_after = std::stol(argv[++i]);
    } else if (a == "--record" && i + 1 < argc) {
      record = argv[++i];
    } else {
      throw std::invalid_argument("hs071 plug-in: unknown argument '" + a +
                                  "' (use --derivatives analytic|autodiff|fd, "
                                  "--wrong-jacobian, --throw-after N, --record FILE)");
    }
  }
  if (derivatives == "analytic") return new Hs071Analytic(wrong, throw_after, record);
  if (wrong || throw_after >= 0 || !record.empty()) {
    throw std::invalid_argument(
        "hs071 plug-in: --wrong-jacobian, --throw-after and --record need analytic "
        "derivatives");
  }
  if (derivatives == "autodiff") return MakeAutoDiff();
  if (derivatives == "fd") {
    return new slp::FiniteDifferenceProblem(std::make_unique<Hs071Values>());
  }
  throw std::invalid_argument("hs071 plug-in: --derivatives must be analytic, autodiff "
                              "or fd, not '" + derivatives + "'");
}

}  // namespace

// ---- the plug-in entry points (see slp/plugin.h) ---------------------------
SLP_PLUGIN_EXPORT slp::Problem* slp_create_problem(int argc, const char* const* argv) {
  try {
    LastError().clear();
    return Create(argc, argv);
  } catch (const std::exception& e) {
    LastError() = e.what();
  } catch (...) {
    LastError() = "unknown error";
  }
  return nullptr;  // never let an exception cross the C boundary
}

SLP_PLUGIN_EXPORT void slp_destroy_problem(slp::Problem* problem) { delete problem; }

SLP_PLUGIN_EXPORT int slp_plugin_abi_version() { return SLP_PLUGIN_ABI_VERSION; }

SLP_PLUGIN_EXPORT const char* slp_plugin_last_error() { return LastError().c_str(); }
