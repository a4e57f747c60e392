// runner.h — executes a study's runs on a pool of std::threads and appends
// one JSON line per finished run to a results file; a rerun skips the keys
// already there, so a killed study resumes where it stopped.
#pragma once

#include <atomic>
#include <cstddef>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "study.h"

namespace study {

/// Solves one run and returns its JSON record (never throws: a problem that
/// cannot be built gives status "error" with the message).
[[nodiscard]] nlohmann::json RunOne(const Study& study, const Run& run);

/// Keys of the complete lines of a JSON Lines results file (missing file:
/// none). With `retry_errors`, lines with status "error" do not count. An
/// incomplete last line (the writer was killed mid-line) is ignored and, with
/// `repair`, cut off so that appending starts on a fresh line. Complete lines
/// that are not JSON objects with a string "key" throw StudyError naming the
/// line.
[[nodiscard]] std::set<std::string> ReadDoneKeys(const std::string& file, bool repair,
                                                 bool retry_errors = false);

struct RunnerOptions {
  std::string output;          ///< JSON Lines file (appended to).
  int jobs = 0;                ///< Worker threads; 0 = hardware concurrency.
  Shard shard;                 ///< Which combinations to run.
  long long limit = -1;        ///< Start at most this many new runs (-1: all).
  bool retry_errors = false;   ///< Rerun keys whose record is an error.
  /// Progress: 0 = none, 1 = plain lines, 2 = a redrawn bar (terminal),
  /// -1 = decide with isatty(stderr).
  int progress = -1;
  std::ostream* log = nullptr;  ///< Progress and notes (stderr if null).
  /// Set (e.g. by a signal handler) to stop starting new runs.
  const std::atomic<bool>* stop = nullptr;
};

struct RunnerReport {
  std::size_t total = 0;      ///< Combinations in this shard.
  std::size_t skipped = 0;    ///< Already in the results file.
  std::size_t ran = 0;        ///< Finished now.
  std::size_t converged = 0;  ///< Of those, status converged.
  std::size_t errors = 0;     ///< Of those, status error.
  std::size_t remaining = 0;  ///< Not run (limit or stop).
  double seconds = 0.0;       ///< Wall time.
};

/// Runs the study's runs of `options.shard` that are not yet in
/// `options.output`. Runs of serial problems (.nl, plug-ins not declared
/// thread-safe) all go to worker 0, one at a time; every other run is taken
/// by whichever worker is free. Each line is written with one write() under
/// a lock and flushed.
RunnerReport RunStudy(const Study& study, const RunnerOptions& options);

}  // namespace study
