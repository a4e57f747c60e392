// commands.cpp — the `pathplan` subcommands.
#include "commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#include "slp/path/plot.h"
#include "slp/path/trajectory.h"

namespace pathplan {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string Fixed(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void WriteJsonFile(const nlohmann::json& j, const std::string& filename) {
  std::ofstream f(filename);
  if (!f) throw std::runtime_error("cannot write " + filename);
  f << j.dump(2) << "\n";
  if (!f) throw std::runtime_error("error writing " + filename);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

PlanSettings SettingsFrom(const SolveArgs& a) {
  PlanSettings s;
  s.algorithm = ParseAlgorithm(a.algorithm);
  if (!a.reset.empty()) {
    if (a.reset != "none" && a.reset != "indifference")
      throw std::invalid_argument("--reset must be none or indifference");
    s.reset = a.reset == "indifference";
  }
  if (!(a.lambda > 0.0 && a.lambda < 1.0))
    throw std::invalid_argument("--lambda must be in (0, 1)");
  s.lambda = a.lambda;
  if (!a.step_bounds.empty()) {
    if (a.step_bounds.size() != 2 || !(a.step_bounds[0] > 0) || !(a.step_bounds[1] > 0) ||
        !std::isfinite(a.step_bounds[0]) || !std::isfinite(a.step_bounds[1]))
      throw std::invalid_argument("--step-bounds takes two positive numbers T,TAU");
    s.step_bound_T = a.step_bounds[0];
    s.step_bound_tau = a.step_bounds[1];
  }
  if (a.stop == "paper") s.stop = slp::StopRule::kPaper;
  else if (a.stop == "tolerance") s.stop = slp::StopRule::kTolerance;
  else if (!a.stop.empty()) throw std::invalid_argument("--stop must be paper or tolerance");
  if (a.row_form == "paper") s.row_form = slp::path::RowForm::kPaper;
  else if (a.row_form == "scaled") s.row_form = slp::path::RowForm::kScaled;
  else if (a.row_form == "ratio") s.row_form = slp::path::RowForm::kRatio;
  else if (!a.row_form.empty()) throw std::invalid_argument("--row-form must be paper, scaled or ratio");
  s.restoration = a.restoration;
  s.first_lp_barrier = a.first_lp_barrier;
  s.first_lp_slack_basis = a.first_lp_slack_basis;
  s.no_first_lp_windows = a.no_first_lp_windows;
  s.no_relinearized_lp_windows = a.no_relinearized_lp_windows;
  s.no_backtracking = a.no_backtracking;
  s.no_lp_active_polish = a.no_lp_active_polish;
  s.no_stall_polish = a.no_stall_polish;
  s.no_lp_polish_multipliers = a.no_lp_polish_multipliers;
  s.no_partial_polish = a.no_partial_polish;
  s.no_branch_jumps = a.no_branch_jumps;
  if (a.max_iterations < 1) throw std::invalid_argument("--max-iterations must be >= 1");
  s.max_iterations = a.max_iterations;
  if (!(a.time_limit > 0.0)) throw std::invalid_argument("--time-limit must be positive");
  s.time_limit = a.time_limit;
  return s;
}

int RunSolve(const SolveArgs& args, std::ostream& out) {
  const PlanSettings settings = SettingsFrom(args);
  slp::path::PathSpec spec = slp::path::ReadPathFile(args.file);
  if (!args.start.empty()) {
    if (args.start.size() != 2 || !(args.start[0] > 0) || !(args.start[1] > 0) ||
        !std::isfinite(args.start[0]) || !std::isfinite(args.start[1]))
      throw std::invalid_argument("--start takes two positive numbers T,TAU");
    const int m = spec.num_segments();
    spec.initial = slp::path::Schedule{std::vector<double>(m, args.start[0]),
                                       std::vector<double>(m + 1, args.start[1])};
  }
  slp::TableLogger logger(out, settings.algorithm);
  std::vector<slp::IterationObserver*> observers;
  if (!args.quiet) observers.push_back(&logger);
  const PlanOutcome o = Plan(spec, settings, observers);
  const slp::SolveResult& r = o.result;
  out << r.FullReport();
  if (!o.schedule.segment_times.empty()) {
    out << "  ET = " << Fixed(o.total_time, 6) << " s\n  T   =";
    for (double t : o.schedule.segment_times) out << " " << Fixed(t, 4);
    out << "\n  tau =";
    for (double t : o.schedule.blend_half_times) out << " " << Fixed(t, 4);
    out << "\n";
  }
  if (!args.output.empty()) WriteJsonFile(ResultJson(o, settings), args.output);
  // Only the paper's rows (absolute 1e-9 in cm^2 s^2 etc.) can accept a
  // schedule whose limits are exceeded by more than 1e-9 relative: say so.
  if (r.feasible && o.relative_violation > 1e-9) {
    std::cerr << "pathplan: warning: the schedule meets the " << RowFormName(RowFormOf(settings))
              << " rows to 1e-9 in their own units but exceeds a limit by "
              << o.relative_violation << " relative; use --row-form ratio\n";
  }
  if (!r.feasible) {
    std::cerr << "pathplan: no feasible schedule (" << slp::ToString(r.status) << ": " << r.message
              << ")\n";
    return 2;
  }
  return 0;
}

int RunPaper(const PaperArgs& args, std::ostream& out) {
  const slp::path::PathSpec spec = slp::path::ReadPathFile(args.file);
  struct Row {
    std::string name;
    int iterations;
    double et, seconds;
    const PaperScheme* paper;
  };
  std::vector<Row> rows;
  auto time_it = [&](const PlanSettings& s, PlanOutcome& first) {
    std::vector<double> t;
    for (int k = 0; k < std::max(1, args.repeat); ++k) {
      PlanOutcome o = Plan(spec, s);
      t.push_back(o.result.solve_seconds);
      if (k == 0) first = std::move(o);
    }
    return Median(t);
  };
  for (const PaperScheme& scheme : PaperSchemes()) {
    PlanOutcome o;
    const double seconds = time_it(PaperSettings(scheme), o);
    out << "== " << scheme.name << "\n";
    out << "   k      ET ours    ET paper      diff   contractions ours/paper\n";
    const auto& h = o.result.history;
    const std::size_t rows_k = std::max(h.size(), scheme.et.size());
    for (std::size_t k = 0; k < rows_k; ++k) {
      const bool ours = k < h.size();
      const double et = ours ? h[k].objective : NAN;
      const bool dash = ours && k > 0 && !h[k].accepted;
      const double paper = k < scheme.et.size() ? scheme.et[k] : NAN;
      double paper_value = paper;
      for (std::size_t q = k; std::isnan(paper_value) && q > 0 && q < scheme.et.size(); --q)
        paper_value = scheme.et[q - 1];  // "-" repeats the value before it
      char line[160];
      std::snprintf(line, sizeof line, "%4zu  %10s%s  %10s%s  %8s   %4s / %s\n", k,
                    ours ? Fixed(et).c_str() : "", dash ? "-" : " ",
                    k < scheme.et.size() ? Fixed(paper_value).c_str() : "",
                    k < scheme.et.size() && std::isnan(paper) ? "-" : " ",
                    ours && k < scheme.et.size() ? Fixed(et - paper_value).c_str() : "",
                    ours && k > 0 && scheme.algorithm == slp::Algorithm::kDapa
                        ? std::to_string(h[k].contractions).c_str() : "",
                    k > 0 && k <= scheme.contractions.size()
                        ? std::to_string(scheme.contractions[k - 1]).c_str() : "");
      out << line;
    }
    out << "   status " << slp::ToString(o.result.status) << ", KKT stationarity "
        << o.result.kkt.stationarity << "\n\n";
    rows.push_back({scheme.name, o.result.iterations, o.total_time, seconds, &scheme});
  }
  // The method that goes beyond the paper, from the same start.
  PlanSettings tr;
  tr.algorithm = slp::Algorithm::kTrustRegion;
  PlanOutcome best;
  const double tr_seconds = time_it(tr, best);
  out << "== trust-region SLP (beyond the paper)\n   ET " << Fixed(best.total_time, 6)
      << " s, " << best.result.iterations << " iterations, status "
      << slp::ToString(best.result.status) << ", KKT stationarity " << best.result.kkt.stationarity
      << ", max relative violation " << best.relative_violation << "\n\n";
  rows.push_back({"trust-region SLP", best.result.iterations, best.total_time, tr_seconds, nullptr});

  out << "== Table 4 (ours beside the paper; our time is the median wall time of "
      << std::max(1, args.repeat) << " solves on this machine)\n";
  out << "   algorithm                   iterations      ET (s)         time (s)\n";
  out << "                               ours paper   ours    paper    ours      CDC 6500\n";
  for (const Row& r : rows) {
    char line[200];
    std::snprintf(line, sizeof line, "   %-26s %5d %5s   %7.3f %7s   %.2e  %s\n", r.name.c_str(),
                  r.iterations, r.paper ? std::to_string(r.paper->iterations).c_str() : "-",
                  r.et, r.paper ? Fixed(r.paper->final_et).c_str() : "-", r.seconds,
                  r.paper ? Fixed(r.paper->cdc6500_seconds).c_str() : "-");
    out << line;
  }
  return 0;
}

slp::path::Schedule ReadSchedule(const std::string& filename) {
  std::ifstream f(filename);
  if (!f) throw std::runtime_error("cannot open schedule file " + filename);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(filename + ": not valid JSON (" + e.what() + ")");
  }
  slp::path::Schedule s;
  for (const char* key : {"segment_times", "blend_half_times"}) {
    if (!j.contains(key) || !j[key].is_array())
      throw std::runtime_error(filename + ": missing array \"" + key + "\"");
    auto& dst = std::string(key) == "segment_times" ? s.segment_times : s.blend_half_times;
    for (const auto& v : j[key]) {
      if (!v.is_number()) throw std::runtime_error(filename + ": \"" + key + "\" holds a non-number");
      dst.push_back(v.get<double>());
    }
  }
  return s;
}

int RunSample(const SampleArgs& args, std::ostream& out) {
  const slp::path::PathSpec spec = slp::path::ReadPathFile(args.file);
  const slp::path::Schedule schedule = ReadSchedule(args.schedule);
  if (!(args.dt > 0.0) || !std::isfinite(args.dt)) throw std::invalid_argument("--dt must be positive");
  const slp::path::LimitReport rep = slp::path::CheckLimits(spec, schedule, args.dt);
  const bool deg = slp::path::AngleUnitOf(spec) == slp::path::AngleUnit::kDegrees;
  const double a = deg ? kRadToDeg : 1.0;
  const char* au = deg ? "deg" : "rad";
  char line[200];
  out << "trajectory: ET " << Fixed(rep.duration, 6) << " s, " << rep.num_samples << " samples\n";
  out << "largest ratio to each limit (time of the worst):\n";
  const double ratios[4] = {rep.max_linear_velocity_ratio, rep.max_linear_acceleration_ratio,
                            rep.max_angular_velocity_ratio, rep.max_angular_acceleration_ratio};
  const char* names[4] = {"linear velocity", "linear acceleration", "angular velocity",
                          "angular acceleration"};
  const double values[4] = {rep.max_linear_velocity, rep.max_linear_acceleration,
                            rep.max_angular_velocity * a, rep.max_angular_acceleration * a};
  for (int k = 0; k < 4; ++k) {
    std::snprintf(line, sizeof line, "  %-22s %.12f  (max %.6g%s at t = %.4f s)\n", names[k],
                  ratios[k], values[k], k < 2 ? "" : (std::string(" ") + au + (k == 2 ? "/s" : "/s^2")).c_str(),
                  rep.worst_time[k]);
    out << line;
  }
  out << "corner deviation (formula |dv| tau/4, measured closest approach):\n";
  for (std::size_t j = 0; j < rep.corner_deviation.size(); ++j) {
    std::snprintf(line, sizeof line, "  corner %zu: %.6f  %.6f   orientation %.6f %s\n", j,
                  rep.corner_deviation[j], rep.corner_deviation_measured[j],
                  rep.corner_orientation_deviation[j] * a, au);
    out << line;
  }
  std::snprintf(line, sizeof line,
                "final pose: position error %.3e, orientation %.6f deg from the last waypoint\n",
                rep.final_position_error, rep.final_orientation_error_deg);
  out << line;
  const bool ok = rep.within(1e-9);
  out << "within every limit (1e-9 relative): " << (ok ? "yes" : "NO") << "\n";
  if (!args.csv.empty()) {
    std::ofstream f(args.csv);
    if (!f) throw std::runtime_error("cannot write " + args.csv);
    slp::path::Trajectory traj(spec, schedule);
    slp::path::WriteSamplesCsv(f, traj.Sample(args.dt), slp::path::AngleUnitOf(spec));
    out << "wrote " << args.csv << "\n";
  }
  return ok ? 0 : 3;
}

int RunPlot(const PlotArgs& args, std::ostream& out) {
  const slp::path::PathSpec spec = slp::path::ReadPathFile(args.file);
  const slp::path::Schedule schedule = ReadSchedule(args.schedule);
  if (!(args.dt > 0.0) || !std::isfinite(args.dt)) throw std::invalid_argument("--dt must be positive");
  slp::path::Trajectory traj(spec, schedule);
  slp::path::PlotRequest req;
  req.output = args.output;
  req.samples = traj.Sample(args.dt);
  req.limits = spec.limits;
  req.angle_unit = slp::path::AngleUnitOf(spec);
  req.title = spec.name;
  req.length_unit = "cm";
  // ET per iteration, if the schedule file has a history.
  std::ifstream f(args.schedule);
  nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_object() && j.contains("history") && j["history"].is_array()) {
    for (const auto& h : j["history"]) {
      if (h.contains("iteration") && h.contains("total_time") && h["total_time"].is_number() &&
          h.value("accepted", true))
        req.et_history.emplace_back(h["iteration"].get<int>(), h["total_time"].get<double>());
    }
  }
  const slp::path::PlotResult r = slp::path::WritePlot(req);
  out << r.message << "\n";
  return r.ok() ? 0 : 4;
}

int RunGenerate(const GenerateArgs& args, std::ostream& out) {
  if (args.segments < 1) throw std::invalid_argument("--segments must be >= 1");
  const slp::path::PathSpec spec = slp::path::GenerateRandomPath(args.segments, args.seed);
  if (args.output.empty()) {
    out << slp::path::ToJson(spec).dump(1) << "\n";
  } else {
    slp::path::WritePathFile(spec, args.output);
  }
  return 0;
}

}  // namespace pathplan
