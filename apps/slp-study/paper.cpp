// paper.cpp — the paper's tables beside ours.
#include "paper.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "plan.h"
#include "plots.h"
#include "slp/path/path_io.h"
#include "study.h"
#include "summary.h"

namespace study {

namespace fs = std::filesystem;

namespace {

std::string F(double v, int digits = 3) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

struct Measured {
  std::string name;
  const pathplan::PaperScheme* paper = nullptr;
  pathplan::PlanOutcome outcome;
  double median_seconds = 0.0;
};

Measured Measure(const slp::path::PathSpec& spec, const pathplan::PlanSettings& s, int repeat) {
  Measured m;
  std::vector<double> t;
  for (int k = 0; k < std::max(1, repeat); ++k) {
    pathplan::PlanOutcome o = pathplan::Plan(spec, s);
    t.push_back(o.result.solve_seconds);
    if (k == 0) m.outcome = std::move(o);
  }
  m.median_seconds = Median(t);
  return m;
}

// The paper prints "-" for a rejected iteration: the value before it holds.
double PaperValue(const pathplan::PaperScheme& p, std::size_t k) {
  for (std::size_t q = k + 1; q-- > 0;)
    if (q < p.et.size() && std::isfinite(p.et[q])) return p.et[q];
  return NAN;
}

}  // namespace

int RunPaperStudy(const PaperStudyArgs& args, std::ostream& out) {
  const std::string file = args.file.empty() ? PaperExampleFile() : args.file;
  const slp::path::PathSpec spec = slp::path::ReadPathFile(file);
  std::vector<Measured> rows;
  for (const pathplan::PaperScheme& scheme : pathplan::PaperSchemes()) {
    Measured m = Measure(spec, pathplan::PaperSettings(scheme), args.repeat);
    m.name = scheme.name;
    m.paper = &scheme;
    rows.push_back(std::move(m));
  }
  pathplan::PlanSettings tr;
  tr.algorithm = slp::Algorithm::kTrustRegion;
  Measured trm = Measure(spec, tr, args.repeat);
  trm.name = "trust-region SLP (not in the paper)";
  const double tr_et = trm.outcome.total_time;
  rows.push_back(std::move(trm));

  fs::create_directories(args.output_dir);
  std::ostringstream t4;
  t4 << "| scheme | iterations ours | iterations paper | ET ours (s) | ET paper (s) | status ours "
        "| time ours (median of "
     << std::max(1, args.repeat) << ", s) | time paper (CDC 6500, s) |\n|---|---:|---:|---:|---:|---|---:|---:|\n";
  for (const Measured& m : rows) {
    t4 << "| " << m.name << " | " << m.outcome.result.iterations << " | "
       << (m.paper ? std::to_string(m.paper->iterations) : "-") << " | " << F(m.outcome.total_time) << " | "
       << (m.paper ? F(m.paper->final_et) : "-") << " | " << slp::ToString(m.outcome.result.status) << " | ";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2e", m.median_seconds);
    t4 << buf << " | " << (m.paper ? F(m.paper->cdc6500_seconds) : "-") << " |\n";
  }
  std::ostringstream conv;
  for (const Measured& m : rows) {
    if (!m.paper) continue;
    const auto& h = m.outcome.result.history;
    const bool dapa = m.paper->algorithm == slp::Algorithm::kDapa;
    conv << "**" << m.name << "**\n\n| k | ET ours | ET paper | ours - paper |"
         << (dapa ? " contractions ours / paper |" : "") << "\n|---:|---:|---:|---:|" << (dapa ? "---:|" : "") << "\n";
    const std::size_t n = std::max(h.size(), m.paper->et.size());
    for (std::size_t k = 0; k < n; ++k) {
      const bool ours = k < h.size();
      const double et = ours ? h[k].objective : NAN;
      const bool in_paper = k < m.paper->et.size();
      const double pv = in_paper ? PaperValue(*m.paper, k) : NAN;
      conv << "| " << k << " | " << (ours ? F(et) + (k > 0 && !h[k].accepted ? " (rejected)" : "") : "") << " | "
           << (in_paper ? F(pv) + (std::isnan(m.paper->et[k]) ? " (-)" : "") : "") << " | "
           << (ours && in_paper ? F(et - pv) : "") << " |";
      if (dapa)
        conv << " " << (ours && k > 0 ? std::to_string(h[k].contractions) : "") << " / "
             << (k > 0 && k <= m.paper->contractions.size() ? std::to_string(m.paper->contractions[k - 1]) : "")
             << " |";
      conv << "\n";
    }
    conv << "\nstatus " << slp::ToString(m.outcome.result.status) << "\n\n";
  }
  std::ofstream(fs::path(args.output_dir) / "table4.md") << t4.str();
  std::ofstream(fs::path(args.output_dir) / "convergence.md") << conv.str();
  out << "== Table 4 (ours beside the paper)\n" << t4.str() << "\n== Tables 1-3 (ET per iteration)\n" << conv.str();

  // Figure: one panel per scheme.
  const fs::path output = fs::path(args.output_dir) / args.figure;
  const fs::path data = fs::path(output).replace_extension(".dat");
  std::ostringstream d;
  int kmax = 1;
  double ymax = 0;
  for (const Measured& m : rows) {
    if (!m.paper) continue;
    d << "# ours: " << m.name << "\n";
    for (std::size_t k = 0; k < m.outcome.result.history.size(); ++k) {
      d << k << ' ' << m.outcome.result.history[k].objective << ' '
        << std::max(1e-6, m.outcome.result.history[k].objective - tr_et) << '\n';
      ymax = std::max(ymax, m.outcome.result.history[k].objective);
    }
    d << "\n\n# paper: " << m.name << "\n";
    for (std::size_t k = 0; k < m.paper->et.size(); ++k)
      d << k << ' ' << PaperValue(*m.paper, k) << ' ' << std::max(1e-6, PaperValue(*m.paper, k) - tr_et) << '\n';
    d << "\n\n";
    kmax = std::max<int>(kmax, static_cast<int>(std::max(m.outcome.result.history.size(), m.paper->et.size())) - 1);
  }
  std::ofstream(data) << d.str();
  std::ostringstream s;
  s << GnuplotTerminal(output, 1050, 720);
  s << "set multiplot layout 2,3 title 'Luh & Lin (1981) example: ET per iteration, ours (lines) and the "
       "paper (circles); dashed: trust-region optimum "
    << F(tr_et) << " s'\n";
  s << "set grid\nset xlabel 'iteration k'\nset ylabel 'ET (s)'\nset xrange [0:" << kmax << "]\nset yrange [16:"
    << std::ceil(ymax + 1) << "]\nset key top right\n";
  const std::string q = GnuplotQuote(fs::absolute(data).string());
  int block = 0;
  for (const Measured& m : rows) {
    if (!m.paper) continue;
    std::string name = m.name;
    s << "set title '" << name << "'\n";
    s << "plot " << q << " index " << block << " using 1:2 with linespoints pt 7 ps 0.6 lw 2 title 'ours', \\\n"
      << "     '' index " << block + 1 << " using 1:2 with points pt 6 ps 1.4 lw 1.5 title 'paper', \\\n"
      << "     " << F(tr_et, 6) << " with lines dt 2 lw 1.5 lc rgb 'gray40' notitle\n";
    block += 2;
  }
  // Second row: the gap to the trust-region optimum, log scale.
  s << "set logscale y\nset format y '1e%T'\nset yrange [1e-3:100]\nset ylabel 'ET - trust-region optimum (s)'\n";
  block = 0;
  for (const Measured& m : rows) {
    if (!m.paper) continue;
    s << "set title '" << m.name << ": gap'\n";
    s << "plot " << q << " index " << block << " using 1:3 with linespoints pt 7 ps 0.6 lw 2 title 'ours', \\\n"
      << "     '' index " << block + 1 << " using 1:3 with points pt 6 ps 1.4 lw 1.5 title 'paper'\n";
    block += 2;
  }
  s << "unset multiplot\n";
  const PlotOutcome plot = RunGnuplotScript(output, s.str());
  out << plot.message << "\n";
  return 0;
}

}  // namespace study
