// slp/path/plot.h — figures of a sampled trajectory, drawn by gnuplot.
//
// WritePlot writes a gnuplot script and its data next to the requested
// output file and runs the `gnuplot` found on PATH to draw four panels —
// linear speed, linear acceleration magnitude, angular speed and angular
// acceleration magnitude against time — each with its limit as a dashed
// horizontal line. Given an optimiser's history of (iteration, ET), it also
// draws "ET per iteration" into a second file beside the first. We never
// rasterise anything ourselves: without gnuplot the script and data are
// still written, so the user can run gnuplot elsewhere, and the result says
// so instead of failing.
//
// Files for output "dir/name.svg" (or .png):
//   dir/name.gp       the script (absolute, safely quoted file names)
//   dir/name.dat      samples, comma separated, '#' header (the CSV columns)
//   dir/name_et.dat   "iteration,ET" rows, only with a history
//   dir/name_et.svg   the ET figure, only with a history
// gnuplot runs via posix_spawn with an argument vector (no shell), so file
// names cannot inject commands; names with control characters are refused.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "slp/path/path_spec.h"
#include "slp/path/trajectory.h"

namespace slp::path {

struct PlotRequest {
  /// Figure to produce; the extension (.svg or .png, any case) picks the
  /// gnuplot terminal (svg, or pngcairo falling back to png).
  std::filesystem::path output;
  std::vector<TrajectorySample> samples;  ///< In time order, internal units.
  Limits limits;                          ///< Internal units (rad).
  /// Unit of the angular panels and limits; use AngleUnitOf(spec) to follow
  /// the path file.
  AngleUnit angle_unit = AngleUnit::kRadians;
  std::string title;        ///< Figure title, shown verbatim.
  std::string length_unit;  ///< For axis labels ("cm"); empty: "length".
  /// Optional (iteration, ET) per accepted iterate; empty: no ET figure.
  std::vector<std::pair<int, double>> et_history;
  int width = 1200;  ///< Pixels (svg: user units).
  int height = 900;
};

enum class PlotStatus {
  kOk,               ///< gnuplot ran and every figure is non-empty.
  kGnuplotNotFound,  ///< No executable `gnuplot` on PATH; files written.
  kGnuplotFailed,    ///< gnuplot ran but failed or wrote nothing.
};

struct PlotResult {
  PlotStatus status = PlotStatus::kGnuplotFailed;
  std::filesystem::path script;          ///< Always written.
  std::filesystem::path data;            ///< Always written.
  std::filesystem::path history_data;    ///< Empty without a history.
  std::filesystem::path output;          ///< The figure (if kOk).
  std::filesystem::path history_output;  ///< ET figure (if kOk and history).
  std::filesystem::path gnuplot;         ///< Executable used, if found.
  /// One line for the user, e.g. "gnuplot not found; wrote script X and
  /// data Y" or "wrote X".
  std::string message;
  std::string gnuplot_stderr;  ///< What gnuplot printed on stderr.
  [[nodiscard]] bool ok() const { return status == PlotStatus::kOk; }
};

/// Writes script and data, then runs gnuplot. Throws std::invalid_argument
/// for an unsupported extension, no samples, or a file name gnuplot cannot
/// quote; std::runtime_error when a file cannot be written (the parent
/// directory is created if missing). Missing or failing gnuplot is reported
/// in the result, not thrown.
[[nodiscard]] PlotResult WritePlot(const PlotRequest& request);

/// The first executable regular file `name` in the directories of $PATH
/// (the POSIX default path when PATH is unset; an empty entry means the
/// current directory), checked with access(X_OK). nullopt if none.
[[nodiscard]] std::optional<std::filesystem::path> FindExecutableOnPath(
    std::string_view name);

}  // namespace slp::path
