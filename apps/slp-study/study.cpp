// study.cpp — parsing, validation and expansion of studies; one run's
// problem and options.
#include "study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "plan.h"
#include "slp/nl/nl_problem.h"
#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#include "slp/path/path_problem.h"
#include "slp/plugin.h"

#ifndef SLP_STUDY_PAPER_FILE
#define SLP_STUDY_PAPER_FILE "problems/path/examples/luh-lin-1981.json"
#endif

namespace study {

using nlohmann::json;
using slp::Algorithm;

std::string PaperExampleFile() { return SLP_STUDY_PAPER_FILE; }

const char* ToString(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kPaper: return "paper";
    case ProblemKind::kPathFile: return "path";
    case ProblemKind::kGenerated: return "generated";
    case ProblemKind::kNl: return "nl";
    case ProblemKind::kPlugin: return "plugin";
  }
  return "?";
}

Algorithm ParseAlgorithmName(const std::string& name) {
  if (name == "map") return Algorithm::kMap;
  if (name == "dapa") return Algorithm::kDapa;
  if (name == "trust-region" || name == "tr") return Algorithm::kTrustRegion;
  throw StudyError("unknown algorithm \"" + name + "\" (map, dapa, trust-region)");
}

std::string ValueText(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v.get<double>());
    return std::string(buf, r.ptr);
  }
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + ValueText(v[i]);
    return s + "]";
  }
  return v.dump();
}

namespace {

constexpr unsigned kMap = 1, kDapa = 2, kTr = 4, kAll = 7;
unsigned Bit(Algorithm a) {
  return a == Algorithm::kMap ? kMap : a == Algorithm::kDapa ? kDapa : kTr;
}

enum class Type { kBool, kNumber, kInteger, kEnum, kPair };

struct Param {
  const char* name;
  Type type;
  unsigned algorithms;
  bool path_only;
  double lo, hi;        // Numbers: lo < v < hi unless inclusive.
  bool lo_inclusive;
  std::vector<const char*> choices;  // kEnum.
};

const std::vector<Param>& Params() {
  constexpr double inf = 1e300;
  static const std::vector<Param> params = {
      {"reset", Type::kBool, kAll, false, 0, 0, false, {}},
      {"lambda", Type::kNumber, kDapa, false, 0, 1, false, {}},
      {"max_contractions", Type::kInteger, kDapa, false, 1, inf, true, {}},
      {"step_bound", Type::kNumber, kMap, false, 0, inf, false, {}},
      {"step_bounds", Type::kPair, kMap, true, 0, inf, false, {}},
      {"halving", Type::kEnum, kMap, false, 0, 0, false, {"violated-rows", "all-variables"}},
      {"shrink_factor", Type::kNumber, kMap, false, 0, 1, false, {}},
      {"radius", Type::kNumber, kTr, false, 0, inf, false, {}},
      {"row_form", Type::kEnum, kAll, true, 0, 0, false, {"paper", "scaled", "ratio"}},
      {"stop", Type::kEnum, kAll, false, 0, 0, false, {"paper", "tolerance"}},
      {"paper_percent", Type::kNumber, kMap | kDapa, false, 0, inf, false, {}},
      {"objective_tolerance", Type::kNumber, kAll, false, 0, inf, true, {}},
      {"step_tolerance", Type::kNumber, kAll, false, 0, inf, true, {}},
      {"kkt_tolerance", Type::kNumber, kAll, false, 0, inf, false, {}},
      {"feasibility_tolerance", Type::kNumber, kAll, false, 0, inf, true, {}},
      {"restoration", Type::kBool, kMap | kDapa, false, 0, 0, false, {}},
      {"phase1", Type::kBool, kMap | kDapa, false, 0, 0, false, {}},
      {"max_iterations", Type::kInteger, kAll, false, 1, inf, true, {}},
      {"time_limit", Type::kNumber, kAll, false, 0, inf, false, {}},
  };
  return params;
}

const Param* FindParam(const std::string& name) {
  for (const Param& p : Params())
    if (name == p.name) return &p;
  return nullptr;
}

std::string AllParamNames() {
  std::string s;
  for (const Param& p : Params()) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

// Error helper: "source: field: message".
struct Ctx {
  std::string source;
  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    std::string s = source.empty() ? "" : source + ": ";
    throw StudyError(s + field + ": " + message);
  }
};

std::string TypeName(const json& v) {
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

void CheckKeys(const Ctx& c, const std::string& field, const json& obj,
               std::initializer_list<const char*> allowed) {
  if (!obj.is_object()) c.Fail(field, "must be an object, got " + TypeName(obj));
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const std::string& k = it.key();
    if (k == "comment" || (!k.empty() && k[0] == '_')) continue;
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      c.Fail(field.empty() ? k : field + "." + k, "unknown key (expected one of: " + list + ")");
    }
  }
}

double Number(const Ctx& c, const std::string& field, const json& v) {
  if (!v.is_number()) c.Fail(field, "must be a number, got " + TypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) c.Fail(field, "must be finite");
  return d;
}

long long Integer(const Ctx& c, const std::string& field, const json& v, long long lo) {
  if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
    c.Fail(field, "must be an integer, got " + (v.is_number() ? v.dump() : TypeName(v)));
  const long long i = v.is_number_integer() ? v.get<long long>() : static_cast<long long>(v.get<double>());
  if (v.is_number_unsigned() && v.get<unsigned long long>() > 1ull << 62) c.Fail(field, "too large");
  if (i < lo) c.Fail(field, "must be >= " + std::to_string(lo) + ", got " + std::to_string(i));
  return i;
}

std::string String(const Ctx& c, const std::string& field, const json& v) {
  if (!v.is_string()) c.Fail(field, "must be a string, got " + TypeName(v));
  return v.get<std::string>();
}

// Validates one value of parameter p; returns it normalised.
json CheckValue(const Ctx& c, const std::string& field, const Param& p, const json& v) {
  switch (p.type) {
    case Type::kBool:
      if (!v.is_boolean()) c.Fail(field, "must be true or false, got " + v.dump());
      return v;
    case Type::kEnum: {
      const std::string s = String(c, field, v);
      for (const char* ch : p.choices)
        if (s == ch) return v;
      std::string list;
      for (const char* ch : p.choices) list += (list.empty() ? "" : ", ") + std::string(ch);
      c.Fail(field, "must be one of " + list + ", got \"" + s + "\"");
    }
    case Type::kInteger:
      return Integer(c, field, v, static_cast<long long>(p.lo));
    case Type::kNumber: {
      const double d = Number(c, field, v);
      const bool lo_ok = p.lo_inclusive ? d >= p.lo : d > p.lo;
      const bool hi_ok = d < p.hi;
      if (!lo_ok || !hi_ok) {
        char range[96];
        if (p.hi >= 1e300)
          std::snprintf(range, sizeof range, "must be %s %s", p.lo_inclusive ? ">=" : ">",
                        ValueText(p.lo).c_str());
        else
          std::snprintf(range, sizeof range, "must be in %s%s, %s)", p.lo_inclusive ? "[" : "(",
                        ValueText(p.lo).c_str(), ValueText(p.hi).c_str());
        c.Fail(field, std::string(range) + ", got " + ValueText(v));
      }
      return d;
    }
    case Type::kPair: {
      if (!v.is_array() || v.size() != 2)
        c.Fail(field, "must be a pair [T, tau] of step bounds, got " + v.dump());
      const double a = Number(c, field + "[0]", v[0]);
      const double b = Number(c, field + "[1]", v[1]);
      if (a <= 0) c.Fail(field + "[0]", "must be > 0, got " + ValueText(v[0]));
      if (b <= 0) c.Fail(field + "[1]", "must be > 0, got " + ValueText(v[1]));
      return json::array({a, b});
    }
  }
  return v;
}

// A grid object: name -> value or list of values.
std::vector<GridAxis> ParseGrid(const Ctx& c, const std::string& field, const json& grid) {
  if (!grid.is_object()) c.Fail(field, "must be an object, got " + TypeName(grid));
  std::vector<GridAxis> axes;
  for (auto it = grid.begin(); it != grid.end(); ++it) {
    const std::string& name = it.key();
    if (name == "comment" || (!name.empty() && name[0] == '_')) continue;
    const Param* p = FindParam(name);
    const std::string f = field + "." + name;
    if (!p) c.Fail(f, "unknown parameter (known: " + AllParamNames() + ")");
    GridAxis axis{name, {}};
    const json& v = it.value();
    // A list of values, except that a pair parameter may be given as one pair.
    const bool list = v.is_array() && !(p->type == Type::kPair && !v.empty() && v[0].is_number());
    if (list) {
      if (v.empty()) c.Fail(f, "must list at least one value");
      for (std::size_t i = 0; i < v.size(); ++i)
        axis.values.push_back(CheckValue(c, f + "[" + std::to_string(i) + "]", *p, v[i]));
      std::set<std::string> seen;
      for (const json& x : axis.values)
        if (!seen.insert(ValueText(x)).second) c.Fail(f, "value " + ValueText(x) + " listed twice");
    } else {
      axis.values.push_back(CheckValue(c, f, *p, v));
    }
    axes.push_back(std::move(axis));
  }
  return axes;
}

std::string Stem(const std::string& file) { return std::filesystem::path(file).stem().string(); }

std::string Resolve(const std::filesystem::path& base, const std::string& file) {
  std::filesystem::path p(file);
  if (p.is_relative() && !base.empty()) p = base / p;
  return p.lexically_normal().string();
}

void ParseProblem(const Ctx& c, const std::string& field, const json& v,
                  const std::filesystem::path& base, std::vector<ProblemSpec>& out) {
  json obj = v;
  if (v.is_string()) {
    if (v.get<std::string>() != "paper")
      c.Fail(field, "a problem given as a string must be \"paper\"; use {\"path\": FILE}, "
                    "{\"nl\": FILE}, {\"plugin\": LIB} or {\"generate\": {...}}");
    obj = json{{"paper", json::object()}};
  }
  CheckKeys(c, field, obj, {"paper", "path", "generate", "nl", "plugin", "args", "name",
                            "reference", "thread_safe"});
  int kinds = 0;
  for (const char* k : {"paper", "path", "generate", "nl", "plugin"}) kinds += obj.contains(k);
  if (kinds != 1)
    c.Fail(field, "needs exactly one of \"paper\", \"path\", \"generate\", \"nl\", \"plugin\"");
  std::optional<double> reference;
  if (obj.contains("reference")) reference = Number(c, field + ".reference", obj["reference"]);
  std::string name;
  if (obj.contains("name")) {
    name = String(c, field + ".name", obj["name"]);
    if (name.empty() || name.find_first_of("|\n") != std::string::npos)
      c.Fail(field + ".name", "must be non-empty, without '|' or newlines");
  }
  if (obj.contains("args") && !obj.contains("plugin")) c.Fail(field + ".args", "only for \"plugin\"");
  if (obj.contains("thread_safe") && !obj.contains("plugin"))
    c.Fail(field + ".thread_safe", "only for \"plugin\"");

  ProblemSpec p;
  p.reference = reference;
  if (obj.contains("paper")) {
    const json& pp = obj["paper"];
    if (pp.is_boolean() && pp.get<bool>()) {
      p.file = PaperExampleFile();
    } else {
      CheckKeys(c, field + ".paper", pp, {"file"});
      p.file = pp.contains("file") ? Resolve(base, String(c, field + ".paper.file", pp["file"]))
                                   : PaperExampleFile();
    }
    p.kind = ProblemKind::kPaper;
    p.id = name.empty() ? "paper" : name;
    out.push_back(p);
  } else if (obj.contains("path") || obj.contains("nl")) {
    const bool nl = obj.contains("nl");
    const char* key = nl ? "nl" : "path";
    p.kind = nl ? ProblemKind::kNl : ProblemKind::kPathFile;
    p.file = Resolve(base, String(c, field + "." + key, obj[key]));
    if (p.file.empty()) c.Fail(field + "." + key, "empty file name");
    p.serial = nl;
    p.id = name.empty() ? Stem(p.file) : name;
    out.push_back(p);
  } else if (obj.contains("plugin")) {
    p.kind = ProblemKind::kPlugin;
    p.file = Resolve(base, String(c, field + ".plugin", obj["plugin"]));
    if (obj.contains("args")) {
      const json& a = obj["args"];
      if (a.is_string()) {
        p.args = slp::SplitPluginArgs(a.get<std::string>());
      } else if (a.is_array()) {
        for (std::size_t i = 0; i < a.size(); ++i)
          p.args.push_back(String(c, field + ".args[" + std::to_string(i) + "]", a[i]));
      } else {
        c.Fail(field + ".args", "must be a string or an array of strings");
      }
    }
    bool thread_safe = false;
    if (obj.contains("thread_safe")) {
      if (!obj["thread_safe"].is_boolean()) c.Fail(field + ".thread_safe", "must be true or false");
      thread_safe = obj["thread_safe"].get<bool>();
    }
    p.serial = !thread_safe;
    p.id = name.empty() ? Stem(p.file) : name;
    out.push_back(p);
  } else {
    const std::string f = field + ".generate";
    const json& g = obj["generate"];
    CheckKeys(c, f, g, {"segments", "count", "seed"});
    if (!g.contains("segments")) c.Fail(f, "needs \"segments\" (a number or [min, max])");
    long long lo, hi;
    const json& s = g["segments"];
    if (s.is_array()) {
      if (s.size() != 2) c.Fail(f + ".segments", "must be a number or [min, max]");
      lo = Integer(c, f + ".segments[0]", s[0], 1);
      hi = Integer(c, f + ".segments[1]", s[1], 1);
      if (hi < lo) c.Fail(f + ".segments", "max must be >= min");
    } else {
      lo = hi = Integer(c, f + ".segments", s, 1);
    }
    if (hi > 1000000) c.Fail(f + ".segments", "at most 1000000 segments");
    const long long count = g.contains("count") ? Integer(c, f + ".count", g["count"], 1) : 1;
    if (count > 100000) c.Fail(f + ".count", "at most 100000 paths");
    const long long seed = g.contains("seed") ? Integer(c, f + ".seed", g["seed"], 0) : 1;
    if (!name.empty() && count > 1) c.Fail(field + ".name", "not allowed with count > 1");
    for (long long k = 0; k < count; ++k) {
      ProblemSpec q = p;
      q.kind = ProblemKind::kGenerated;
      // Sizes spread evenly over [lo, hi], rounded to nearest.
      q.segments = static_cast<int>(
          count == 1 ? lo : lo + ((hi - lo) * k * 2 + (count - 1)) / (2 * (count - 1)));
      q.seed = static_cast<std::uint64_t>(seed + k);
      q.id = !name.empty() ? name
                           : "gen-m" + std::to_string(q.segments) + "-s" + std::to_string(q.seed);
      out.push_back(q);
    }
  }
}

void ParseStart(const Ctx& c, const std::string& field, const json& v, std::vector<StartSpec>& out) {
  if (v.is_string()) {
    if (v.get<std::string>() != "given") c.Fail(field, "a start given as a string must be \"given\"");
    out.push_back({StartSpec::Kind::kGiven, 0, 0, 1, "given"});
    return;
  }
  CheckKeys(c, field, v, {"given", "random", "scaled"});
  if (v.size() != 1) c.Fail(field, "needs exactly one of \"given\", \"random\", \"scaled\"");
  if (v.contains("given")) {
    out.push_back({StartSpec::Kind::kGiven, 0, 0, 1, "given"});
  } else if (v.contains("random")) {
    const std::string f = field + ".random";
    const json& r = v["random"];
    CheckKeys(c, f, r, {"seed", "count", "spread"});
    const long long seed = r.contains("seed") ? Integer(c, f + ".seed", r["seed"], 0) : 1;
    const long long count = r.contains("count") ? Integer(c, f + ".count", r["count"], 1) : 1;
    const double spread = r.contains("spread") ? Number(c, f + ".spread", r["spread"]) : 0.5;
    if (spread < 0) c.Fail(f + ".spread", "must be >= 0");
    if (count > 100000) c.Fail(f + ".count", "at most 100000");
    for (long long k = 0; k < count; ++k) {
      StartSpec s{StartSpec::Kind::kRandom, static_cast<std::uint64_t>(seed + k), spread, 1, ""};
      s.id = "random(seed=" + std::to_string(s.seed) + ",spread=" + ValueText(spread) + ")";
      out.push_back(s);
    }
  } else {
    const std::string f = field + ".scaled";
    const json& s = v["scaled"];
    std::vector<double> factors;
    if (s.is_array()) {
      if (s.empty()) c.Fail(f, "must list at least one factor");
      for (std::size_t i = 0; i < s.size(); ++i)
        factors.push_back(Number(c, f + "[" + std::to_string(i) + "]", s[i]));
    } else {
      factors.push_back(Number(c, f, s));
    }
    for (double x : factors) {
      if (x <= 0) c.Fail(f, "factors must be > 0, got " + ValueText(x));
      out.push_back({StartSpec::Kind::kScaled, 0, 0, x, "scaled(" + ValueText(x) + ")"});
    }
  }
}

}  // namespace

const std::vector<std::string>& ParameterNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const Param& p : Params()) v.push_back(p.name);
    return v;
  }();
  return names;
}

Study ParseStudy(const json& doc, const std::filesystem::path& base_dir, const std::string& source) {
  const Ctx c{source};
  if (!doc.is_object()) c.Fail("(top level)", "a study must be a JSON object, got " + TypeName(doc));
  CheckKeys(c, "", doc, {"name", "problems", "algorithms", "grid", "starts", "output"});
  Study s;
  if (doc.contains("name")) {
    s.name = String(c, "name", doc["name"]);
    if (s.name.empty()) c.Fail("name", "must not be empty");
  }
  if (doc.contains("output")) s.output = Resolve(base_dir, String(c, "output", doc["output"]));

  if (!doc.contains("problems")) c.Fail("problems", "missing (list the problems to solve)");
  const json& problems = doc["problems"];
  if (!problems.is_array() || problems.empty()) c.Fail("problems", "must be a non-empty array");
  for (std::size_t i = 0; i < problems.size(); ++i)
    ParseProblem(c, "problems[" + std::to_string(i) + "]", problems[i], base_dir, s.problems);
  std::set<std::string> ids;
  for (const ProblemSpec& p : s.problems)
    if (!ids.insert(p.id).second)
      c.Fail("problems", "two problems are named \"" + p.id + "\"; give one a \"name\"");

  std::vector<GridAxis> global;
  if (doc.contains("grid")) global = ParseGrid(c, "grid", doc["grid"]);

  if (!doc.contains("algorithms")) c.Fail("algorithms", "missing (map, dapa, trust-region)");
  const json& algs = doc["algorithms"];
  if (!algs.is_array() || algs.empty()) c.Fail("algorithms", "must be a non-empty array");
  std::set<std::string> seen_algs;
  for (std::size_t i = 0; i < algs.size(); ++i) {
    const std::string f = "algorithms[" + std::to_string(i) + "]";
    const json& a = algs[i];
    AlgorithmSpec spec;
    std::vector<GridAxis> own;
    std::string label;
    if (a.is_string()) {
      label = a.get<std::string>();
    } else {
      CheckKeys(c, f, a, {"name", "grid", "tag"});
      if (!a.contains("name")) c.Fail(f, "needs \"name\" (map, dapa, trust-region)");
      label = String(c, f + ".name", a["name"]);
      if (a.contains("tag")) {
        spec.tag = String(c, f + ".tag", a["tag"]);
        if (spec.tag.empty() || spec.tag.find_first_of("|#;,:=\n") != std::string::npos)
          c.Fail(f + ".tag", "must be non-empty, without | # ; , : = or newlines");
      }
      if (a.contains("grid")) own = ParseGrid(c, f + ".grid", a["grid"]);
    }
    try {
      spec.algorithm = ParseAlgorithmName(label);
    } catch (const StudyError& e) {
      c.Fail(a.is_string() ? f : f + ".name", e.what());
    }
    for (const GridAxis& axis : own)
      if (!(FindParam(axis.name)->algorithms & Bit(spec.algorithm)))
        c.Fail(f + ".grid." + axis.name,
               std::string("does not apply to ") + slp::ToString(spec.algorithm));
    // Canonical order; the algorithm's own axes override the global ones.
    for (const Param& p : Params()) {
      if (!(p.algorithms & Bit(spec.algorithm))) continue;
      const GridAxis* pick = nullptr;
      for (const GridAxis& g : own) if (g.name == p.name) pick = &g;
      if (!pick) for (const GridAxis& g : global) if (g.name == p.name) pick = &g;
      if (pick) spec.grid.push_back(*pick);
    }
    s.algorithms.push_back(std::move(spec));
  }
  // A global grid parameter that applies to no listed algorithm is a typo.
  for (const GridAxis& g : global) {
    bool used = false;
    for (const AlgorithmSpec& a : s.algorithms) used = used || (FindParam(g.name)->algorithms & Bit(a.algorithm));
    if (!used) c.Fail("grid." + g.name, "applies to none of the listed algorithms");
  }

  if (doc.contains("starts")) {
    const json& st = doc["starts"];
    if (!st.is_array() || st.empty()) c.Fail("starts", "must be a non-empty array");
    for (std::size_t i = 0; i < st.size(); ++i) ParseStart(c, "starts[" + std::to_string(i) + "]", st[i], s.starts);
  } else {
    s.starts.push_back({StartSpec::Kind::kGiven, 0, 0, 1, "given"});
  }
  std::set<std::string> start_ids;
  for (const StartSpec& st : s.starts)
    if (!start_ids.insert(st.id).second) c.Fail("starts", "start " + st.id + " listed twice");
  return s;
}

Study ReadStudyFile(const std::string& filename) {
  std::ifstream in(filename);
  if (!in) throw StudyError(filename + ": cannot open study file");
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw StudyError(filename + ": not valid JSON (" + e.what() + ")");
  }
  return ParseStudy(doc, std::filesystem::path(filename).parent_path(), filename);
}

std::vector<Run> ExpandRuns(const Study& study, std::vector<std::string>* notes) {
  std::vector<Run> runs;
  std::set<std::string> notes_seen;
  for (std::size_t pi = 0; pi < study.problems.size(); ++pi) {
    const ProblemSpec& problem = study.problems[pi];
    for (const AlgorithmSpec& alg : study.algorithms) {
      std::vector<const GridAxis*> axes;
      for (const GridAxis& g : alg.grid) {
        if (FindParam(g.name)->path_only && !problem.is_path()) {
          const std::string note = "note: " + g.name + " applies to path problems only; ignored for " +
                                   problem.id;
          if (notes && notes_seen.insert(note).second) notes->push_back(note);
          continue;
        }
        axes.push_back(&g);
      }
      std::vector<std::size_t> at(axes.size(), 0);
      std::set<std::string> keys_here;
      while (true) {
        Run r;
        r.problem = pi;
        r.algorithm = alg.algorithm;
        std::string settings_text, label;
        for (std::size_t a = 0; a < axes.size(); ++a) {
          const json& v = axes[a]->values[at[a]];
          r.settings.push_back({axes[a]->name, v});
          const std::string item = axes[a]->name + "=" + ValueText(v);
          settings_text += (settings_text.empty() ? "" : ";") + item;
          if (axes[a]->values.size() > 1) label += (label.empty() ? "" : ",") + item;
        }
        r.tag = alg.tag;
        r.label = alg.tag.empty() ? (label.empty() ? "default" : label)
                                  : alg.tag + (label.empty() ? "" : ":" + label);
        for (const StartSpec& st : study.starts) {
          Run rr = r;
          rr.start = st;
          rr.key = problem.id + "|" + slp::ToString(alg.algorithm) + (alg.tag.empty() ? "" : "#" + alg.tag) + "|" +
                   settings_text + "|" + st.id;
          if (!keys_here.insert(rr.key).second) continue;
          rr.index = runs.size();
          runs.push_back(std::move(rr));
        }
        // Next combination, last axis fastest.
        std::size_t a = axes.size();
        while (a > 0) {
          --a;
          if (++at[a] < axes[a]->values.size()) break;
          at[a] = 0;
          if (a == 0) { a = axes.size() + 1; break; }
        }
        if (axes.empty() || a == axes.size() + 1) break;
      }
    }
  }
  // Two algorithm entries of the same name may produce the same key.
  std::set<std::string> all;
  std::vector<Run> unique;
  for (Run& r : runs)
    if (all.insert(r.key).second) {
      r.index = unique.size();
      unique.push_back(std::move(r));
    }
  return unique;
}

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&] { return StudyError("--shard: expected i/n with 0 <= i < n, got \"" + text + "\""); };
  if (slash == std::string::npos) throw bad();
  Shard s;
  const char* b = text.data();
  const char* e = text.data() + text.size();
  auto r1 = std::from_chars(b, b + slash, s.index);
  auto r2 = std::from_chars(b + slash + 1, e, s.count);
  if (r1.ec != std::errc() || r1.ptr != b + slash || r2.ec != std::errc() || r2.ptr != e) throw bad();
  if (s.count < 1 || s.index < 0 || s.index >= s.count) throw bad();
  return s;
}

std::vector<Run> SelectShard(const std::vector<Run>& runs, Shard shard) {
  std::vector<Run> out;
  for (const Run& r : runs)
    if (r.index % static_cast<std::size_t>(shard.count) == static_cast<std::size_t>(shard.index))
      out.push_back(r);
  return out;
}

// ---- instances -----------------------------------------------------------

namespace {

// Forwards everything to `inner` except the start point.
class StartedProblem final : public slp::Problem {
 public:
  StartedProblem(const slp::Problem& inner, std::vector<double> x0) : inner_(inner), x0_(std::move(x0)) {}
  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void variable_bounds(std::span<double> l, std::span<double> u) const override { inner_.variable_bounds(l, u); }
  void constraint_bounds(std::span<double> l, std::span<double> u) const override { inner_.constraint_bounds(l, u); }
  bool start_point(std::span<double> x) const override {
    std::copy(x0_.begin(), x0_.end(), x.begin());
    return true;
  }
  bool constraint_is_linear(int row) const override { return inner_.constraint_is_linear(row); }
  bool objective_is_linear() const override { return inner_.objective_is_linear(); }
  slp::EvalStatus objective(std::span<const double> x, double& f) const override { return inner_.objective(x, f); }
  slp::EvalStatus objective_gradient(std::span<const double> x, std::span<double> g) const override {
    return inner_.objective_gradient(x, g);
  }
  slp::EvalStatus constraints(std::span<const double> x, std::span<double> g) const override {
    return inner_.constraints(x, g);
  }
  slp::SparsityPattern jacobian_structure() const override { return inner_.jacobian_structure(); }
  slp::EvalStatus jacobian_values(std::span<const double> x, std::span<double> v) const override {
    return inner_.jacobian_values(x, v);
  }
  slp::EvalStatus constraints_of_rows(std::span<const double> x, std::span<const int> rows,
                                      std::span<double> g) const override {
    return inner_.constraints_of_rows(x, rows, g);
  }
  slp::EvalStatus jacobian_values_of_rows(std::span<const double> x, std::span<const int> rows,
                                          std::span<double> v) const override {
    return inner_.jacobian_values_of_rows(x, rows, v);
  }
  bool lower_bound_is_open(int j) const override { return inner_.lower_bound_is_open(j); }
  bool reset(std::span<double> x) const override { return inner_.reset(x); }
  bool leave_local_minimum(std::span<double> x) const override {
    return inner_.leave_local_minimum(x);
  }
  std::string name() const override { return inner_.name(); }
  std::string variable_name(int j) const override { return inner_.variable_name(j); }
  std::string constraint_name(int i) const override { return inner_.constraint_name(i); }

 private:
  const slp::Problem& inner_;
  std::vector<double> x0_;
};

const json* Get(const std::vector<Setting>& s, const char* name) {
  for (const Setting& x : s)
    if (x.name == name) return &x.value;
  return nullptr;
}

// Overrides that are not part of PlanSettings (and all of them for
// non-path problems).
void ApplyOverrides(const std::vector<Setting>& s, slp::SolverOptions& o) {
  if (auto v = Get(s, "reset")) {
    o.use_reset = v->get<bool>();
    o.trust_region.use_reset = o.use_reset && o.algorithm == Algorithm::kTrustRegion;
  }
  if (auto v = Get(s, "lambda")) o.dapa.contraction_factor = v->get<double>();
  if (auto v = Get(s, "max_contractions")) o.dapa.max_contractions = v->get<int>();
  if (auto v = Get(s, "halving"))
    o.map.halving = v->get<std::string>() == "all-variables" ? slp::HalvingPolicy::kAllVariables
                                                             : slp::HalvingPolicy::kViolatedRows;
  if (auto v = Get(s, "shrink_factor")) o.map.shrink_factor = v->get<double>();
  if (auto v = Get(s, "radius")) o.trust_region.initial_radius = v->get<double>();
  if (auto v = Get(s, "stop"))
    o.termination.rule = v->get<std::string>() == "paper" ? slp::StopRule::kPaper : slp::StopRule::kTolerance;
  if (auto v = Get(s, "paper_percent")) o.termination.paper_percent = v->get<double>();
  if (auto v = Get(s, "objective_tolerance")) o.termination.objective_tolerance = v->get<double>();
  if (auto v = Get(s, "step_tolerance")) o.termination.step_tolerance = v->get<double>();
  if (auto v = Get(s, "kkt_tolerance")) o.termination.kkt_tolerance = v->get<double>();
  if (auto v = Get(s, "feasibility_tolerance")) o.feasibility.absolute = v->get<double>();
  if (auto v = Get(s, "restoration")) o.restoration = v->get<bool>();
  if (auto v = Get(s, "phase1")) o.phase1 = v->get<bool>();
  if (auto v = Get(s, "max_iterations")) o.termination.max_iterations = v->get<int>();
  if (auto v = Get(s, "time_limit")) o.termination.time_limit = v->get<double>();
}

constexpr double kDefaultTimeLimit = 60.0;

}  // namespace

std::vector<double> StartPoint(const slp::Problem& problem, const StartSpec& start) {
  const int n = problem.num_variables();
  std::vector<double> lo(n), hi(n), x(n, 0.0);
  problem.variable_bounds(lo, hi);
  if (!problem.start_point(x)) std::fill(x.begin(), x.end(), 0.0);
  auto project = [&] {
    for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], lo[j], std::max(lo[j], hi[j]));
  };
  project();  // The engine's rule for a problem without a start point.
  if (start.kind == StartSpec::Kind::kScaled) {
    for (double& v : x) v *= start.scale;
  } else if (start.kind == StartSpec::Kind::kRandom) {
    std::mt19937_64 gen(start.seed);
    for (double& v : x) {
      const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;  // [0, 1)
      v += start.spread * std::max(1.0, std::abs(v)) * (2.0 * u - 1.0);
    }
  }
  project();
  return x;
}

Instance MakeInstance(const Study& study, const Run& run) {
  const ProblemSpec& spec = study.problems.at(run.problem);
  Instance inst;
  if (spec.is_path()) {
    slp::path::PathSpec path = spec.kind == ProblemKind::kGenerated
                                   ? slp::path::GenerateRandomPath(spec.segments, spec.seed)
                                   : slp::path::ReadPathFile(spec.file);
    pathplan::PlanSettings ps;
    ps.algorithm = run.algorithm;
    ps.time_limit = kDefaultTimeLimit;
    if (auto v = Get(run.settings, "reset")) ps.reset = v->get<bool>();
    if (auto v = Get(run.settings, "lambda")) ps.lambda = v->get<double>();
    if (auto v = Get(run.settings, "step_bound")) ps.step_bound_T = ps.step_bound_tau = v->get<double>();
    if (auto v = Get(run.settings, "step_bounds")) {
      ps.step_bound_T = (*v)[0].get<double>();
      ps.step_bound_tau = (*v)[1].get<double>();
    }
    if (auto v = Get(run.settings, "stop"))
      ps.stop = v->get<std::string>() == "paper" ? slp::StopRule::kPaper : slp::StopRule::kTolerance;
    if (auto v = Get(run.settings, "row_form"))
      {
      const std::string f = v->get<std::string>();
      ps.row_form = f == "paper"    ? slp::path::RowForm::kPaper
                    : f == "scaled" ? slp::path::RowForm::kScaled
                                    : slp::path::RowForm::kRatio;
    }
    if (auto v = Get(run.settings, "restoration")) ps.restoration = v->get<bool>();
    if (auto v = Get(run.settings, "max_iterations")) ps.max_iterations = v->get<int>();
    if (auto v = Get(run.settings, "time_limit")) ps.time_limit = v->get<double>();
    struct Owned {
      slp::path::PathProblem problem;
      StartedProblem started;
      Owned(slp::path::PathSpec s, slp::path::RowForm f, const StartSpec& st)
          : problem(std::move(s), f), started(problem, StartPoint(problem, st)) {}
    };
    auto owned = std::make_shared<Owned>(std::move(path), pathplan::RowFormOf(ps), run.start);
    inst.options = pathplan::MakeOptions(owned->problem, ps);
    ApplyOverrides(run.settings, inst.options);
    inst.problem = &owned->started;
    const slp::path::PathProblem* pp = &owned->problem;
    inst.relative_violation = [pp](std::span<const double> x) { return pp->MaxRelativeViolation(x); };
    inst.owner = owned;
  } else {
    struct Owned {
      std::unique_ptr<slp::nl::NlProblem> nl;
      slp::LoadedPlugin plugin;
      std::unique_ptr<StartedProblem> started;
    };
    auto owned = std::make_shared<Owned>();
    const slp::Problem* base = nullptr;
    if (spec.kind == ProblemKind::kNl) {
      owned->nl = std::make_unique<slp::nl::NlProblem>(spec.file);
      base = owned->nl.get();
    } else {
      owned->plugin = slp::LoadPlugin(spec.file, spec.args);
      base = &owned->plugin.problem();
    }
    owned->started = std::make_unique<StartedProblem>(*base, StartPoint(*base, run.start));
    inst.problem = owned->started.get();
    inst.options.algorithm = run.algorithm;
    inst.options.termination.time_limit = kDefaultTimeLimit;
    ApplyOverrides(run.settings, inst.options);
    inst.owner = owned;
  }
  inst.n = inst.problem->num_variables();
  inst.m = inst.problem->num_constraints();
  return inst;
}

// ---- command line flags ----------------------------------------------------

namespace {

json ParseFlagValue(const std::string& text) {
  if (text == "true") return true;
  if (text == "false") return false;
  if (const auto colon = text.find(':'); colon != std::string::npos) {
    json pair = json::array();
    for (const std::string& part : {text.substr(0, colon), text.substr(colon + 1)}) pair.push_back(ParseFlagValue(part));
    return pair;
  }
  double d;
  auto r = std::from_chars(text.data(), text.data() + text.size(), d);
  if (r.ec == std::errc() && r.ptr == text.data() + text.size()) {
    long long i;
    auto ri = std::from_chars(text.data(), text.data() + text.size(), i);
    if (ri.ec == std::errc() && ri.ptr == text.data() + text.size()) return i;
    return d;
  }
  return text;
}

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (true) {
    const auto e = s.find(sep, b);
    out.push_back(s.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return out;
}

}  // namespace

json StudyFromFlags(const std::string& name, const std::vector<std::string>& problems,
                    const std::vector<std::string>& algorithms, const std::vector<std::string>& settings,
                    const std::vector<std::string>& starts) {
  json doc;
  doc["name"] = name.empty() ? "study" : name;
  json ps = json::array();
  for (const std::string& p : problems) {
    const auto colon = p.find(':');
    const std::string kind = p.substr(0, colon);
    const std::string rest = colon == std::string::npos ? "" : p.substr(colon + 1);
    if (kind == "paper" && rest.empty()) {
      ps.push_back("paper");
    } else if ((kind == "path" || kind == "nl") && !rest.empty()) {
      ps.push_back({{kind, rest}});
    } else if (kind == "plugin" && !rest.empty()) {
      const auto space = rest.find(' ');
      json q{{"plugin", rest.substr(0, space)}};
      if (space != std::string::npos) q["args"] = rest.substr(space + 1);
      ps.push_back(q);
    } else if (kind == "generate" && !rest.empty()) {
      const auto parts = Split(rest, ':');
      json g;
      const auto dash = parts[0].find('-');
      if (dash == std::string::npos) g["segments"] = ParseFlagValue(parts[0]);
      else g["segments"] = {ParseFlagValue(parts[0].substr(0, dash)), ParseFlagValue(parts[0].substr(dash + 1))};
      if (parts.size() > 1) g["count"] = ParseFlagValue(parts[1]);
      if (parts.size() > 2) g["seed"] = ParseFlagValue(parts[2]);
      if (parts.size() > 3) throw StudyError("--problem " + p + ": expected generate:LO-HI:COUNT:SEED");
      ps.push_back({{"generate", g}});
    } else {
      throw StudyError("--problem " + p +
                       ": expected paper, path:FILE, nl:FILE, plugin:LIB [ARGS] or generate:LO-HI:COUNT:SEED");
    }
  }
  doc["problems"] = ps;
  doc["algorithms"] = algorithms;
  json grid = json::object();
  for (const std::string& s : settings) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) throw StudyError("--set " + s + ": expected NAME=VALUE[,VALUE...]");
    json values = json::array();
    for (const std::string& v : Split(s.substr(eq + 1), ',')) values.push_back(ParseFlagValue(v));
    grid[s.substr(0, eq)] = values.size() == 1 ? values[0] : values;
  }
  if (!grid.empty()) doc["grid"] = grid;
  if (!starts.empty()) {
    json st = json::array();
    for (const std::string& s : starts) {
      const auto parts = Split(s, ':');
      if (parts[0] == "given" && parts.size() == 1) {
        st.push_back("given");
      } else if (parts[0] == "random" && parts.size() >= 2 && parts.size() <= 4) {
        json r{{"seed", ParseFlagValue(parts[1])}};
        if (parts.size() > 2) r["count"] = ParseFlagValue(parts[2]);
        if (parts.size() > 3) r["spread"] = ParseFlagValue(parts[3]);
        st.push_back({{"random", r}});
      } else if (parts[0] == "scaled" && parts.size() == 2) {
        st.push_back({{"scaled", ParseFlagValue(parts[1])}});
      } else {
        throw StudyError("--start " + s + ": expected given, random:SEED[:COUNT[:SPREAD]] or scaled:F");
      }
    }
    doc["starts"] = st;
  }
  return doc;
}

}  // namespace study
