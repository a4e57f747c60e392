// run_options.cpp — key=value option table for the slp executable.
#include "run_options.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <stdexcept>

namespace slp_app {
namespace {

double ParseDouble(const std::string& key, const std::string& value) {
  const char* s = value.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (value.empty() || end == s || *end != '\0' || errno == ERANGE || std::isnan(v)) {
    throw std::invalid_argument("option " + key + ": '" + value + "' is not a number");
  }
  return v;
}

int ParseInt(const std::string& key, const std::string& value) {
  const double v = ParseDouble(key, value);
  if (v != std::floor(v) || v < -2147483647.0 || v > 2147483647.0) {
    throw std::invalid_argument("option " + key + ": '" + value + "' is not an integer");
  }
  return static_cast<int>(v);
}

bool ParseBool(const std::string& key, const std::string& value) {
  if (value == "1" || value == "yes" || value == "true" || value == "on") return true;
  if (value == "0" || value == "no" || value == "false" || value == "off") return false;
  throw std::invalid_argument("option " + key + ": '" + value + "' is not 0/1 (yes/no)");
}

struct OptionDef {
  std::vector<std::string> names;  // first is the documented name
  std::string help;
  std::function<void(RunSettings&, const std::string& key, const std::string& value)> apply;
};

const std::vector<OptionDef>& Table() {
  static const std::vector<OptionDef> table = {
      {{"algorithm", "alg", "method"},
       "map | dapa | trust-region (default trust-region)",
       [](RunSettings& s, const std::string&, const std::string& v) {
         s.solver.algorithm = ParseAlgorithm(v);
       }},
      {{"max_iter", "maxiter", "max_iterations", "iterlim"},
       "iteration limit (default 500)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.max_iterations = ParseInt(k, v);
       }},
      {{"time_limit", "timelim", "maxtime", "max_cpu_time"},
       "wall-clock limit in seconds",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.time_limit = ParseDouble(k, v);
       }},
      {{"tol", "tolerance", "kkt_tol"},
       "tolerance on the scaled KKT residuals (default 1e-8)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.kkt_tolerance = ParseDouble(k, v);
       }},
      {{"obj_tol", "objective_tolerance"},
       "relative objective change for the tolerance stop rule (default 1e-10)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.objective_tolerance = ParseDouble(k, v);
       }},
      {{"step_tol", "step_tolerance"},
       "relative step size for the tolerance stop rule (default 1e-9)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.step_tolerance = ParseDouble(k, v);
       }},
      {{"feas_tol", "feasibility_tolerance", "constr_viol_tol"},
       "row/column feasibility tolerance, absolute and relative (default 1e-9)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         const double t = ParseDouble(k, v);
         s.solver.feasibility.absolute = t;
         s.solver.feasibility.relative = t;
       }},
      {{"stop_rule"},
       "tolerance | paper (Luh & Lin's percentage rule)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         if (v == "tolerance") {
           s.solver.termination.rule = slp::StopRule::kTolerance;
         } else if (v == "paper") {
           s.solver.termination.rule = slp::StopRule::kPaper;
         } else {
           throw std::invalid_argument("option " + k + ": '" + v +
                                       "' must be tolerance or paper");
         }
       }},
      {{"paper_percent"},
       "paper stop rule percentage p (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.termination.paper_percent = ParseDouble(k, v);
       }},
      {{"phase1"},
       "MAP/DAPA: run a phase 1 from an infeasible start (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.phase1 = ParseBool(k, v);
       }},
      {{"reset"},
       "apply the problem's reset hook (default 0)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.use_reset = ParseBool(k, v);
         s.solver.trust_region.use_reset = s.solver.use_reset;
       }},
      {{"map_step", "initial_step"},
       "MAP: initial step bound (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.map.initial_step = ParseDouble(k, v);
       }},
      {{"map_shrink"},
       "MAP: step-bound shrink factor (default 0.5)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.map.shrink_factor = ParseDouble(k, v);
       }},
      {{"dapa_lambda", "contraction"},
       "DAPA: contraction factor lambda (default 2/3)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.dapa.contraction_factor = ParseDouble(k, v);
       }},
      {{"tr_radius", "radius"},
       "trust region: initial radius (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.initial_radius = ParseDouble(k, v);
       }},
      {{"tr_penalty", "penalty"},
       "trust region: initial l1 penalty (default 10)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.initial_penalty = ParseDouble(k, v);
       }},
      {{"tr_box_scales"},
       "trust region: per-variable box scales, 0/1 (default 0; pathplan uses 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.adaptive_scaling = ParseBool(k, v);
       }},
      {{"tr_crash"},
       "trust region: first LP from the start point's active set, 0/1 (default 0; pathplan uses 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.crash_first_lp = ParseBool(k, v);
       }},
      {{"tr_windows"},
       "trust region: columns per window LP for the first LP's basis, 0 = off (default 0; pathplan uses 4000)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.first_lp_windows = ParseInt(k, v);
       }},
      {{"tr_relin_windows"},
       "trust region: window LPs also after a step while the last LP at a new point took this many pivots, 0 = off (default 0; pathplan uses 8000)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.relinearized_window_pivots = ParseInt(k, v);
       }},
      {{"tr_backtrack"},
       "trust region: try 1/2 and 1/4 of a rejected LP step before a new LP, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.backtrack_rejected_steps = ParseBool(k, v);
       }},
      {{"tr_polish_lp_rows"},
       "trust region: the early polish also holds the LP's active rows, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.polish_lp_active_rows = ParseBool(k, v);
       }},
      {{"tr_stall_polish"},
       "trust region: early polish every 8 iterations once f stops moving, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.polish_once_f_stops = ParseBool(k, v);
       }},
      {{"tr_polish_lp_y"},
       "trust region: the early polish starts from the LP's row duals, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.polish_lp_multipliers = ParseBool(k, v);
       }},
      {{"tr_partial_polish"},
       "trust region: finish a blocked early polish on the corners that did not block it, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.partial_polish = ParseBool(k, v);
       }},
      {{"tr_slow_step_correction"},
       "trust region: second-order correction of slow accepted steps, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.correct_slow_steps = ParseBool(k, v);
       }},
      {{"tr_restart"},
       "trust region: rerun from the best feasible point after an infeasible stall, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.restart_from_best = ParseBool(k, v);
       }},
      {{"tr_escapes"},
       "trust region: solves from a better branch the problem offers after converging (default 2)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.max_local_minimum_escapes = ParseInt(k, v);
       }},
      {{"tr_escape_scale"},
       "trust region: box scale of the columns a problem hook's move left alone, in (0, 1] (default 0.01)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.escape_settled_scale = ParseDouble(k, v);
       }},
      {{"tr_escape_rings"},
       "trust region: rings of neighbours of a hook's moved columns solved alone first, 0 = off (default 10)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.escape_local_rings = ParseInt(k, v);
       }},
      {{"tr_frozen_rings"},
       "trust region: rings of neighbours of a partial polish's frozen columns solved alone, 0 = off (default 10)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.frozen_corner_rings = ParseInt(k, v);
       }},
      {{"tr_second_order"},
       "trust region: EQP step on problems with only linear rows, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.second_order = ParseBool(k, v);
       }},
      {{"tr_polish"},
       "trust region: Newton polish on the active set, 0/1 (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.solver.trust_region.polish = ParseBool(k, v);
       }},
      {{"outlev", "print_level", "log"},
       "0: no iteration log, 1: iteration log (default 1)",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.outlev = ParseInt(k, v);
         if (s.outlev < 0) throw std::invalid_argument("option " + k + " must be >= 0");
       }},
      {{"finite_differences", "fd"},
       "1: replace the model's derivatives by finite differences",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.finite_differences = ParseBool(k, v);
       }},
      {{"check_derivatives", "derivative_test"},
       "1: compare derivatives with finite differences at the start",
       [](RunSettings& s, const std::string& k, const std::string& v) {
         s.check_derivatives = ParseBool(k, v);
       }},
      {{"wantsol"},
       "AMPL's wantsol (accepted; the .sol file is always written with -AMPL)",
       [](RunSettings&, const std::string& k, const std::string& v) { (void)ParseInt(k, v); }},
  };
  return table;
}

const OptionDef* Find(const std::string& key) {
  std::string k = key;
  std::transform(k.begin(), k.end(), k.begin(), [](unsigned char c) {
    return c == '-' ? '_' : static_cast<char>(std::tolower(c));
  });
  for (const OptionDef& def : Table()) {
    if (std::find(def.names.begin(), def.names.end(), k) != def.names.end()) return &def;
  }
  return nullptr;
}

}  // namespace

slp::Algorithm ParseAlgorithm(const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) {
    return c == '_' ? '-' : static_cast<char>(std::tolower(c));
  });
  if (t == "map") return slp::Algorithm::kMap;
  if (t == "dapa") return slp::Algorithm::kDapa;
  if (t == "trust-region" || t == "tr" || t == "trustregion") {
    return slp::Algorithm::kTrustRegion;
  }
  throw std::invalid_argument("unknown algorithm '" + text +
                              "' (use map, dapa or trust-region)");
}

void ApplyOption(RunSettings& settings, const std::string& key, const std::string& value) {
  const OptionDef* def = Find(key);
  if (def == nullptr) {
    throw std::invalid_argument("unknown option '" + key + "' (slp -= lists the options)");
  }
  def->apply(settings, key, value);
}

void ApplyOptionTokens(RunSettings& settings, const std::vector<std::string>& tokens) {
  for (std::size_t i = 0; i < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    if (const auto eq = t.find('='); eq != std::string::npos) {
      if (eq == 0) throw std::invalid_argument("option '" + t + "' has no name");
      ApplyOption(settings, t.substr(0, eq), t.substr(eq + 1));
    } else if (i + 1 < tokens.size() && tokens[i + 1].find('=') == std::string::npos &&
               Find(t) != nullptr) {
      ApplyOption(settings, t, tokens[i + 1]);
      ++i;
    } else if (Find(t) != nullptr) {
      throw std::invalid_argument("option '" + t + "' needs a value (" + t + "=...)");
    } else {
      throw std::invalid_argument("unknown option '" + t + "' (slp -= lists the options)");
    }
  }
}

std::vector<std::string> SplitOptionString(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string token; in >> token;) out.push_back(token);
  return out;
}

std::string OptionHelp() {
  std::ostringstream out;
  for (const OptionDef& def : Table()) {
    std::string names = def.names[0];
    out << "  " << names;
    for (std::size_t pad = names.size(); pad < 20; ++pad) out << ' ';
    out << def.help;
    if (def.names.size() > 1) {
      out << " [also:";
      for (std::size_t i = 1; i < def.names.size(); ++i) out << ' ' << def.names[i];
      out << ']';
    }
    out << '\n';
  }
  return out.str();
}

}  // namespace slp_app
