// commands.cpp — the slp-study subcommands.
#include "commands.h"

#include <charconv>
#include <fstream>
#include <ostream>
#include <sstream>

#include "plots.h"
#include "runner.h"
#include "study.h"
#include "summary.h"

namespace study {

namespace {

Study Load(const StudySource& s, std::string* default_output) {
  Study st;
  const bool flags = !s.problems.empty() || !s.algorithms.empty() || !s.settings.empty() || !s.starts.empty();
  if (!s.file.empty()) {
    if (flags) throw StudyError("give a study file or --problem/--algorithm/--set/--start flags, not both");
    st = ReadStudyFile(s.file);
  } else {
    if (s.problems.empty()) throw StudyError("no study: give a study file or at least one --problem");
    if (s.algorithms.empty()) throw StudyError("no study: give at least one --algorithm");
    st = ParseStudy(StudyFromFlags(s.name, s.problems, s.algorithms, s.settings, s.starts), "", "flags");
  }
  if (default_output) *default_output = st.output.empty() ? st.name + ".jsonl" : st.output;
  return st;
}

std::map<std::string, double> References(const std::vector<std::string>& refs) {
  std::map<std::string, double> m;
  for (const std::string& r : refs) {
    const auto eq = r.rfind('=');
    double v = 0;
    const char* b = r.data() + (eq == std::string::npos ? 0 : eq + 1);
    auto res = std::from_chars(b, r.data() + r.size(), v);
    if (eq == std::string::npos || eq == 0 || res.ec != std::errc() || res.ptr != r.data() + r.size())
      throw StudyError("--reference " + r + ": expected PROBLEM=VALUE");
    m[r.substr(0, eq)] = v;
  }
  return m;
}

void Emit(const std::string& file, const std::string& text, std::ostream& out) {
  if (file == "-") {
    out << text;
    return;
  }
  std::ofstream f(file);
  f << text;
  if (!f) throw StudyError(file + ": cannot write");
}

}  // namespace

int RunList(const ListArgs& args, std::ostream& out, std::ostream& err) {
  Study st = Load(args.source, nullptr);
  std::vector<std::string> notes;
  const auto runs = SelectShard(ExpandRuns(st, &notes), ParseShard(args.shard));
  for (const auto& n : notes) err << n << "\n";
  for (const Run& r : runs) out << r.index << '\t' << r.key << '\n';
  return 0;
}

int RunRun(const RunArgs& args, std::ostream& out, std::ostream& err) {
  std::string default_output;
  Study st = Load(args.source, &default_output);
  std::vector<std::string> notes;
  (void)ExpandRuns(st, &notes);
  for (const auto& n : notes) err << n << "\n";
  RunnerOptions o;
  o.output = args.output.empty() ? default_output : args.output;
  o.jobs = args.jobs;
  o.shard = ParseShard(args.shard);
  o.limit = args.limit;
  o.retry_errors = args.retry_errors;
  o.progress = args.progress;
  o.log = &err;
  o.stop = args.stop;
  const RunnerReport r = RunStudy(st, o);
  out << "slp-study: " << r.ran << " runs finished (" << r.converged << " converged, " << r.errors << " errors), "
      << r.skipped << " skipped (already in " << o.output << "), " << r.remaining << " not run; " << r.seconds
      << " s\n";
  if (args.stop && args.stop->load()) {
    err << "slp-study: interrupted; run the same command again to resume\n";
    return 130;
  }
  return 0;
}

int RunSummarize(const SummarizeArgs& args, std::ostream& out, std::ostream& err) {
  if (args.files.empty()) throw StudyError("summarize: give at least one results file");
  std::vector<std::string> notes;
  const auto records = LoadRecords(args.files, &notes);
  for (const auto& n : notes) err << n << "\n";
  const auto best = BestKnown(records, References(args.references));
  const auto rows = Summarize(records, best, args.across_problems);
  std::ostringstream md, csv;
  WriteSummaryMarkdown(md, rows);
  WriteSummaryCsv(csv, rows);
  if (!args.csv.empty()) Emit(args.csv, csv.str(), out);
  if (!args.markdown.empty()) Emit(args.markdown, md.str(), out);
  if (args.csv.empty() && args.markdown.empty()) out << md.str();
  err << "slp-study: " << records.size() << " runs, " << rows.size() << " rows\n";
  return 0;
}

int RunPlot(const PlotArgs& args, std::ostream& out, std::ostream& err) {
  if (args.files.empty()) throw StudyError("plot: give at least one results file");
  if (args.output.empty()) throw StudyError("plot: --output FIGURE.svg is required");
  std::vector<std::string> notes;
  const auto records = LoadRecords(args.files, &notes);
  for (const auto& n : notes) err << n << "\n";
  const auto best = BestKnown(records, References(args.references));
  std::vector<const Record*> chosen;
  for (const Record& r : records) {
    if (!args.problem.empty() && r.problem != args.problem) continue;
    bool ok = true;
    for (const std::string& m : args.match) ok = ok && r.key.find(m) != std::string::npos;
    if (!args.keys.empty()) {
      bool listed = false;
      for (const std::string& k : args.keys) listed = listed || k == r.key;
      ok = ok && listed;
    }
    if (ok) chosen.push_back(&r);
  }
  if (chosen.empty()) throw StudyError("plot: no run matches the selection");
  PlotOutcome p;
  if (args.kind == "convergence") {
    if (chosen.size() > 40) throw StudyError("plot convergence: " + std::to_string(chosen.size()) +
                                             " runs selected; choose at most 40 with --key/--match/--problem");
    p = PlotConvergence(chosen, best, args.output, args.title.empty() ? "convergence" : args.title,
                        args.max_iteration);
  } else if (args.kind == "profile") {
    std::vector<Record> subset;
    for (const Record* r : chosen) subset.push_back(*r);
    const CostTable t = BuildCostTable(subset, args.metric, ParseSuccess(args.success), best);
    const Profile prof = ComputeProfile(t.cost, t.solvers);
    for (std::size_t s = 0; s < prof.solvers.size(); ++s)
      out << prof.solvers[s] << ": best on " << prof.wins(s) * 100 << " %, solved " << prof.solved(s) * 100
          << " % of " << t.problems.size() << " problems\n";
    p = PlotProfile(prof, args.output,
                    args.title.empty() ? "performance profile (" + args.metric + ", success: " + args.success + ")"
                                       : args.title,
                    args.metric);
  } else if (args.kind == "sweep") {
    if (args.param.empty()) throw StudyError("plot sweep: --param NAME is required");
    p = PlotSweep(chosen, args.param, args.output, args.title.empty() ? "sweep of " + args.param : args.title);
  } else {
    throw StudyError("plot: unknown kind \"" + args.kind + "\" (convergence, profile, sweep)");
  }
  out << p.message << "\n";
  return 0;
}

}  // namespace study
