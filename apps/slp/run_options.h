// run_options.h — the `slp` executable's key=value options (AMPL style),
// shared by the -AMPL mode (slp_options environment variable and command
// line) and the ordinary command line (trailing key=value arguments).
#pragma once

#include <string>
#include <vector>

#include "slp/solver.h"

namespace slp_app {

/// Everything a run can be told.
struct RunSettings {
  slp::SolverOptions solver;
  int outlev = 1;                  ///< 0: no iteration log; 1: log.
  bool finite_differences = false; ///< Replace the model's derivatives.
  bool check_derivatives = false;  ///< Check derivatives (before solving in
                                   ///< -AMPL mode; instead of it otherwise).
  std::string output_json;         ///< Write a JSON result here.
};

/// Applies one option. Throws std::invalid_argument with a message naming
/// the option for an unknown key or a bad value.
void ApplyOption(RunSettings& settings, const std::string& key,
                 const std::string& value);

/// Applies "key=value" tokens (and "key value" pairs) from a list.
void ApplyOptionTokens(RunSettings& settings,
                       const std::vector<std::string>& tokens);

/// Splits an options string (the slp_options environment variable) on
/// white space.
[[nodiscard]] std::vector<std::string> SplitOptionString(const std::string& text);

/// Parses a whole string as an algorithm name (map, dapa, trust-region / tr).
/// Throws std::invalid_argument.
[[nodiscard]] slp::Algorithm ParseAlgorithm(const std::string& text);

/// A table of the options with a one-line description each.
[[nodiscard]] std::string OptionHelp();

}  // namespace slp_app
