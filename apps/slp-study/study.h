// study.h — what a convergence study is: problems x algorithms x parameter
// grids x start points, read from a JSON study file (or built from command
// line flags), expanded into an ordered list of runs with stable keys.
//
// The schema is documented in docs/studies.md. Everything here is pure
// (no solving); runner.h executes the runs, summary.h reads the results.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "slp/problem.h"
#include "slp/solver.h"

namespace study {

/// Bad study input. what() is one line that names the offending field,
/// e.g. "study.json: grid.lambda[2]: must be in (0, 1), got 1.5".
class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ProblemKind {
  kPaper,      ///< The paper's example path (Luh & Lin 1981).
  kPathFile,   ///< A path file (JSON, slp/path/path_io.h).
  kGenerated,  ///< slp::path::GenerateRandomPath(segments, seed).
  kNl,         ///< An AMPL .nl model (slp::nl::NlProblem; not thread-safe).
  kPlugin,     ///< A shared-library plug-in (slp/plugin.h).
};
[[nodiscard]] const char* ToString(ProblemKind kind);

struct ProblemSpec {
  std::string id;                 ///< Unique within the study.
  ProblemKind kind = ProblemKind::kPaper;
  std::string file;               ///< Path/nl file or plug-in library.
  std::vector<std::string> args;  ///< Plug-in arguments.
  int segments = 0;               ///< kGenerated.
  std::uint64_t seed = 0;         ///< kGenerated.
  std::optional<double> reference;  ///< Best known objective, if given.
  /// Runs of this problem are executed one at a time, by one worker
  /// (.nl models always; plug-ins unless "thread_safe": true).
  bool serial = false;
  [[nodiscard]] bool is_path() const {
    return kind == ProblemKind::kPaper || kind == ProblemKind::kPathFile ||
           kind == ProblemKind::kGenerated;
  }
};

struct StartSpec {
  enum class Kind { kGiven, kRandom, kScaled };
  Kind kind = Kind::kGiven;
  std::uint64_t seed = 0;  ///< kRandom.
  double spread = 0.0;     ///< kRandom.
  double scale = 1.0;      ///< kScaled.
  std::string id;          ///< "given", "random(seed=3,spread=0.2)", "scaled(2)".
};

/// One parameter of the grid and the values it takes.
struct GridAxis {
  std::string name;
  std::vector<nlohmann::json> values;
};

struct AlgorithmSpec {
  slp::Algorithm algorithm = slp::Algorithm::kTrustRegion;
  /// Optional "tag" telling apart several entries of one algorithm (e.g. two
  /// sweep families); it is part of the run key and the label.
  std::string tag;
  /// Axes in canonical parameter order (the study-wide grid merged with
  /// the algorithm's own; parameters that do not apply are left out).
  std::vector<GridAxis> grid;
};

struct Study {
  std::string name = "study";
  std::vector<ProblemSpec> problems;
  std::vector<AlgorithmSpec> algorithms;
  std::vector<StartSpec> starts;
  std::string output;  ///< Default JSON Lines file ("" = "<name>.jsonl").
};

/// One explicitly set parameter of a run.
struct Setting {
  std::string name;
  nlohmann::json value;
};

struct Run {
  std::size_t index = 0;  ///< Position in the expansion (sharding uses it).
  std::string key;        ///< Stable identity: problem|algorithm[#tag]|settings|start.
  std::size_t problem = 0;  ///< Index into Study::problems.
  slp::Algorithm algorithm = slp::Algorithm::kTrustRegion;
  std::vector<Setting> settings;  ///< Every set parameter, canonical order.
  std::string tag;    ///< The algorithm entry's tag ("" if none).
  /// "TAG:" (if tagged) + the parameters that vary in the grid
  /// ("default" if neither).
  std::string label;
  StartSpec start;
};

/// Parses a study document. Relative file names are resolved against
/// `base_dir`; `source` (a file name) prefixes every error message.
[[nodiscard]] Study ParseStudy(const nlohmann::json& document,
                               const std::filesystem::path& base_dir,
                               const std::string& source = "");
/// Reads and parses a study file (JSON; syntax errors are StudyErrors).
[[nodiscard]] Study ReadStudyFile(const std::string& filename);

/// Every combination, in order: problems, then algorithms, then the grid's
/// cartesian product (last axis fastest), then start points. Parameters that
/// only make sense for path problems (row_form, step_bounds) are dropped for
/// other problems, and duplicate combinations are removed; `notes` (if given)
/// receives one line per such drop.
[[nodiscard]] std::vector<Run> ExpandRuns(const Study& study,
                                          std::vector<std::string>* notes = nullptr);

/// "--shard i/n".
struct Shard {
  int index = 0;
  int count = 1;
};
/// Parses "i/n" with 0 <= i < n; throws StudyError.
[[nodiscard]] Shard ParseShard(const std::string& text);
/// The runs whose index mod count == index.
[[nodiscard]] std::vector<Run> SelectShard(const std::vector<Run>& runs, Shard shard);

/// Shortest round-trip text of a value ("0.1", "true", "scaled", "[8,1]").
[[nodiscard]] std::string ValueText(const nlohmann::json& value);

/// The names of all known grid parameters, in canonical order.
[[nodiscard]] const std::vector<std::string>& ParameterNames();

/// Parses "map" | "dapa" | "trust-region" (or "tr"); throws StudyError.
[[nodiscard]] slp::Algorithm ParseAlgorithmName(const std::string& name);

// ---- building the problem and options of one run -------------------------

/// A problem instance and the options for one run, owned by the caller.
struct Instance {
  std::shared_ptr<void> owner;    ///< Keeps the problem (and plug-in) alive.
  const slp::Problem* problem = nullptr;  ///< With the run's start point.
  slp::SolverOptions options;
  /// Path problems: the form-free relative violation of a point.
  std::function<double(std::span<const double>)> relative_violation;
  int n = 0, m = 0;
};
/// Builds the problem (reading/generating it) and the options. Throws on a
/// bad file (PathError, NlError, PluginError, StudyError...).
[[nodiscard]] Instance MakeInstance(const Study& study, const Run& run);

/// The start point of `start` from the problem's own start x0 and bounds:
/// given: x0; scaled(s): s*x0; random(seed, spread): x0_j + spread *
/// max(1, |x0_j|) * u_j with u_j uniform in [-1, 1] from std::mt19937_64;
/// the result is projected on the bounds.
[[nodiscard]] std::vector<double> StartPoint(const slp::Problem& problem,
                                             const StartSpec& start);

/// The command line flags of `slp-study run` as a study document: problem
/// specs ("paper", "path:FILE", "nl:FILE", "plugin:LIB [ARGS]",
/// "generate:LO-HI:COUNT:SEED"), algorithm names, "name=v1,v2" settings and
/// start specs ("given", "random:SEED[:COUNT[:SPREAD]]", "scaled:F").
[[nodiscard]] nlohmann::json StudyFromFlags(const std::string& name,
                                            const std::vector<std::string>& problems,
                                            const std::vector<std::string>& algorithms,
                                            const std::vector<std::string>& settings,
                                            const std::vector<std::string>& starts);

/// The paper's example path file (source tree).
[[nodiscard]] std::string PaperExampleFile();

}  // namespace study
