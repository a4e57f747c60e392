// commands.h — the `pathplan` subcommands as functions (the CLI parses into
// these structs; tests call the functions directly). Each returns the exit
// code; bad input throws std::exception with a one-line message.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "plan.h"

namespace pathplan {

struct SolveArgs {
  std::string file;
  std::string algorithm = "trust-region";
  std::string reset;      ///< "", "none", "indifference".
  double lambda = 2.0 / 3.0;
  std::vector<double> step_bounds;  ///< Empty or {T, TAU}.
  std::string stop;       ///< "", "paper", "tolerance".
  std::string row_form;   ///< "", "paper", "scaled".
  bool restoration = false;
  bool first_lp_barrier = false;  ///< --first-lp barrier
  bool first_lp_slack_basis = false;  ///< --first-lp-slack-basis
  bool no_first_lp_windows = false;   ///< --no-first-lp-windows
  bool no_relinearized_lp_windows = false;  ///< --no-relinearized-lp-windows
  bool no_backtracking = false;       ///< --no-backtracking
  bool no_lp_active_polish = false;   ///< --no-lp-active-polish
  bool no_stall_polish = false;       ///< --no-stall-polish
  bool no_lp_polish_multipliers = false;  ///< --no-lp-polish-multipliers
  bool no_partial_polish = false;         ///< --no-partial-polish
  bool no_branch_jumps = false;           ///< --no-branch-jumps
  int max_iterations = 500;
  double time_limit = kDefaultTimeLimit;
  std::vector<double> start;  ///< Empty or {T, TAU}: overrides the file's start.
  std::string output;
  bool quiet = false;
};

struct PaperArgs {
  std::string file = "problems/path/examples/luh-lin-1981.json";
  int repeat = 21;
};

struct SampleArgs {
  std::string file;
  std::string schedule;
  double dt = 0.01;
  std::string csv;
};

struct PlotArgs {
  std::string file;
  std::string schedule;
  std::string output;
  double dt = 0.01;
};

struct GenerateArgs {
  int segments = 0;
  std::uint64_t seed = 1;
  std::string output;
};

/// Validates and converts CLI arguments; throws std::invalid_argument.
[[nodiscard]] PlanSettings SettingsFrom(const SolveArgs& args);

int RunSolve(const SolveArgs& args, std::ostream& out);
int RunPaper(const PaperArgs& args, std::ostream& out);
int RunSample(const SampleArgs& args, std::ostream& out);
int RunPlot(const PlotArgs& args, std::ostream& out);
int RunGenerate(const GenerateArgs& args, std::ostream& out);

/// Reads "segment_times" and "blend_half_times" of a result JSON file.
[[nodiscard]] slp::path::Schedule ReadSchedule(const std::string& filename);

}  // namespace pathplan
