// summary.cpp — results files, summary tables, performance profiles.
#include "summary.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <ostream>
#include <set>

#include "study.h"

namespace study {

using nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The run's place in its study (its combination index), +inf if the
// record has none.
double StudyIndex(const Record& r) {
  return r.raw.contains("index") && r.raw["index"].is_number() ? r.raw["index"].get<double>() : kInf;
}

std::optional<double> OptNumber(const json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  return j[key].get<double>();
}

std::vector<double> Numbers(const json& a) {
  std::vector<double> v;
  if (!a.is_array()) return v;
  for (const json& x : a) v.push_back(x.is_number() ? x.get<double>() : kNaN);
  return v;
}

}  // namespace

Record ParseRecord(const json& j, const std::string& where) {
  if (!j.is_object()) throw StudyError(where + ": not a JSON object");
  Record r;
  try {
    r.key = j.at("key").get<std::string>();
    r.problem = j.at("problem").get<std::string>();
    r.algorithm = j.at("algorithm").get<std::string>();
    r.label = j.value("label", std::string("default"));
    r.start = j.value("start", std::string("given"));
    r.status = j.at("status").get<std::string>();
    r.feasible = j.value("feasible", false);
    r.objective = OptNumber(j, "objective");
    r.iterations = j.value("iterations", 0);
    r.lp_solves = j.value("lp_solves", 0);
    r.seconds = j.value("seconds", 0.0);
    r.max_violation = OptNumber(j, "max_violation");
    r.reference = OptNumber(j, "reference");
    if (j.contains("history")) {
      r.objective_history = Numbers(j["history"].value("objective", json::array()));
      r.violation_history = Numbers(j["history"].value("violation", json::array()));
    }
  } catch (const json::exception& e) {
    throw StudyError(where + ": bad record (" + std::string(e.what()) + ")");
  }
  r.raw = j;
  return r;
}

std::vector<Record> LoadRecords(const std::vector<std::string>& files, std::vector<std::string>* notes) {
  std::vector<Record> out;
  std::map<std::string, std::size_t> at;
  for (const std::string& file : files) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw StudyError(file + ": cannot open results file");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t b = 0, line = 0;
    while (b < text.size()) {
      std::size_t e = text.find('\n', b);
      const bool last_incomplete = e == std::string::npos;
      if (last_incomplete) e = text.size();
      ++line;
      const std::string s = text.substr(b, e - b);
      b = e + 1;
      if (s.find_first_not_of(" \t\r") == std::string::npos) continue;
      const std::string where = file + ":" + std::to_string(line);
      json j;
      try {
        j = json::parse(s);
      } catch (const json::exception&) {
        if (last_incomplete) {
          if (notes) notes->push_back(where + ": incomplete last line skipped");
          continue;
        }
        throw StudyError(where + ": not a JSON object (is this a results file?)");
      }
      Record r = ParseRecord(j, where);
      if (auto it = at.find(r.key); it != at.end()) {
        out[it->second] = std::move(r);
      } else {
        at[r.key] = out.size();
        out.push_back(std::move(r));
      }
    }
  }
  // Study order: a study on several threads writes its lines as the runs
  // finish, and the tables and figures must not depend on which finished
  // first (the legends of docs/figures changed between two runs of
  // make_figures.sh). Stable, so records without an index keep file order.
  std::stable_sort(out.begin(), out.end(),
                   [](const Record& a, const Record& b) { return StudyIndex(a) < StudyIndex(b); });
  return out;
}

std::map<std::string, double> BestKnown(const std::vector<Record>& records,
                                        const std::map<std::string, double>& overrides) {
  std::map<std::string, double> best;
  std::map<std::string, double> reference;
  for (const Record& r : records) {
    if (r.reference) reference[r.problem] = *r.reference;
    if (r.feasible && r.objective && std::isfinite(*r.objective)) {
      auto it = best.find(r.problem);
      if (it == best.end() || *r.objective < it->second) best[r.problem] = *r.objective;
    }
  }
  for (const auto& [p, v] : reference) best[p] = v;
  for (const auto& [p, v] : overrides) best[p] = v;
  return best;
}

double RelativeGap(double f, double b) { return (f - b) / std::max(1.0, std::abs(b)); }

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::vector<SummaryRow> Summarize(const std::vector<Record>& records, const std::map<std::string, double>& best,
                                  bool across) {
  // Group in order of first appearance of problem, then algorithm, setting.
  std::vector<std::string> problem_order;
  std::map<std::string, std::size_t> problem_rank;
  for (const Record& r : records)
    if (problem_rank.emplace(r.problem, problem_order.size()).second) problem_order.push_back(r.problem);
  auto alg_rank = [](const std::string& a) { return a == "map" ? 0 : a == "dapa" ? 1 : a == "trust-region" ? 2 : 3; };
  struct Group {
    std::size_t prank;
    int arank;
    std::string problem, algorithm, label;
    std::vector<const Record*> runs;
  };
  std::map<std::string, Group> groups;
  // Settings in study order: the smallest combination index of their runs
  // (records without an index: order of appearance).
  std::map<std::string, double> label_order;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    const double index = StudyIndex(r);
    const double rank = std::isfinite(index) ? index : 1e18 + static_cast<double>(i);
    auto [it, fresh] = label_order.emplace(r.algorithm + "\n" + r.label, rank);
    if (!fresh) it->second = std::min(it->second, rank);
  }
  for (const Record& r : records) {
    const std::string problem = across ? "(all)" : r.problem;
    const std::string id = problem + "\n" + r.algorithm + "\n" + r.label;
    Group& g = groups[id];
    if (g.runs.empty()) g = {across ? 0 : problem_rank[r.problem], alg_rank(r.algorithm), problem, r.algorithm, r.label, {}};
    g.runs.push_back(&r);
  }
  std::vector<const Group*> order;
  for (const auto& [id, g] : groups) order.push_back(&g);
  std::sort(order.begin(), order.end(), [&](const Group* a, const Group* b) {
    if (a->prank != b->prank) return a->prank < b->prank;
    if (a->arank != b->arank) return a->arank < b->arank;
    if (a->algorithm != b->algorithm) return a->algorithm < b->algorithm;
    return label_order[a->algorithm + "\n" + a->label] < label_order[b->algorithm + "\n" + b->label];
  });
  std::vector<SummaryRow> rows;
  for (const Group* g : order) {
    SummaryRow row;
    row.problem = g->problem;
    row.algorithm = g->algorithm;
    row.label = g->label;
    std::vector<double> it, lp, sec, obj, gap;
    for (const Record* r : g->runs) {
      ++row.runs;
      row.converged += r->converged();
      it.push_back(r->iterations);
      lp.push_back(r->lp_solves);
      sec.push_back(r->seconds);
      if (r->feasible && r->objective && std::isfinite(*r->objective)) {
        ++row.feasible;
        obj.push_back(*r->objective);
        if (auto b = best.find(r->problem); b != best.end()) gap.push_back(RelativeGap(*r->objective, b->second));
      }
    }
    std::map<std::string, int> count;
    for (const Record* r : g->runs) ++count[r->status];
    std::vector<std::pair<int, std::string>> by;
    for (const auto& [st, n] : count) by.push_back({-n, st});
    std::sort(by.begin(), by.end());
    for (const auto& [n, st] : by) row.statuses += (row.statuses.empty() ? "" : ", ") + st + " " + std::to_string(-n);
    row.success_rate = row.runs ? static_cast<double>(row.converged) / row.runs : 0.0;
    row.median_iterations = Median(it);
    row.worst_iterations = *std::max_element(it.begin(), it.end());
    row.median_lp_solves = Median(lp);
    row.worst_lp_solves = *std::max_element(lp.begin(), lp.end());
    row.median_seconds = Median(sec);
    row.worst_seconds = *std::max_element(sec.begin(), sec.end());
    row.median_objective = Median(obj);
    if (!across)
      if (auto b = best.find(g->problem); b != best.end()) row.best_known = b->second;
    if (!gap.empty()) {
      row.median_gap = Median(gap);
      row.worst_gap = *std::max_element(gap.begin(), gap.end());
    }
    rows.push_back(row);
  }
  return rows;
}

namespace {

std::string Fmt(double v, const char* fmt = "%.6g") {
  if (std::isnan(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string MdField(const std::string& s) {
  std::string q;
  for (char c : s) q += c == '|' ? std::string("\\|") : std::string(1, c);
  return q;
}

}  // namespace

void WriteSummaryCsv(std::ostream& out, const std::vector<SummaryRow>& rows) {
  out << "problem,algorithm,setting,runs,converged,success_rate,feasible,median_iterations,worst_iterations,"
         "median_lp_solves,worst_lp_solves,median_objective,best_known,median_gap,worst_gap,median_seconds,"
         "worst_seconds,statuses\n";
  for (const SummaryRow& r : rows) {
    out << CsvField(r.problem) << ',' << CsvField(r.algorithm) << ',' << CsvField(r.label) << ',' << r.runs << ','
        << r.converged << ',' << Fmt(r.success_rate, "%.4g") << ',' << r.feasible << ','
        << Fmt(r.median_iterations) << ',' << Fmt(r.worst_iterations) << ',' << Fmt(r.median_lp_solves) << ','
        << Fmt(r.worst_lp_solves) << ',' << Fmt(r.median_objective, "%.10g") << ','
        << Fmt(r.best_known, "%.10g") << ',' << Fmt(r.median_gap, "%.3e") << ',' << Fmt(r.worst_gap, "%.3e")
        << ',' << Fmt(r.median_seconds, "%.4g") << ',' << Fmt(r.worst_seconds, "%.4g") << ','
        << CsvField(r.statuses) << '\n';
  }
}

void WriteSummaryMarkdown(std::ostream& out, const std::vector<SummaryRow>& rows) {
  out << "| problem | algorithm | setting | runs | converged | feasible | iterations median / worst "
         "| LP solves median / worst | objective (median) | rel. gap median / worst | time median / worst (s) "
         "| statuses |\n";
  out << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const SummaryRow& r : rows) {
    out << "| " << MdField(r.problem) << " | " << r.algorithm << " | " << MdField(r.label) << " | " << r.runs
        << " | " << r.converged << " (" << Fmt(100.0 * r.success_rate, "%.0f") << " %) | " << r.feasible << " | "
        << Fmt(r.median_iterations) << " / " << Fmt(r.worst_iterations) << " | " << Fmt(r.median_lp_solves)
        << " / " << Fmt(r.worst_lp_solves) << " | " << Fmt(r.median_objective, "%.6f") << " | "
        << (std::isnan(r.median_gap) ? "-" : Fmt(r.median_gap, "%.2e") + " / " + Fmt(r.worst_gap, "%.2e"))
        << " | " << Fmt(r.median_seconds, "%.3g") << " / " << Fmt(r.worst_seconds, "%.3g") << " | " << r.statuses
        << " |\n";
  }
}

// ---- performance profiles --------------------------------------------------

Profile ComputeProfile(const std::vector<std::vector<double>>& cost, const std::vector<std::string>& solvers) {
  Profile prof;
  prof.solvers = solvers;
  const std::size_t ns = solvers.size(), np = cost.size();
  std::set<double> taus{1.0};
  for (std::size_t p = 0; p < np; ++p) {
    if (cost[p].size() != ns) throw StudyError("performance profile: row " + std::to_string(p) + " has " +
                                               std::to_string(cost[p].size()) + " costs for " +
                                               std::to_string(ns) + " solvers");
    double best = kInf;
    for (double c : cost[p]) {
      if (!(c > 0) && !std::isinf(c)) throw StudyError("performance profile: costs must be > 0 (or inf)");
      best = std::min(best, c);
    }
    std::vector<double> r(ns, kInf);
    for (std::size_t s = 0; s < ns; ++s)
      if (std::isfinite(best) && std::isfinite(cost[p][s])) {
        r[s] = cost[p][s] / best;
        taus.insert(r[s]);
      }
    prof.ratios.push_back(r);
  }
  prof.taus.assign(taus.begin(), taus.end());
  prof.rho.assign(ns, std::vector<double>(prof.taus.size(), 0.0));
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t k = 0; k < prof.taus.size(); ++k) {
      std::size_t count = 0;
      for (std::size_t p = 0; p < np; ++p) count += prof.ratios[p][s] <= prof.taus[k];
      prof.rho[s][k] = np ? static_cast<double>(count) / np : 0.0;
    }
  return prof;
}

SuccessCriterion ParseSuccess(const std::string& text) {
  SuccessCriterion c;
  if (text == "converged") return c;
  if (text.rfind("gap:", 0) == 0) {
    const std::string t = text.substr(4);
    double tol;
    auto r = std::from_chars(t.data(), t.data() + t.size(), tol);
    if (r.ec == std::errc() && r.ptr == t.data() + t.size() && tol >= 0) {
      c.kind = "gap";
      c.gap_tolerance = tol;
      return c;
    }
  }
  throw StudyError("--success: expected \"converged\" or \"gap:TOL\" (TOL >= 0), got \"" + text + "\"");
}

bool Succeeded(const Record& r, const SuccessCriterion& c, const std::map<std::string, double>& best) {
  if (c.kind == "converged") return r.converged();
  if (!r.feasible || !r.objective || !std::isfinite(*r.objective)) return false;
  auto b = best.find(r.problem);
  return b != best.end() && RelativeGap(*r.objective, b->second) <= c.gap_tolerance;
}

CostTable BuildCostTable(const std::vector<Record>& records, const std::string& metric,
                         const SuccessCriterion& success, const std::map<std::string, double>& best) {
  if (metric != "iterations" && metric != "seconds")
    throw StudyError("--metric: expected iterations or seconds, got \"" + metric + "\"");
  // Algorithms with more than one setting are named algorithm/setting.
  std::map<std::string, std::set<std::string>> labels;
  for (const Record& r : records) labels[r.algorithm].insert(r.label);
  auto solver_of = [&](const Record& r) {
    return labels[r.algorithm].size() > 1 ? r.algorithm + "/" + r.label : r.algorithm;
  };
  CostTable t;
  std::map<std::string, std::size_t> pi, si;
  for (const Record& r : records) {
    const std::string p = r.start == "given" ? r.problem : r.problem + " " + r.start;
    if (pi.emplace(p, t.problems.size()).second) t.problems.push_back(p);
    const std::string s = solver_of(r);
    if (si.emplace(s, t.solvers.size()).second) t.solvers.push_back(s);
  }
  // Solvers in a fixed order (map, dapa, trust-region, then by name) so
  // that figures do not depend on the order runs finished in.
  auto rank = [](const std::string& s) {
    return s.rfind("map", 0) == 0 ? 0 : s.rfind("dapa", 0) == 0 ? 1 : s.rfind("trust-region", 0) == 0 ? 2 : 3;
  };
  std::stable_sort(t.solvers.begin(), t.solvers.end(), [&](const std::string& a, const std::string& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
  });
  for (std::size_t i = 0; i < t.solvers.size(); ++i) si[t.solvers[i]] = i;
  t.cost.assign(t.problems.size(), std::vector<double>(t.solvers.size(), kInf));
  for (const Record& r : records) {
    const std::string p = r.start == "given" ? r.problem : r.problem + " " + r.start;
    if (!Succeeded(r, success, best)) continue;
    const double v = metric == "iterations" ? std::max(1.0, static_cast<double>(r.iterations))
                                            : std::max(1e-6, r.seconds);
    t.cost[pi[p]][si[solver_of(r)]] = v;
  }
  return t;
}

}  // namespace study
