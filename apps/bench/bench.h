// bench.h — the `pathplan-bench` driver as a library: long random paths
// (slp::path::GenerateRandomPath) solved by our algorithms and, when the
// build found Ipopt, by Ipopt on the same NLP, one table row per
// (segments, seed, solver).
//
// Every measured solve may run in a forked child (Isolation::kFork), so that
// its peak resident memory (VmHWM) is the solve's own and a crash or a
// runaway solve cannot take the driver down. Timing covers building the
// problem and solving it (not generating the path).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "slp/path/path_spec.h"

namespace pathbench {

enum class SolverKind {
  kTrustRegion,  ///< Our default: what `pathplan solve` runs.
  kMap,          ///< Modified MAP with reset (the paper's settings).
  kDapa,         ///< DAPA with reset (the paper's settings).
  kIpopt,        ///< Ipopt 3.x with exact Hessian on the scaled rows.
};
[[nodiscard]] const char* ToString(SolverKind kind);
/// "trust-region" | "tr" | "map" | "dapa" | "ipopt"; throws invalid_argument.
[[nodiscard]] SolverKind ParseSolver(const std::string& name);

/// True when this build has the Ipopt part.
[[nodiscard]] bool IpoptAvailable();

/// What one solve produced.
struct Measurement {
  bool ok = false;              ///< The solve ran (child did not crash).
  std::string status;           ///< Solver status text.
  double et = 0.0;              ///< Total traversal time of the schedule.
  double relative_violation = 0.0;  ///< PathProblem::MaxRelativeViolation.
  int iterations = 0;
  int lp_solves = -1;           ///< -1: not an LP method.
  double seconds = 0.0;         ///< Wall: build problem + solve.
  double lp_seconds = -1.0;     ///< -1: unknown.
  double evaluation_seconds = -1.0;
  double kkt_seconds = -1.0;    ///< SolveResult::kkt_seconds; -1: not ours.
  long peak_kb = -1;            ///< VmHWM of the solving process, -1 unknown.
};

struct SolveSettings {
  double time_limit = 600.0;    ///< Seconds per solve (our algorithms).
  int max_iterations = 3000;    ///< Our algorithms.
  double ipopt_tol = 1e-10;     ///< Ipopt tol.
  double ipopt_constr_viol_tol = 1e-9;  ///< Ipopt constr_viol_tol.
  int ipopt_max_iter = 3000;
};

/// Solves `spec` in this process (no memory figure; peak_kb = -1).
[[nodiscard]] Measurement SolveInProcess(const slp::path::PathSpec& spec, SolverKind kind,
                                         const SolveSettings& settings);

/// A problem instance: a random path or a path file.
struct Instance {
  int segments = 0;             ///< Random path size (when file is empty).
  std::uint64_t seed = 1;
  std::string file;             ///< Path file instead of a random path.
  [[nodiscard]] std::string Label() const;
  [[nodiscard]] slp::path::PathSpec Make() const;
};

enum class Isolation { kInProcess, kFork };

/// One solve of an instance; with kFork in a child process that builds the
/// instance itself and reports its VmHWM.
[[nodiscard]] Measurement Measure(const Instance& instance, SolverKind kind,
                                  const SolveSettings& settings, Isolation isolation);

struct BenchConfig {
  std::vector<Instance> instances;
  std::vector<SolverKind> solvers;  ///< Ipopt is skipped when unavailable.
  int repeat = 3;                   ///< Median over this many solves.
  int ipopt_repeat = -1;            ///< Repeats for Ipopt; -1 = repeat.
  int ipopt_max_segments = 1 << 30; ///< Skip Ipopt above this size.
  SolveSettings settings;
  Isolation isolation = Isolation::kFork;
};

struct BenchRow {
  Instance instance;
  SolverKind solver = SolverKind::kTrustRegion;
  Measurement median;               ///< seconds = median; peak = max.
  std::vector<double> seconds;      ///< Every repeat.
  double gap_to_best = 0.0;         ///< (ET - best ET) / best ET in the group.
  double ratio_to_ipopt = 0.0;      ///< Ipopt seconds / ours; 0 if none.
};

/// Runs every instance x solver; prints one progress line per solve to
/// `progress` if given.
[[nodiscard]] std::vector<BenchRow> RunBenchmark(const BenchConfig& config,
                                                 std::ostream* progress = nullptr);

/// The table (plain text or GitHub markdown).
void PrintTable(const std::vector<BenchRow>& rows, std::ostream& out, bool markdown);

/// "model name, N cores" from /proc/cpuinfo.
[[nodiscard]] std::string MachineDescription();

}  // namespace pathbench
