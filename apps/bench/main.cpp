// pathplan-bench — long random paths: our SLP algorithms vs Ipopt on the
// same NLP, side by side.
//
//   pathplan-bench --segments 100,1000,10000,100000 --seeds 1,2 --repeat 3
//                  [--solvers trust-region,ipopt,map,dapa] [--paper FILE]
//                  [--markdown] [--time-limit S] [--ipopt-repeat N]
//
// Each solve runs in a forked child (peak memory = that child's VmHWM).
#include <CLI/CLI.hpp>
#include <iostream>

#include "bench.h"
#include "heap.h"

int main(int argc, char** argv) {
  pathplan::TuneHeapForRepeatedSolves();
  CLI::App app{"pathplan-bench: long random paths, SLP vs Ipopt"};
  std::vector<int> segments = {100, 1000, 10000, 100000};
  std::vector<std::uint64_t> seeds = {1};
  std::vector<std::string> solvers = {"trust-region", "ipopt"};
  std::vector<std::string> papers;
  pathbench::BenchConfig config;
  bool markdown = false, no_fork = false, quiet = false;
  CLI::Option* segments_option =
      app.add_option("--segments", segments,
                     "Path sizes M (default 100,1000,10000,100000, or none with --paper)")
          ->delimiter(',');
  app.add_option("--seeds", seeds, "Generator seeds")->delimiter(',');
  app.add_option("--solvers", solvers, "trust-region, map, dapa, ipopt")->delimiter(',');
  app.add_option("--paper", papers, "Also solve these path files (e.g. the paper's example)");
  app.add_option("--repeat", config.repeat, "Solves per row (median time)");
  app.add_option("--ipopt-repeat", config.ipopt_repeat, "Solves per Ipopt row (default --repeat)");
  app.add_option("--ipopt-max-segments", config.ipopt_max_segments, "Skip Ipopt above this M");
  app.add_option("--time-limit", config.settings.time_limit, "Seconds per solve (our solvers)");
  app.add_option("--max-iterations", config.settings.max_iterations, "Our solvers");
  app.add_option("--ipopt-tol", config.settings.ipopt_tol, "Ipopt tol");
  app.add_flag("--markdown", markdown, "Markdown table");
  app.add_flag("--no-fork", no_fork, "Solve in this process (no memory figures)");
  app.add_flag("--quiet", quiet, "No progress lines");
  CLI11_PARSE(app, argc, argv);
  try {
    for (const std::string& s : solvers) config.solvers.push_back(pathbench::ParseSolver(s));
    for (const std::string& f : papers) {
      pathbench::Instance i;
      i.file = f;
      config.instances.push_back(i);
    }
    // Files alone when only files were asked for: the default sizes run to
    // 1e5 segments (a quarter of an hour).
    if (!papers.empty() && segments_option->count() == 0) segments.clear();
    for (int m : segments)
      for (std::uint64_t seed : seeds) {
        pathbench::Instance i;
        i.segments = m;
        i.seed = seed;
        config.instances.push_back(i);
      }
    config.isolation = no_fork ? pathbench::Isolation::kInProcess : pathbench::Isolation::kFork;
    if (!pathbench::IpoptAvailable()) std::cerr << "pathplan-bench: built without Ipopt\n";
    const auto rows = pathbench::RunBenchmark(config, quiet ? nullptr : &std::cerr);
    std::cout << "Machine: " << pathbench::MachineDescription() << "\n\n";
    pathbench::PrintTable(rows, std::cout, markdown);
  } catch (const std::exception& e) {
    std::cerr << "pathplan-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
