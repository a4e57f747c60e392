// slp-study: convergence studies of the SLP algorithms (sweeps, tables,
// performance profiles, plots). See docs/studies.md.
#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "heap.h"
#include "paper.h"

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int sig) {
  g_stop.store(true);
  std::signal(sig, SIG_DFL);  // A second signal ends the program at once.
}

void AddSource(CLI::App* app, study::StudySource& s) {
  app->add_option("study", s.file, "Study file (JSON, see docs/studies.md)");
  app->add_option("--name", s.name, "Study name (with flags)");
  app->add_option("--problem", s.problems,
                  "Problem: paper | path:FILE | nl:FILE | 'plugin:LIB [ARGS]' | generate:LO-HI:COUNT:SEED");
  app->add_option("--algorithm", s.algorithms, "map | dapa | trust-region");
  app->add_option("--set", s.settings, "Grid parameter NAME=V1,V2,... (pairs as T:tau)");
  app->add_option("--start", s.starts, "given | random:SEED[:COUNT[:SPREAD]] | scaled:F");
}
}  // namespace

int main(int argc, char** argv) {
  pathplan::TuneHeapForRepeatedSolves();
  CLI::App app{"slp-study: convergence studies of MAP, DAPA and trust-region SLP"};
  app.require_subcommand(1);

  study::RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "Run a study (resumable; results appended as JSON Lines)");
  AddSource(run_cmd, run.source);
  run_cmd->add_option("-o,--output", run.output, "Results file (default: the study's \"output\" or NAME.jsonl)");
  run_cmd->add_option("-j,--jobs", run.jobs, "Worker threads (default: all cores)");
  run_cmd->add_option("--shard", run.shard, "Run only combinations with index mod n == i (i/n)");
  run_cmd->add_option("--limit", run.limit, "Start at most this many new runs");
  run_cmd->add_flag("--retry-errors", run.retry_errors, "Rerun runs recorded with status error");
  run_cmd->add_option("--progress", run.progress, "-1 auto, 0 none, 1 lines, 2 bar")->default_val(-1);

  study::ListArgs list;
  auto* list_cmd = app.add_subcommand("list", "List the combinations (index and key) of a study");
  AddSource(list_cmd, list.source);
  list_cmd->add_option("--shard", list.shard, "Only this shard (i/n)");

  study::SummarizeArgs sum;
  auto* sum_cmd = app.add_subcommand("summarize", "Summary table of one or more results files (shards merge)");
  sum_cmd->add_option("files", sum.files, "Results files (JSON Lines)")->required();
  sum_cmd->add_option("--csv", sum.csv, "Write CSV here ('-': stdout)");
  sum_cmd->add_option("--markdown", sum.markdown, "Write Markdown here ('-': stdout)");
  sum_cmd->add_flag("--across-problems", sum.across_problems, "One row per algorithm x setting over all problems");
  sum_cmd->add_option("--reference", sum.references, "Best known objective PROBLEM=VALUE");

  study::PlotArgs plot;
  auto* plot_cmd = app.add_subcommand("plot", "Figures: convergence | profile | sweep");
  plot_cmd->add_option("kind", plot.kind, "convergence | profile | sweep")->required();
  plot_cmd->add_option("files", plot.files, "Results files (JSON Lines)")->required();
  plot_cmd->add_option("-o,--output", plot.output, "Figure (.svg or .png)")->required();
  plot_cmd->add_option("--title", plot.title, "Figure title");
  plot_cmd->add_option("--key", plot.keys, "Only these run keys");
  plot_cmd->add_option("--match", plot.match, "Only runs whose key contains every one of these");
  plot_cmd->add_option("--problem", plot.problem, "Only this problem");
  plot_cmd->add_option("--metric", plot.metric, "profile: iterations | seconds");
  plot_cmd->add_option("--success", plot.success, "profile: converged | gap:TOL");
  plot_cmd->add_option("--param", plot.param, "sweep: the setting on the x axis (name or name[i])");
  plot_cmd->add_option("--max-iteration", plot.max_iteration, "convergence: end of the x axis");
  plot_cmd->add_option("--reference", plot.references, "Best known objective PROBLEM=VALUE");

  study::PaperStudyArgs paper;
  auto* paper_cmd = app.add_subcommand("paper", "The paper's Table 4 and Tables 1-3 beside ours, with a figure");
  paper_cmd->add_option("--file", paper.file, "Path file (default: the paper's example)");
  paper_cmd->add_option("-o,--output-dir", paper.output_dir, "Directory for tables and figure");
  paper_cmd->add_option("--repeat", paper.repeat, "Solves per scheme (median time)");
  paper_cmd->add_option("--figure", paper.figure, "Figure file name (.svg or .png)");

  CLI11_PARSE(app, argc, argv);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  try {
    if (*run_cmd) {
      run.stop = &g_stop;
      return study::RunRun(run, std::cout, std::cerr);
    }
    if (*list_cmd) return study::RunList(list, std::cout, std::cerr);
    if (*sum_cmd) return study::RunSummarize(sum, std::cout, std::cerr);
    if (*plot_cmd) return study::RunPlot(plot, std::cout, std::cerr);
    if (*paper_cmd) return study::RunPaperStudy(paper, std::cout);
  } catch (const std::exception& e) {
    std::cerr << "slp-study: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
