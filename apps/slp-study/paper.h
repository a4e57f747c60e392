// paper.h — `slp-study paper`: the paper's Table 4 and its convergence
// (Tables 1-3) beside our numbers, as Markdown tables and a figure.
#pragma once

#include <iosfwd>
#include <string>

namespace study {

struct PaperStudyArgs {
  std::string file;            ///< Path file; empty: the paper's example.
  std::string output_dir = "paper-study";
  int repeat = 5;              ///< Solves per scheme; the time is their median.
  std::string figure = "paper_convergence.svg";  ///< Inside output_dir.
};

/// Solves the paper's three schemes (pathplan::PaperSchemes) and the trust
/// region from the paper's start, writes output_dir/table4.md,
/// output_dir/convergence.md and the figure (ET per iteration, ours as lines,
/// the paper's as points, the trust region's final ET dashed), and prints
/// the tables to `out`. Returns 0.
int RunPaperStudy(const PaperStudyArgs& args, std::ostream& out);

}  // namespace study
