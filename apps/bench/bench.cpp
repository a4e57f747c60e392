// bench.cpp — the pathplan-bench driver (see bench.h).
#include "bench.h"

#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <limits>

#include "plan.h"
#include "slp/path/generator.h"
#include "slp/path/path_io.h"
#ifdef SLP_BENCH_HAVE_IPOPT
#include "ipopt_path.h"
#endif

namespace pathbench {

const char* ToString(SolverKind kind) {
  switch (kind) {
    case SolverKind::kTrustRegion: return "trust-region";
    case SolverKind::kMap: return "map";
    case SolverKind::kDapa: return "dapa";
    case SolverKind::kIpopt: return "ipopt";
  }
  return "?";
}

SolverKind ParseSolver(const std::string& name) {
  if (name == "trust-region" || name == "tr") return SolverKind::kTrustRegion;
  if (name == "map") return SolverKind::kMap;
  if (name == "dapa") return SolverKind::kDapa;
  if (name == "ipopt") return SolverKind::kIpopt;
  throw std::invalid_argument("unknown solver '" + name + "' (trust-region, map, dapa, ipopt)");
}

bool IpoptAvailable() {
#ifdef SLP_BENCH_HAVE_IPOPT
  return true;
#else
  return false;
#endif
}

std::string Instance::Label() const {
  if (!file.empty()) {
    const auto slash = file.find_last_of('/');
    return slash == std::string::npos ? file : file.substr(slash + 1);
  }
  return std::to_string(segments);
}

slp::path::PathSpec Instance::Make() const {
  if (!file.empty()) return slp::path::ReadPathFile(file);
  return slp::path::GenerateRandomPath(segments, seed);
}

Measurement SolveInProcess(const slp::path::PathSpec& spec, SolverKind kind,
                           const SolveSettings& settings) {
  if (kind == SolverKind::kIpopt) {
#ifdef SLP_BENCH_HAVE_IPOPT
    return SolveWithIpopt(spec, settings).measurement;
#else
    Measurement m;
    m.status = "ipopt not built";
    return m;
#endif
  }
  pathplan::PlanSettings plan;  // pathplan solve's defaults
  if (kind == SolverKind::kMap) plan.algorithm = slp::Algorithm::kMap;
  if (kind == SolverKind::kDapa) plan.algorithm = slp::Algorithm::kDapa;
  plan.time_limit = settings.time_limit;
  plan.max_iterations = settings.max_iterations;
  const auto t0 = std::chrono::steady_clock::now();
  const pathplan::PlanOutcome outcome = pathplan::Plan(spec, plan);
  Measurement m;
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.ok = true;
  m.status = slp::ToString(outcome.result.status);
  m.et = outcome.total_time;
  m.relative_violation = outcome.relative_violation;
  m.iterations = outcome.result.iterations;
  m.lp_solves = outcome.result.lp_solves;
  m.lp_seconds = outcome.result.lp_seconds;
  m.evaluation_seconds = outcome.result.evaluation_seconds;
  m.kkt_seconds = outcome.result.kkt_seconds;
  return m;
}

namespace {

// Peak resident set (VmHWM) of this process in kB, -1 if unknown.
long PeakResidentKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return -1;
}

// What a child sends back: fixed size, no pointers.
struct Wire {
  int ok;
  char status[64];
  double et, relative_violation;
  int iterations, lp_solves;
  double seconds, lp_seconds, evaluation_seconds, kkt_seconds;
  long peak_kb;
};

bool WriteAll(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t w = ::write(fd, p, size);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    size -= static_cast<std::size_t>(w);
  }
  return true;
}

bool ReadAll(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t r = ::read(fd, p, size);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    size -= static_cast<std::size_t>(r);
  }
  return true;
}

Measurement MeasureForked(const Instance& instance, SolverKind kind,
                          const SolveSettings& settings) {
  int fds[2];
  Measurement failed;
  if (::pipe(fds) != 0) {
    failed.status = "pipe failed";
    return failed;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    failed.status = "fork failed";
    return failed;
  }
  if (pid == 0) {
    ::close(fds[0]);
    Wire w{};
    try {
      const slp::path::PathSpec spec = instance.Make();
      const Measurement m = SolveInProcess(spec, kind, settings);
      w.ok = m.ok ? 1 : 0;
      std::snprintf(w.status, sizeof w.status, "%s", m.status.c_str());
      w.et = m.et;
      w.relative_violation = m.relative_violation;
      w.iterations = m.iterations;
      w.lp_solves = m.lp_solves;
      w.seconds = m.seconds;
      w.lp_seconds = m.lp_seconds;
      w.evaluation_seconds = m.evaluation_seconds;
      w.kkt_seconds = m.kkt_seconds;
    } catch (const std::exception& e) {
      w.ok = 0;
      std::snprintf(w.status, sizeof w.status, "exception: %s", e.what());
    }
    w.peak_kb = PeakResidentKb();
    const bool sent = WriteAll(fds[1], &w, sizeof w);
    ::close(fds[1]);
    ::_exit(sent ? 0 : 1);
  }
  ::close(fds[1]);
  Wire w{};
  const bool got = ReadAll(fds[0], &w, sizeof w);
  ::close(fds[0]);
  int wstatus = 0;
  while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
  }
  if (!got) {
    failed.status = WIFSIGNALED(wstatus)
                        ? "child killed by signal " + std::to_string(WTERMSIG(wstatus))
                        : "child sent no result";
    return failed;
  }
  Measurement m;
  m.ok = w.ok != 0;
  m.status = w.status;
  m.et = w.et;
  m.relative_violation = w.relative_violation;
  m.iterations = w.iterations;
  m.lp_solves = w.lp_solves;
  m.seconds = w.seconds;
  m.lp_seconds = w.lp_seconds;
  m.evaluation_seconds = w.evaluation_seconds;
  m.kkt_seconds = w.kkt_seconds;
  m.peak_kb = w.peak_kb;
  return m;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

Measurement Measure(const Instance& instance, SolverKind kind, const SolveSettings& settings,
                    Isolation isolation) {
  if (isolation == Isolation::kFork) return MeasureForked(instance, kind, settings);
  return SolveInProcess(instance.Make(), kind, settings);
}

std::vector<BenchRow> RunBenchmark(const BenchConfig& config, std::ostream* progress) {
  std::vector<BenchRow> rows;
  for (const Instance& instance : config.instances) {
    const std::size_t group_begin = rows.size();
    for (SolverKind kind : config.solvers) {
      if (kind == SolverKind::kIpopt &&
          (!IpoptAvailable() ||
           (instance.file.empty() && instance.segments > config.ipopt_max_segments)))
        continue;
      const int repeat = kind == SolverKind::kIpopt && config.ipopt_repeat > 0
                             ? config.ipopt_repeat
                             : std::max(1, config.repeat);
      BenchRow row;
      row.instance = instance;
      row.solver = kind;
      std::vector<double> lp_share, eval_share, kkt_share;
      for (int r = 0; r < repeat; ++r) {
        Measurement m = Measure(instance, kind, config.settings, config.isolation);
        if (progress != nullptr) {
          *progress << "  M=" << instance.Label() << " seed=" << instance.seed << " "
                    << ToString(kind) << " run " << (r + 1) << "/" << repeat << ": "
                    << m.status << " ET=" << std::setprecision(12) << m.et
                    << std::setprecision(4) << " " << m.seconds << " s";
          if (m.peak_kb >= 0) *progress << " " << m.peak_kb / 1024 << " MB";
          *progress << std::endl;
        }
        row.seconds.push_back(m.seconds);
        if (m.lp_seconds >= 0) lp_share.push_back(m.lp_seconds);
        if (m.evaluation_seconds >= 0) eval_share.push_back(m.evaluation_seconds);
        if (m.kkt_seconds >= 0) kkt_share.push_back(m.kkt_seconds);
        const long peak = std::max(row.median.peak_kb, m.peak_kb);
        if (r == 0) row.median = m;
        row.median.peak_kb = peak;
        if (!m.ok) break;
      }
      row.median.seconds = Median(row.seconds);
      if (!lp_share.empty()) row.median.lp_seconds = Median(lp_share);
      if (!eval_share.empty()) row.median.evaluation_seconds = Median(eval_share);
      if (!kkt_share.empty()) row.median.kkt_seconds = Median(kkt_share);
      rows.push_back(std::move(row));
    }
    // Gaps to the best ET of a (relatively) feasible point in the group and
    // time ratios to Ipopt.
    double best = std::numeric_limits<double>::infinity();
    double ipopt_seconds = 0.0;
    for (std::size_t k = group_begin; k < rows.size(); ++k) {
      const Measurement& m = rows[k].median;
      if (m.ok && m.relative_violation <= 1e-6 && m.et < best) best = m.et;
      if (rows[k].solver == SolverKind::kIpopt && m.ok) ipopt_seconds = m.seconds;
    }
    for (std::size_t k = group_begin; k < rows.size(); ++k) {
      const Measurement& m = rows[k].median;
      rows[k].gap_to_best = std::isfinite(best) ? (m.et - best) / best : std::nan("");
      rows[k].ratio_to_ipopt = ipopt_seconds > 0.0 && m.seconds > 0.0 ? ipopt_seconds / m.seconds : 0.0;
    }
  }
  return rows;
}

void PrintTable(const std::vector<BenchRow>& rows, std::ostream& out, bool markdown) {
  const std::vector<std::string> head = {"M",    "seed",   "solver", "status", "ET [s]",
                                         "gap",  "rel.viol", "iters", "LPs",   "wall [s]",
                                         "LP %", "eval %", "KKT %", "rest %", "peak MB",
                                         "Ipopt/ours"};
  std::vector<std::vector<std::string>> cells;
  const auto fixed = [](double v, int digits) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(digits) << v;
    return s.str();
  };
  const auto sci = [](double v) {
    if (v == 0.0) return std::string("0");
    std::ostringstream s;
    s << std::scientific << std::setprecision(1) << v;
    return s.str();
  };
  for (const BenchRow& r : rows) {
    const Measurement& m = r.median;
    std::vector<std::string> c;
    c.push_back(r.instance.Label());
    c.push_back(r.instance.file.empty() ? std::to_string(r.instance.seed) : "-");
    c.push_back(ToString(r.solver));
    c.push_back(m.status);
    c.push_back(fixed(m.et, 6));
    c.push_back(std::isfinite(r.gap_to_best) ? sci(r.gap_to_best) : "-");
    c.push_back(std::isfinite(m.relative_violation) ? sci(m.relative_violation) : "inf");
    c.push_back(std::to_string(m.iterations));
    c.push_back(m.lp_solves >= 0 ? std::to_string(m.lp_solves) : "-");
    c.push_back(m.seconds < 0.1 ? fixed(m.seconds, 5) : fixed(m.seconds, 3));
    // Shares of the wall time; a part not measured (-1: Ipopt has no LP
    // and no separate KKT work) is "-" and counts in the rest.
    if (m.seconds > 0 && m.evaluation_seconds >= 0) {
      double rest = 100.0;
      for (const double part : {m.lp_seconds, m.evaluation_seconds, m.kkt_seconds}) {
        if (part < 0) {
          c.push_back("-");
          continue;
        }
        const double share = 100.0 * part / m.seconds;
        c.push_back(fixed(share, 0));
        rest -= share;
      }
      c.push_back(fixed(std::max(0.0, rest), 0));
    } else {
      c.insert(c.end(), {"-", "-", "-", "-"});
    }
    c.push_back(m.peak_kb >= 0 ? fixed(m.peak_kb / 1024.0, 1) : "-");
    c.push_back(r.ratio_to_ipopt > 0 ? fixed(r.ratio_to_ipopt, 2) : "-");
    cells.push_back(std::move(c));
  }
  std::vector<std::size_t> width(head.size());
  for (std::size_t k = 0; k < head.size(); ++k) {
    width[k] = head[k].size();
    for (const auto& c : cells) width[k] = std::max(width[k], c[k].size());
  }
  const auto line = [&](const std::vector<std::string>& c) {
    if (markdown) out << "|";
    for (std::size_t k = 0; k < c.size(); ++k) {
      out << (markdown ? " " : (k == 0 ? "" : "  "));
      out << std::setw(static_cast<int>(width[k])) << (k <= 3 ? std::left : std::right) << c[k];
      out << std::right;
      if (markdown) out << " |";
    }
    out << "\n";
  };
  line(head);
  if (markdown) {
    out << "|";
    for (std::size_t k = 0; k < head.size(); ++k)
      out << (k <= 3 ? ":" : "-") << std::string(width[k], '-') << (k <= 3 ? "-" : ":") << "|";
    out << "\n";
  } else {
    std::size_t total = 0;
    for (std::size_t w : width) total += w + 2;
    out << std::string(total - 2, '-') << "\n";
  }
  for (const auto& c : cells) line(c);
}

std::string MachineDescription() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, model;
  int processors = 0;
  while (std::getline(cpu, line)) {
    if (line.rfind("processor", 0) == 0) ++processors;
    if (model.empty() && line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
    }
  }
  long mem_kb = 0;
  std::ifstream meminfo("/proc/meminfo");
  while (std::getline(meminfo, line)) {
    if (line.rfind("MemTotal:", 0) == 0) mem_kb = std::strtol(line.c_str() + 9, nullptr, 10);
  }
  std::ostringstream s;
  s << (model.empty() ? "unknown CPU" : model) << ", " << processors << " logical CPUs, "
    << std::fixed << std::setprecision(1) << mem_kb / 1048576.0 << " GiB RAM";
  return s.str();
}

}  // namespace pathbench
