// summary.h — reading results (JSON Lines, possibly from several shards),
// summary tables and Dolan–Moré performance profiles.
#pragma once

#include <iosfwd>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace study {

/// One run's result as read back from a results file.
struct Record {
  std::string key, problem, algorithm, label, start, status;
  bool feasible = false;
  std::optional<double> objective;  ///< Final objective (no point: empty).
  int iterations = 0;
  int lp_solves = 0;
  double seconds = 0.0;
  std::optional<double> max_violation;
  std::optional<double> reference;  ///< Best known objective from the study.
  std::vector<double> objective_history;  ///< Per iteration (NaN = null).
  std::vector<double> violation_history;
  nlohmann::json raw;  ///< The whole line.
  [[nodiscard]] bool converged() const { return status == "converged"; }
};

/// Parses one line (throws StudyError naming `where` on a bad record).
[[nodiscard]] Record ParseRecord(const nlohmann::json& line, const std::string& where);

/// Reads and merges results files. A key present several times (overlapping
/// shards, an error retried) keeps its last record. An incomplete last line
/// is skipped with a note to `notes`; any other bad line throws StudyError.
/// Records come back in study order (their run index; those without one
/// last, in file order), not in the order the runs finished.
[[nodiscard]] std::vector<Record> LoadRecords(const std::vector<std::string>& files,
                                              std::vector<std::string>* notes = nullptr);

/// Best known objective per problem: the command line reference if given,
/// else the study's "reference", else the least final objective of a
/// feasible run of that problem (any algorithm or setting).
[[nodiscard]] std::map<std::string, double> BestKnown(
    const std::vector<Record>& records, const std::map<std::string, double>& overrides = {});

/// Gap of f to the best known value b, relative: (f - b) / max(1, |b|).
[[nodiscard]] double RelativeGap(double f, double b);

struct SummaryRow {
  std::string problem;    ///< "(all)" when aggregated over problems.
  std::string algorithm;
  std::string label;      ///< The setting.
  int runs = 0;
  int converged = 0;
  int feasible = 0;       ///< Runs that ended on a feasible point.
  std::string statuses;   ///< "stalled 2, iteration_limit 1" (most frequent first).
  double success_rate = 0.0;  ///< converged / runs.
  double median_iterations = 0.0, worst_iterations = 0.0;
  double median_lp_solves = 0.0, worst_lp_solves = 0.0;
  /// Over runs with a feasible final point (NaN if none).
  double median_objective = std::numeric_limits<double>::quiet_NaN();
  double best_known = std::numeric_limits<double>::quiet_NaN();  ///< NaN aggregated.
  double median_gap = std::numeric_limits<double>::quiet_NaN();  ///< Relative gap.
  double worst_gap = std::numeric_limits<double>::quiet_NaN();
  double median_seconds = 0.0, worst_seconds = 0.0;
};

/// One row per problem x algorithm x setting (over the start points), or,
/// with `across_problems`, per algorithm x setting over every problem and
/// start. Iterations, LP solves and times are over all runs of the group;
/// objective and gap over its runs that ended feasible. Rows are ordered by
/// problem (first appearance in `records`), algorithm, setting.
[[nodiscard]] std::vector<SummaryRow> Summarize(const std::vector<Record>& records,
                                                const std::map<std::string, double>& best,
                                                bool across_problems = false);

void WriteSummaryCsv(std::ostream& out, const std::vector<SummaryRow>& rows);
void WriteSummaryMarkdown(std::ostream& out, const std::vector<SummaryRow>& rows);

/// Median (mean of the middle two for even sizes); NaN for none.
[[nodiscard]] double Median(std::vector<double> v);

// ---- performance profiles --------------------------------------------------

/// Dolan & Moré (2002). cost[p][s] is solver s's cost on problem p (> 0;
/// +infinity = failure). r_ps = cost[p][s] / min_s cost[p][s] (infinite if
/// every solver failed on p); rho_s(tau) = |{p : r_ps <= tau}| / n_p.
struct Profile {
  std::vector<std::string> solvers;
  /// Every distinct finite ratio, ascending, starting with 1.
  std::vector<double> taus;
  /// rho[s][k] = rho_s(taus[k]).
  std::vector<std::vector<double>> rho;
  std::vector<std::vector<double>> ratios;  ///< r[p][s].
  /// rho_s(1): share of problems where s is (one of) the best.
  [[nodiscard]] double wins(std::size_t s) const { return rho[s].empty() ? 0.0 : rho[s].front(); }
  /// rho_s(infinity): share of problems s solved.
  [[nodiscard]] double solved(std::size_t s) const { return rho[s].empty() ? 0.0 : rho[s].back(); }
};
[[nodiscard]] Profile ComputeProfile(const std::vector<std::vector<double>>& cost,
                                     const std::vector<std::string>& solvers);

/// When a run counts as solved for a profile.
struct SuccessCriterion {
  /// "converged": status converged. "gap": feasible and relative gap to the
  /// best known <= gap_tolerance.
  std::string kind = "converged";
  double gap_tolerance = 1e-6;
};
/// Parses "converged" or "gap:TOL"; throws StudyError.
[[nodiscard]] SuccessCriterion ParseSuccess(const std::string& text);
[[nodiscard]] bool Succeeded(const Record& r, const SuccessCriterion& c,
                             const std::map<std::string, double>& best);

/// The cost table of a set of records: problems = (problem, start) pairs,
/// solvers = algorithm or algorithm/setting (when an algorithm has several
/// settings). metric "iterations" (floored at 1) or "seconds" (floored at
/// 1e-6); failures are infinite.
struct CostTable {
  std::vector<std::string> problems;
  std::vector<std::string> solvers;
  std::vector<std::vector<double>> cost;
};
[[nodiscard]] CostTable BuildCostTable(const std::vector<Record>& records, const std::string& metric,
                                       const SuccessCriterion& success,
                                       const std::map<std::string, double>& best);

}  // namespace study
