// report.cpp — SolveResult reports and the table logger observer.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

#include "slp/solver.h"

namespace slp {
namespace {

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

std::string SolveResult::BriefReport() const {
  std::ostringstream s;
  s << "slp " << ToString(algorithm) << ": " << ToString(status)
    << ", objective " << Format("%.10g", objective) << ", max violation "
    << Format("%.2e", max_violation) << ", " << iterations << " iterations, "
    << lp_solves << " LPs, " << Format("%.3g", solve_seconds) << " s";
  return s.str();
}

std::string SolveResult::FullReport() const {
  std::ostringstream s;
  s << BriefReport() << "\n";
  if (!message.empty()) s << "  message:          " << message << "\n";
  s << "  feasible:         " << (feasible ? "yes" : "no") << "\n";
  s << "  simplex iters:    " << lp_iterations << "\n";
  if (contractions > 0) s << "  contractions:     " << contractions << "\n";
  if (resets_applied + resets_rejected > 0)
    s << "  resets:           " << resets_applied << " applied, "
      << resets_rejected << " rejected\n";
  if (local_minima_left > 0)
    s << "  local minima left: " << local_minima_left << "\n";
  s << "  time:             " << Format("%.6f", solve_seconds) << " s (LP "
    << Format("%.6f", lp_seconds) << " s, evaluation "
    << Format("%.6f", evaluation_seconds) << " s, KKT " << Format("%.6f", kkt_seconds)
    << " s)\n";
  if (kkt.computed()) {
    s << "  KKT (" << kkt.multiplier_source << "): stationarity "
      << Format("%.2e", kkt.stationarity) << ", complementarity "
      << Format("%.2e", kkt.complementarity) << ", feasibility "
      << Format("%.2e", kkt.feasibility) << "\n";
  }
  return s.str();
}

TableLogger::TableLogger(std::ostream& out, Algorithm algorithm)
    : out_(out), algorithm_(algorithm) {}

ObserverAction TableLogger::OnIteration(const IterationRecord& r) {
  char line[256];
  if (r.iteration == 0) {
    const char* extra = algorithm_ == Algorithm::kMap    ? "  max bound"
                        : algorithm_ == Algorithm::kDapa ? " contr"
                                                         : "     radius   penalty     ratio";
    std::snprintf(line, sizeof line, "%5s %16s %10s %10s %s %5s %6s  %s\n", "iter",
                  "objective", "max viol", "step", extra, "LPs", "simplx", "note");
    out_ << line;
  }
  std::string extra;
  if (algorithm_ == Algorithm::kMap) {
    extra = Format("%11.4g", r.max_step_bound);
  } else if (algorithm_ == Algorithm::kDapa) {
    extra = Format("%6.0f", r.contractions);
  } else {
    extra = Format("%11.3e", r.max_step_bound) + Format("%10.2e", r.penalty) +
            Format("%10.3g", std::max(r.ratio, -9.99e99));
  }
  std::string note = r.note;
  if (!r.accepted && r.iteration > 0) note = "rejected" + (note.empty() ? "" : "; " + note);
  if (r.reset_applied) note += note.empty() ? "reset" : "; reset";
  if (r.phase1) note = "phase1" + (note.empty() ? "" : "; " + note);
  std::snprintf(line, sizeof line, "%5d %16.10g %10.3e %10.3e %s %5d %6d  %s\n",
                r.iteration, r.objective, r.max_violation, r.step_norm, extra.c_str(),
                r.lp_solves, r.lp_iterations, note.c_str());
  out_ << line;
  out_.flush();
  return ObserverAction::kContinue;
}

}  // namespace slp
