// commands.h — the slp-study subcommands as functions (main.cpp parses the
// command line into these structs; tests call them directly). Each returns
// the exit code; bad input throws std::exception with a one-line message.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>
#include <vector>

namespace study {

/// Where the study comes from: a file, or flags.
struct StudySource {
  std::string file;                     ///< Study JSON; empty: flags.
  std::string name;                     ///< --name (flags only).
  std::vector<std::string> problems;    ///< --problem.
  std::vector<std::string> algorithms;  ///< --algorithm.
  std::vector<std::string> settings;    ///< --set NAME=V1,V2.
  std::vector<std::string> starts;      ///< --start.
};

struct RunArgs {
  StudySource source;
  std::string output;   ///< Results file; default: the study's, or NAME.jsonl.
  int jobs = 0;
  std::string shard = "0/1";
  long long limit = -1;
  bool retry_errors = false;
  int progress = -1;    ///< -1 auto, 0 none, 1 lines, 2 bar.
  const std::atomic<bool>* stop = nullptr;
};

struct ListArgs {
  StudySource source;
  std::string shard = "0/1";
};

struct SummarizeArgs {
  std::vector<std::string> files;
  std::string csv, markdown;          ///< Output files ("-" = stdout).
  bool across_problems = false;
  std::vector<std::string> references;  ///< PROBLEM=VALUE.
};

struct PlotArgs {
  std::string kind;                   ///< convergence | profile | sweep.
  std::vector<std::string> files;
  std::string output;
  std::string title;
  std::vector<std::string> keys;      ///< Exact run keys (convergence).
  std::vector<std::string> match;     ///< Substrings every key must contain.
  std::string problem;                ///< Only this problem.
  std::string metric = "iterations";  ///< profile.
  std::string success = "converged";  ///< profile.
  std::string param;                  ///< sweep.
  int max_iteration = -1;             ///< convergence: x axis end (-1: all).
  std::vector<std::string> references;
};

int RunRun(const RunArgs& args, std::ostream& out, std::ostream& err);
int RunList(const ListArgs& args, std::ostream& out, std::ostream& err);
int RunSummarize(const SummarizeArgs& args, std::ostream& out, std::ostream& err);
int RunPlot(const PlotArgs& args, std::ostream& out, std::ostream& err);

}  // namespace study
