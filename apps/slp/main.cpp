// slp — solve an AMPL .nl model or a plug-in problem with the SLP engine.
//
//   slp model.nl [--algorithm map|dapa|trust-region] [--max-iterations N]
//       [--time-limit S] [--tolerance X] [--output result.json] [--quiet]
//       [--check-derivatives] [--finite-differences] [key=value ...]
//   slp --plugin libproblem.so [--plugin-args "..."] [options as above]
//   slp stub -AMPL [key=value ...]       (AMPL / Pyomo / JuMP solver protocol)
//   slp -=                               (list the key=value options)
//
// Exit status: 0 converged (and, in -AMPL mode, every completed solve),
// 1 the solve ended without convergence, 2 bad input or an error,
// 3 --check-derivatives found wrong derivatives.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "run_options.h"
#include "slp/derivatives.h"
#include "slp/nl/nl_problem.h"
#include "slp/plugin.h"
#include "slp/solver.h"

#ifndef SLP_VERSION_STRING
#define SLP_VERSION_STRING "0.0"
#endif

namespace {

using slp::EvalStatus;
using slp_app::RunSettings;

constexpr int kExitConverged = 0;
constexpr int kExitNotConverged = 1;
constexpr int kExitError = 2;
constexpr int kExitDerivativeErrors = 3;

// ---------------------------------------------------------------------------
// A Problem wrapper that turns exceptions from evaluations into kFailed and
// remembers the first one, so a throwing plug-in ends the run with its
// message instead of terminating the program.
// ---------------------------------------------------------------------------
class GuardedProblem final : public slp::Problem {
 public:
  explicit GuardedProblem(const slp::Problem& inner) : inner_(inner) {}
  [[nodiscard]] bool threw() const { return !error_.empty(); }
  [[nodiscard]] const std::string& error() const { return error_; }

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void variable_bounds(std::span<double> l, std::span<double> u) const override {
    inner_.variable_bounds(l, u);
  }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override {
    inner_.constraint_bounds(l, u);
  }
  bool start_point(std::span<double> x) const override { return inner_.start_point(x); }
  bool constraint_is_linear(int row) const override { return inner_.constraint_is_linear(row); }
  bool objective_is_linear() const override { return inner_.objective_is_linear(); }
  EvalStatus objective(std::span<const double> x, double& f) const override {
    return Guard("objective", [&] { return inner_.objective(x, f); });
  }
  EvalStatus objective_gradient(std::span<const double> x, std::span<double> g) const override {
    return Guard("objective_gradient", [&] { return inner_.objective_gradient(x, g); });
  }
  EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    return Guard("constraints", [&] { return inner_.constraints(x, g); });
  }
  slp::SparsityPattern jacobian_structure() const override {
    return inner_.jacobian_structure();
  }
  EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    return Guard("jacobian_values", [&] { return inner_.jacobian_values(x, v); });
  }
  EvalStatus constraints_of_rows(std::span<const double> x, std::span<const int> rows,
                                 std::span<double> g) const override {
    return Guard("constraints_of_rows", [&] { return inner_.constraints_of_rows(x, rows, g); });
  }
  EvalStatus jacobian_values_of_rows(std::span<const double> x, std::span<const int> rows,
                                     std::span<double> v) const override {
    return Guard("jacobian_values_of_rows",
                 [&] { return inner_.jacobian_values_of_rows(x, rows, v); });
  }
  bool lower_bound_is_open(int j) const override { return inner_.lower_bound_is_open(j); }
  bool reset(std::span<double> x) const override {
    return GuardHook("reset", [&] { return inner_.reset(x); });
  }
  bool leave_local_minimum(std::span<double> x) const override {
    return GuardHook("leave_local_minimum", [&] { return inner_.leave_local_minimum(x); });
  }
  std::string name() const override { return inner_.name(); }
  std::string variable_name(int j) const override { return inner_.variable_name(j); }
  std::string constraint_name(int i) const override { return inner_.constraint_name(i); }

 private:
  // call(), or `failed` once it threw (the message is remembered): an
  // evaluation fails, a hook moved nothing.
  template <class R, class F>
  R Guarded(const char* what, R failed, F&& call) const {
    try {
      return call();
    } catch (const std::exception& e) {
      Remember(what, e.what());
    } catch (...) {
      Remember(what, "unknown exception");
    }
    return failed;
  }
  template <class F>
  EvalStatus Guard(const char* what, F&& call) const {
    return Guarded(what, EvalStatus::kFailed, call);
  }
  template <class F>
  bool GuardHook(const char* what, F&& call) const {
    return Guarded(what, false, call);
  }
  void Remember(const char* what, const std::string& message) const {
    if (error_.empty()) error_ = std::string(what) + " threw: " + message;
  }
  const slp::Problem& inner_;
  mutable std::string error_;
};

/// Stops the solve as soon as the guard saw an exception.
class GuardObserver final : public slp::IterationObserver {
 public:
  explicit GuardObserver(const GuardedProblem& guard) : guard_(guard) {}
  slp::ObserverAction OnIteration(const slp::IterationRecord&) override {
    return guard_.threw() ? slp::ObserverAction::kStop : slp::ObserverAction::kContinue;
  }

 private:
  const GuardedProblem& guard_;
};

// ---------------------------------------------------------------------------
// The model: a .nl file or a plug-in, possibly with finite differences.
// ---------------------------------------------------------------------------
struct Model {
  std::unique_ptr<slp::nl::NlProblem> nl;
  slp::LoadedPlugin plugin;
  std::unique_ptr<slp::FiniteDifferenceProblem> fd;
  std::unique_ptr<GuardedProblem> guard;

  [[nodiscard]] const slp::Problem& base() const {
    if (nl) return *nl;
    return plugin.problem();
  }
  [[nodiscard]] const slp::Problem& problem() const { return *guard; }
  [[nodiscard]] double ModelObjective(double f) const { return nl ? nl->ModelObjective(f) : f; }
  [[nodiscard]] bool maximize() const { return nl && nl->maximize(); }

  void Finish(bool finite_differences) {
    const slp::Problem* p = &base();
    if (finite_differences) {
      fd = std::make_unique<slp::FiniteDifferenceProblem>(*p);
      p = fd.get();
    }
    guard = std::make_unique<GuardedProblem>(*p);
  }
};

nlohmann::json Number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::json Numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double d : v) a.push_back(Number(d));
  return a;
}

void WriteJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// The start point the checker uses: the problem's, or 0, moved into the
/// bounds.
std::vector<double> CheckPoint(const slp::Problem& p) {
  const int n = p.num_variables();
  std::vector<double> x(n, 0.0), lo(n), hi(n);
  (void)p.start_point(x);
  p.variable_bounds(lo, hi);
  for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], lo[j], std::max(lo[j], hi[j]));
  return x;
}

nlohmann::json ReportJson(const slp::DerivativeCheckReport& r) {
  nlohmann::json j;
  j["ok"] = r.ok();
  j["status"] = r.status == EvalStatus::kOk ? "ok" : "evaluation_failed";
  if (!r.message.empty()) j["message"] = r.message;
  j["gradient_entries_checked"] = r.gradient_entries_checked;
  j["jacobian_entries_checked"] = r.jacobian_entries_checked;
  j["gradient_errors"] = r.gradient_errors;
  j["jacobian_errors"] = r.jacobian_errors;
  j["missing_structure"] = r.missing_structure;
  j["max_relative_error"] = Number(r.max_relative_error);
  auto entries = [](const std::vector<slp::DerivativeEntry>& list) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : list) {
      a.push_back({{"row", e.row},
                   {"col", e.col},
                   {"analytic", Number(e.analytic)},
                   {"finite_difference", Number(e.finite_difference)},
                   {"relative_error", Number(e.relative_error)},
                   {"in_structure", e.in_structure}});
    }
    return a;
  };
  j["worst"] = entries(r.worst);
  j["missing"] = entries(r.missing);
  return j;
}

/// AMPL solve_result_num for a status (see docs/plugins.md / --help).
int SolveResultNum(const slp::SolveResult& r, bool evaluation_threw) {
  namespace sr = slp::nl::solve_result;
  if (evaluation_threw) return sr::kFailure + 20;
  switch (r.status) {
    case slp::SolveStatus::kConverged: return r.feasible ? sr::kSolved : sr::kSolvedMaybe + 1;
    case slp::SolveStatus::kStalled: return sr::kSolvedMaybe;
    case slp::SolveStatus::kInfeasibleProblem: return sr::kInfeasible;
    case slp::SolveStatus::kIterationLimit: return sr::kLimit;
    case slp::SolveStatus::kTimeLimit: return sr::kLimit + 1;
    case slp::SolveStatus::kStoppedByObserver: return sr::kLimit + 2;
    case slp::SolveStatus::kEvaluationFailure: return sr::kFailure;
    case slp::SolveStatus::kLpFailure: return sr::kFailure + 1;
    case slp::SolveStatus::kStepBoundsCollapsed: return sr::kFailure + 2;
    case slp::SolveStatus::kContractionLimit: return sr::kFailure + 3;
    case slp::SolveStatus::kInfeasibleStart: return sr::kFailure + 4;
    case slp::SolveStatus::kInvalidProblem: return sr::kFailure + 10;
    case slp::SolveStatus::kInvalidOptions: return sr::kFailure + 11;
  }
  return sr::kFailure + 20;
}

std::string StatusText(const slp::SolveResult& r) {
  switch (r.status) {
    case slp::SolveStatus::kConverged: return "Locally optimal solution (KKT test passed)";
    case slp::SolveStatus::kStalled:
      return "Stopped at a feasible point: stop rule met, KKT test not passed";
    case slp::SolveStatus::kIterationLimit: return "Iteration limit reached";
    case slp::SolveStatus::kTimeLimit: return "Time limit reached";
    case slp::SolveStatus::kInfeasibleStart: return "Start point infeasible";
    case slp::SolveStatus::kInfeasibleProblem: return "Problem appears locally infeasible";
    case slp::SolveStatus::kStepBoundsCollapsed: return "MAP step bounds collapsed";
    case slp::SolveStatus::kContractionLimit: return "DAPA contraction limit reached";
    case slp::SolveStatus::kLpFailure: return "LP solver failure";
    case slp::SolveStatus::kEvaluationFailure: return "Model evaluation failed";
    case slp::SolveStatus::kStoppedByObserver: return "Stopped";
    case slp::SolveStatus::kInvalidProblem: return "Invalid problem";
    case slp::SolveStatus::kInvalidOptions: return "Invalid options";
  }
  return "Unknown status";
}

std::string Fmt(double v, int digits = 10) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

struct SolveOutcome {
  slp::SolveResult result;
  bool threw = false;
  std::string error;
};

SolveOutcome RunSolve(const Model& model, const RunSettings& settings, bool log) {
  slp::SolverOptions options = settings.solver;
  if (std::string msg = options.Validate(); !msg.empty()) {
    throw std::invalid_argument("invalid solver options: " + msg);
  }
  GuardObserver guard_observer(*model.guard);
  std::optional<slp::TableLogger> logger;
  if (log) {
    logger.emplace(std::cout, options.algorithm);
    options.observers.push_back(&*logger);
  }
  options.observers.push_back(&guard_observer);
  SolveOutcome out;
  out.result = slp::Solve(model.problem(), options);
  out.threw = model.guard->threw();
  out.error = model.guard->error();
  return out;
}

nlohmann::json ResultJson(const Model& model, const slp::SolveResult& r) {
  nlohmann::json j;
  j["status"] = r.success() ? "converged" : slp::ToString(r.status);
  j["message"] = r.message;
  j["problem"] = model.problem().name();
  j["n"] = model.problem().num_variables();
  j["m"] = model.problem().num_constraints();
  j["algorithm"] = slp::ToString(r.algorithm);
  j["objective"] = Number(model.ModelObjective(r.objective));
  j["sense"] = model.maximize() ? "maximize" : "minimize";
  j["feasible"] = r.feasible;
  j["max_violation"] = Number(r.max_violation);
  j["iterations"] = r.iterations;
  j["lp_solves"] = r.lp_solves;
  j["lp_iterations"] = r.lp_iterations;
  j["solve_seconds"] = Number(r.solve_seconds);
  // Of which (disjoint): the LP backend, problem evaluations, KKT work.
  j["lp_seconds"] = Number(r.lp_seconds);
  j["evaluation_seconds"] = Number(r.evaluation_seconds);
  j["kkt_seconds"] = Number(r.kkt_seconds);
  j["kkt"] = {{"stationarity", Number(r.kkt.stationarity)},
              {"complementarity", Number(r.kkt.complementarity)},
              {"feasibility", Number(r.kkt.feasibility)},
              {"multiplier_source", r.kkt.multiplier_source}};
  j["x"] = Numbers(r.x);
  // Row multipliers in the model's sense: grad f = J^T y + z at a KKT point.
  std::vector<double> y = r.constraint_multipliers;
  if (model.maximize()) {
    for (double& v : y) v = -v;
  }
  j["constraint_multipliers"] = Numbers(y);
  return j;
}

nlohmann::json ErrorJson(const std::string& message) {
  return {{"status", "error"}, {"message", message}};
}

void TryWriteErrorJson(const std::string& path, const std::string& message) {
  if (path.empty()) return;
  try {
    WriteJson(path, ErrorJson(message));
  } catch (...) {
  }
}

// ---------------------------------------------------------------------------
// -AMPL mode
// ---------------------------------------------------------------------------
int RunAmpl(const std::vector<std::string>& args) {
  const std::string banner = std::string("slp ") + SLP_VERSION_STRING;
  std::string stub;
  std::vector<std::string> tokens;
  for (const std::string& a : args) {
    if (a == "-AMPL") continue;
    if (stub.empty() && a.find('=') == std::string::npos && !a.empty() && a[0] != '-') {
      stub = a;
    } else {
      tokens.push_back(a);
    }
  }
  if (stub.empty()) {
    std::cerr << banner << ": -AMPL needs a model stub (slp stub -AMPL)\n";
    return kExitError;
  }
  std::unique_ptr<slp::nl::NlProblem> nl;
  try {
    nl = std::make_unique<slp::nl::NlProblem>(stub);
  } catch (const std::exception& e) {
    std::cerr << banner << ": " << e.what() << "\n";
    return kExitError;
  }
  Model model;
  model.nl = std::move(nl);
  auto fail = [&](const std::string& message) {
    std::cout << banner << ": " << message << "\n";
    try {
      model.nl->WriteSolution(banner + ": " + message, {}, {}, slp::nl::solve_result::kFailure + 20);
    } catch (const std::exception& e) {
      std::cerr << banner << ": " << e.what() << "\n";
    }
    return kExitError;
  };

  RunSettings settings;
  try {
    if (const char* env = std::getenv("slp_options"); env != nullptr) {
      slp_app::ApplyOptionTokens(settings, slp_app::SplitOptionString(env));
    }
    slp_app::ApplyOptionTokens(settings, tokens);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  std::cout << banner << ": " << slp::ToString(settings.solver.algorithm) << " on "
            << model.nl->name() << " (" << model.nl->num_variables() << " variables, "
            << model.nl->num_constraints() << " constraints)\n";
  if (model.nl->integer_variables() > 0) {
    std::cout << banner << ": " << model.nl->integer_variables()
              << " integer variables treated as continuous\n";
  }
  try {
    model.Finish(settings.finite_differences);
    if (settings.check_derivatives) {
      const slp::DerivativeCheckReport report =
          slp::CheckDerivatives(model.problem(), CheckPoint(model.problem()));
      std::cout << report.ToString(&model.problem());
    }
    SolveOutcome out = RunSolve(model, settings, settings.outlev > 0);
    const slp::SolveResult& r = out.result;
    std::string message = banner + ": " + StatusText(r);
    if (out.threw) message = banner + ": model evaluation error: " + out.error;
    message += "\nobjective " + Fmt(model.ModelObjective(r.objective), 15) + "; " +
               std::to_string(r.iterations) + " iterations, " + std::to_string(r.lp_solves) +
               " LPs; max violation " + Fmt(r.max_violation, 3);
    if (!r.message.empty()) message += "\n" + r.message;
    std::vector<double> y = r.constraint_multipliers;
    if (static_cast<int>(y.size()) != model.nl->num_constraints()) y.clear();
    if (model.nl->maximize()) {
      for (double& v : y) v = -v;  // AMPL's duals are for the model's own sense
    }
    std::vector<double> x = r.x;
    if (static_cast<int>(x.size()) != model.nl->num_variables()) x.clear();
    model.nl->WriteSolution(message, x, y, SolveResultNum(r, out.threw));
    std::cout << message << "\n";
    return out.threw ? kExitError : kExitConverged;
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

// ---------------------------------------------------------------------------
// Ordinary command line
// ---------------------------------------------------------------------------
int RunCli(int argc, char** argv) {
  CLI::App app{"slp — sequential linear programming (MAP, DAPA, trust-region SLP) for "
               "AMPL .nl models and plug-in problems"};
  app.set_version_flag("--version", std::string("slp ") + SLP_VERSION_STRING);
  std::string model_path;
  std::vector<std::string> extra;
  std::string algorithm;
  std::optional<int> max_iterations;
  std::optional<double> time_limit;
  std::optional<double> tolerance;
  std::string output;
  bool quiet = false;
  bool check = false;
  bool finite_differences = false;
  std::string plugin_path;
  std::string plugin_args;
  app.add_option("model", model_path, "AMPL .nl file (or stub)");
  app.add_option("options", extra, "solver options key=value (slp -= lists them)");
  app.add_option("--algorithm,-a", algorithm, "map | dapa | trust-region (default)")
      ->check(CLI::IsMember({"map", "dapa", "trust-region", "tr"}));
  app.add_option("--max-iterations", max_iterations, "iteration limit")
      ->check(CLI::PositiveNumber);
  app.add_option("--time-limit", time_limit, "wall-clock limit in seconds")
      ->check(CLI::PositiveNumber);
  app.add_option("--tolerance", tolerance, "tolerance on the scaled KKT residuals")
      ->check(CLI::PositiveNumber);
  app.add_option("--output,-o", output, "write the result as JSON to this file");
  app.add_flag("--quiet,-q", quiet, "no iteration log or summary");
  app.add_flag("--check-derivatives", check,
               "compare the derivatives with central differences at the start point "
               "and exit (0 if they agree, 3 if not)");
  app.add_flag("--finite-differences", finite_differences,
               "replace the model's derivatives by finite differences");
  app.add_option("--plugin", plugin_path, "load the problem from this shared library");
  app.add_option("--plugin-args", plugin_args, "arguments passed to the plug-in");
  app.footer(
      "Exit status: 0 converged, 1 not converged, 2 bad input or error, 3 derivative "
      "check failed.\nAMPL mode: slp stub -AMPL [key=value ...] (options also from the "
      "slp_options environment variable).\n\nkey=value options:\n" +
      slp_app::OptionHelp());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitError;
  }

  RunSettings settings;
  try {
    if (!plugin_path.empty() && !model_path.empty()) {
      if (model_path.find('=') != std::string::npos) {
        extra.insert(extra.begin(), model_path);
        model_path.clear();
      } else {
        throw std::invalid_argument("give either a .nl model or --plugin, not both");
      }
    }
    if (plugin_path.empty() && model_path.empty()) {
      throw std::invalid_argument("no model: give a .nl file or --plugin (slp --help)");
    }
    slp_app::ApplyOptionTokens(settings, extra);
    if (!algorithm.empty()) settings.solver.algorithm = slp_app::ParseAlgorithm(algorithm);
    if (max_iterations) settings.solver.termination.max_iterations = *max_iterations;
    if (time_limit) settings.solver.termination.time_limit = *time_limit;
    if (tolerance) settings.solver.termination.kkt_tolerance = *tolerance;
    if (finite_differences) settings.finite_differences = true;
    if (check) settings.check_derivatives = true;
    settings.output_json = output;
    if (quiet) settings.outlev = 0;
  } catch (const std::exception& e) {
    std::cerr << "slp: " << e.what() << "\n";
    TryWriteErrorJson(output, e.what());
    return kExitError;
  }

  Model model;
  try {
    if (!plugin_path.empty()) {
      model.plugin = slp::LoadPlugin(plugin_path, slp::SplitPluginArgs(plugin_args));
    } else {
      model.nl = std::make_unique<slp::nl::NlProblem>(model_path);
    }
    model.Finish(settings.finite_differences);
  } catch (const std::exception& e) {
    std::cerr << "slp: " << e.what() << "\n";
    TryWriteErrorJson(output, e.what());
    return kExitError;
  }
  const slp::Problem& problem = model.problem();

  try {
    if (settings.check_derivatives) {
      const slp::DerivativeCheckReport report =
          slp::CheckDerivatives(problem, CheckPoint(problem));
      if (!quiet) std::cout << report.ToString(&problem);
      if (!output.empty()) {
        nlohmann::json j;
        j["problem"] = problem.name();
        j["derivative_check"] = ReportJson(report);
        WriteJson(output, j);
      }
      if (model.guard->threw()) {
        std::cerr << "slp: " << model.guard->error() << "\n";
        return kExitError;
      }
      if (report.status != EvalStatus::kOk) {
        std::cerr << "slp: derivative check: " << report.message << "\n";
        return kExitError;
      }
      return report.ok() ? kExitConverged : kExitDerivativeErrors;
    }

    if (!quiet) {
      std::cout << "slp " << SLP_VERSION_STRING << ": " << slp::ToString(settings.solver.algorithm)
                << " on " << problem.name() << " (" << problem.num_variables()
                << " variables, " << problem.num_constraints() << " constraints)\n";
      if (model.nl && model.nl->integer_variables() > 0) {
        std::cout << "note: " << model.nl->integer_variables()
                  << " integer variables treated as continuous\n";
      }
    }
    SolveOutcome out = RunSolve(model, settings, settings.outlev > 0);
    const slp::SolveResult& r = out.result;
    if (out.threw) {
      std::cerr << "slp: model evaluation error: " << out.error << "\n";
      TryWriteErrorJson(output, "model evaluation error: " + out.error);
      return kExitError;
    }
    if (!quiet) {
      std::cout << "\n" << r.FullReport() << "\n";
      std::cout << "Objective (" << (model.maximize() ? "maximize" : "minimize")
                << "): " << Fmt(model.ModelObjective(r.objective), 15) << "\n";
    }
    if (!output.empty()) WriteJson(output, ResultJson(model, r));
    return r.success() ? kExitConverged : kExitNotConverged;
  } catch (const std::exception& e) {
    std::cerr << "slp: " << e.what() << "\n";
    TryWriteErrorJson(output, e.what());
    return kExitError;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (std::find(args.begin(), args.end(), "-AMPL") != args.end()) return RunAmpl(args);
    if (args.size() == 1 && args[0] == "-=") {
      std::cout << "slp options (key=value, in slp_options or on the command line):\n"
                << slp_app::OptionHelp();
      return 0;
    }
    if (args.size() == 1 && args[0] == "-v") {
      std::cout << "slp " << SLP_VERSION_STRING << "\n";
      return 0;
    }
    return RunCli(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "slp: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "slp: unknown error\n";
  }
  return kExitError;
}
