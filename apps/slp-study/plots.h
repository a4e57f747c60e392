// plots.h — figures of study results, drawn by gnuplot.
//
// Every plot writes a gnuplot script NAME.gp and its data NAME.dat beside the
// requested output NAME.svg (or .png) and runs the gnuplot found on PATH
// (posix_spawn with an argument vector, no shell). Without gnuplot the
// script and data stay for the user to run elsewhere and the result says so.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "summary.h"

namespace study {

struct PlotOutcome {
  bool drawn = false;            ///< gnuplot ran and wrote a non-empty figure.
  std::filesystem::path script, data, output;
  std::string message;           ///< One line for the user.
};

/// Writes `script_text` (which must read `data` and write `output`) and runs
/// gnuplot on it. The caller has written the data file.
[[nodiscard]] PlotOutcome RunGnuplotScript(const std::filesystem::path& output,
                                           const std::string& script_text);

/// A file name quoted for a gnuplot script ('...'); throws StudyError if it
/// contains a quote or a control character.
[[nodiscard]] std::string GnuplotQuote(const std::string& text);

/// The gnuplot "set terminal" line for an .svg or .png output.
[[nodiscard]] std::string GnuplotTerminal(const std::filesystem::path& output, int width, int height);

/// Relative objective gap to the best known value (log scale) and maximum
/// violation (log scale) against iteration (up to max_iteration if >= 0),
/// one line per record. Values
/// below 1e-16 are drawn at 1e-16; negative gaps (an infeasible iterate
/// below the best known value) are left out.
[[nodiscard]] PlotOutcome PlotConvergence(const std::vector<const Record*>& runs,
                                          const std::map<std::string, double>& best,
                                          const std::filesystem::path& output, const std::string& title,
                                          int max_iteration = -1);

/// rho_s(tau) against tau (log2 axis), one step line per solver.
[[nodiscard]] PlotOutcome PlotProfile(const Profile& profile, const std::filesystem::path& output,
                                      const std::string& title, const std::string& metric);

/// Final objective and iterations (medians over start points) against the
/// value of setting `param` ("name[i]": entry i of a pair parameter), one
/// line per algorithm and remaining setting; a log2 x axis when the values
/// are positive and span a factor of 8 or more. Records without the
/// parameter are left out.
[[nodiscard]] PlotOutcome PlotSweep(const std::vector<const Record*>& runs, const std::string& param,
                                    const std::filesystem::path& output, const std::string& title);

}  // namespace study
