// pathplan — minimum-time Cartesian path planning (Luh & Lin 1981) on the
// SLP engine.
//
//   pathplan solve FILE [--algorithm map|dapa|trust-region] [--reset ...] ...
//   pathplan paper                      the paper's three schemes, Tables 1-4
//   pathplan sample FILE --schedule RESULT.json --dt X [--csv F]
//   pathplan plot FILE --schedule RESULT.json --output F.svg|.png
//   pathplan generate --segments N --seed S [--output F]
//
// Every failure prints one line "pathplan: ..." on stderr and exits 1.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <new>
#include <sstream>

#include "commands.h"
#include "heap.h"

namespace {

// Out of memory must end with a message, not an abort. nlohmann::json's
// destructor allocates (it flattens nested values on a heap stack), so a
// bad_alloc thrown while parsing a huge file used to be followed by a
// second one during unwinding, inside a noexcept destructor: terminate.
// The first failed allocation therefore frees this reserve before the
// bad_alloc is thrown, so that unwinding has memory to work with.
char* g_memory_reserve = nullptr;
void ReleaseReserveAndThrow() {
  if (g_memory_reserve != nullptr) {
    delete[] g_memory_reserve;
    g_memory_reserve = nullptr;
  }
  std::set_new_handler(nullptr);
  throw std::bad_alloc();
}

}  // namespace

int main(int argc, char** argv) {
  pathplan::TuneHeapForRepeatedSolves();
  g_memory_reserve = new char[64u << 20];
  std::set_new_handler(ReleaseReserveAndThrow);
  CLI::App app{"pathplan: minimum-time Cartesian path planning on the SLP engine"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pathplan 0.1.0");

  pathplan::SolveArgs solve;
  CLI::App* s = app.add_subcommand("solve", "Plan a path file and print the iteration log");
  s->add_option("file", solve.file, "Path file (JSON)")->required();
  s->add_option("--algorithm", solve.algorithm, "map | dapa | trust-region")
      ->check(CLI::IsMember({"map", "dapa", "trust-region"}))
      ->default_str("trust-region");
  s->add_option("--reset", solve.reset, "none | indifference (default: indifference for map/dapa, none for trust-region)")
      ->check(CLI::IsMember({"none", "indifference"}));
  s->add_option("--lambda", solve.lambda, "DAPA contraction factor, 0 < lambda < 1")
      ->default_val(2.0 / 3.0);
  s->add_option("--step-bounds", solve.step_bounds, "MAP start step bounds T,TAU in seconds")
      ->expected(2)->delimiter(',')->default_str("8,1");
  s->add_option("--stop", solve.stop, "paper | tolerance (default: paper for map/dapa)")
      ->check(CLI::IsMember({"paper", "tolerance"}));
  s->add_option("--row-form", solve.row_form,
                "paper | scaled | ratio nonlinear rows (default: ratio; `pathplan paper` uses paper)")
      ->check(CLI::IsMember({"paper", "scaled", "ratio"}));
  s->add_flag("--restoration", solve.restoration, "MAP/DAPA: Gauss-Newton restoration of trial points");
  s->add_flag("--first-lp-barrier", solve.first_lp_barrier,
              "Trust region: solve the first LP by barrier + crossover (long paths)");
  s->add_flag("--first-lp-slack-basis", solve.first_lp_slack_basis,
              "Trust region: start the first LP from the slack basis, not the start point's active set");
  s->add_flag("--no-first-lp-windows", solve.no_first_lp_windows,
              "Trust region: on long paths, no window LPs for the first LP's starting basis");
  s->add_flag("--no-relinearized-lp-windows", solve.no_relinearized_lp_windows,
              "Trust region: on long paths, no window LPs for the LPs after the first steps");
  s->add_flag("--no-backtracking", solve.no_backtracking,
              "Trust region: after a rejected step shrink the radius and solve a new LP, without trying 1/2 and 1/4 of the step");
  s->add_flag("--no-lp-active-polish", solve.no_lp_active_polish,
              "Trust region: the early Newton polish finds its active set from the slacks alone, not also from the LP's active rows");
  s->add_flag("--no-stall-polish", solve.no_stall_polish,
              "Trust region: no early Newton polish every 8 iterations once the ET stops moving");
  s->add_flag("--no-lp-polish-multipliers", solve.no_lp_polish_multipliers,
              "Trust region: the early Newton polish starts from least-squares multipliers, not the LP's row duals");
  s->add_flag("--no-partial-polish", solve.no_partial_polish,
              "Trust region: a blocked early Newton polish is dropped, not finished on the corners that did not block it");
  s->add_flag("--no-branch-jumps", solve.no_branch_jumps,
              "Do not move short segments off their slow branch, neither in the start nor (trust region) after converging");
  s->add_option("--max-iterations", solve.max_iterations, "Iteration limit")->default_val(500);
  s->add_option("--time-limit", solve.time_limit, "Wall-time limit, s")->default_val(pathplan::kDefaultTimeLimit);
  s->add_option("--start", solve.start, "Start from T,TAU for every segment and blend (may be infeasible)")
      ->expected(2)->delimiter(',');
  s->add_option("--output", solve.output, "Write the result as JSON");
  s->add_flag("--quiet", solve.quiet, "No iteration table");

  pathplan::PaperArgs paper;
  CLI::App* p = app.add_subcommand("paper", "Reproduce the paper's Tables 1-4 on its example");
  p->add_option("--file", paper.file, "The example path file")
      ->default_str("problems/path/examples/luh-lin-1981.json");
  p->add_option("--repeat", paper.repeat, "Solves per scheme for the timing (median)")->default_val(21);

  pathplan::SampleArgs sample;
  CLI::App* sm = app.add_subcommand("sample", "Sample a schedule's trajectory and check it against the limits");
  sm->add_option("file", sample.file, "Path file (JSON)")->required();
  sm->add_option("--schedule", sample.schedule, "Result JSON of `pathplan solve --output`")->required();
  sm->add_option("--dt", sample.dt, "Sample step, s")->default_val(0.01);
  sm->add_option("--csv", sample.csv, "Write the samples as CSV");

  pathplan::PlotArgs plot;
  CLI::App* pl = app.add_subcommand("plot", "Plot speed, acceleration, angular speed and acceleration (gnuplot)");
  pl->add_option("file", plot.file, "Path file (JSON)")->required();
  pl->add_option("--schedule", plot.schedule, "Result JSON of `pathplan solve --output`")->required();
  pl->add_option("--output", plot.output, "Figure, .svg or .png")->required();
  pl->add_option("--dt", plot.dt, "Sample step, s")->default_val(0.01);

  pathplan::GenerateArgs generate;
  CLI::App* g = app.add_subcommand("generate", "Write a random path file");
  g->add_option("--segments", generate.segments, "Number of segments m >= 1")->required();
  g->add_option("--seed", generate.seed, "Random seed")->default_val(1);
  g->add_option("--output", generate.output, "Output file (default: stdout)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*s) return pathplan::RunSolve(solve, std::cout);
    if (*p) return pathplan::RunPaper(paper, std::cout);
    if (*sm) return pathplan::RunSample(sample, std::cout);
    if (*pl) return pathplan::RunPlot(plot, std::cout);
    if (*g) return pathplan::RunGenerate(generate, std::cout);
  } catch (const std::bad_alloc&) {
    std::cerr << "pathplan: out of memory (a path of 1e6 segments needs about 4 GB to read "
                 "and solve; see docs/reliability.md)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "pathplan: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
