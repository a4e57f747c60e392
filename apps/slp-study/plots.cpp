// plots.cpp — gnuplot scripts and data for study results.
#include "plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "slp/path/plot.h"
#include "study.h"

extern char** environ;

namespace study {

namespace fs = std::filesystem;

std::string GnuplotQuote(const std::string& text) {
  for (unsigned char c : text)
    if (c < 0x20 || c == 0x7f || c == '\'')
      throw StudyError("cannot pass \"" + text + "\" to gnuplot (quote or control character)");
  return "'" + text + "'";
}

namespace {

// Titles: gnuplot single-quoted strings take '' for a quote.
std::string Title(const std::string& text) {
  std::string q = "'";
  for (char c : text) {
    if (static_cast<unsigned char>(c) < 0x20) continue;
    q += c == '\'' ? std::string("''") : std::string(1, c);
  }
  return q + "'";
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void WriteFile(const fs::path& file, const std::string& text) {
  if (!file.parent_path().empty()) fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw StudyError(file.string() + ": cannot write");
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "?";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

constexpr double kFloor = 1e-16;

std::string LogValue(double v) {
  if (!std::isfinite(v) || v < 0) return "?";
  return Num(std::max(v, kFloor));
}

}  // namespace

std::string GnuplotTerminal(const fs::path& output, int width, int height) {
  const std::string ext = Lower(output.extension().string());
  std::ostringstream t;
  if (ext == ".svg") {
    t << "set terminal svg size " << width << "," << height << " noenhanced font 'sans,11' background rgb 'white'\n";
  } else if (ext == ".png") {
    t << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n  set terminal pngcairo size " << width << ","
      << height << " noenhanced font 'sans,10' background rgb 'white'\n} else {\n  set terminal png size "
      << width << "," << height << "\n}\n";
  } else {
    throw StudyError(output.string() + ": figures must end in .svg or .png");
  }
  t << "set output " << GnuplotQuote(fs::absolute(output).string()) << "\n";
  t << "set datafile missing '?'\n";
  return t.str();
}

PlotOutcome RunGnuplotScript(const fs::path& output, const std::string& script_text) {
  PlotOutcome r;
  r.output = output;
  r.script = fs::path(output).replace_extension(".gp");
  r.data = fs::path(output).replace_extension(".dat");
  WriteFile(r.script, script_text);
  const auto gnuplot = slp::path::FindExecutableOnPath("gnuplot");
  if (!gnuplot) {
    r.message = "gnuplot not found on PATH; wrote " + r.script.string() + " and " + r.data.string() +
                " (run: gnuplot " + r.script.string() + ")";
    return r;
  }
  const fs::path err = fs::path(output).replace_extension(".gnuplot-stderr");
  std::error_code ec;
  fs::remove(output, ec);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const std::string prog = gnuplot->string(), arg = fs::absolute(r.script).string();
  std::string argv0 = "gnuplot";
  char* argv[] = {argv0.data(), const_cast<char*>(arg.c_str()), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, prog.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    r.message = "cannot start " + prog + ": " + std::strerror(rc) + "; wrote " + r.script.string();
    return r;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string stderr_text;
  {
    std::ifstream in(err);
    std::string line;
    while (std::getline(in, line))
      if (line.find_first_not_of(" \t\r") != std::string::npos) stderr_text = line;
  }
  fs::remove(err, ec);
  const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (exited_ok && fs::exists(output) && fs::file_size(output) > 0) {
    r.drawn = true;
    r.message = "wrote " + output.string();
  } else {
    r.message = "gnuplot failed on " + r.script.string() + (stderr_text.empty() ? "" : ": " + stderr_text);
  }
  return r;
}

PlotOutcome PlotConvergence(const std::vector<const Record*>& runs, const std::map<std::string, double>& best,
                            const fs::path& output, const std::string& title, int max_iteration) {
  if (runs.empty()) throw StudyError("plot convergence: no runs selected");
  const fs::path data = fs::path(output).replace_extension(".dat");
  std::ostringstream d;
  int max_iter = 1;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Record& r = *runs[i];
    d << "# " << r.key << "\n# iteration relative_gap max_violation\n";
    const auto b = best.find(r.problem);
    for (std::size_t k = 0; k < r.objective_history.size(); ++k) {
      const double f = r.objective_history[k];
      const double gap = b != best.end() && std::isfinite(f) ? RelativeGap(f, b->second) : NAN;
      const double v = k < r.violation_history.size() ? r.violation_history[k] : NAN;
      d << k << ' ' << LogValue(gap) << ' ' << LogValue(v) << '\n';
      max_iter = std::max<int>(max_iter, static_cast<int>(k));
    }
    d << "\n\n";
  }
  WriteFile(data, d.str());
  std::ostringstream s;
  const int h = 700 + 14 * static_cast<int>(std::max<std::size_t>(0, runs.size() > 20 ? runs.size() - 20 : 0));
  s << GnuplotTerminal(output, 960, h);
  s << "set multiplot layout 2,1 title " << Title(title) << "\n";
  s << "set logscale y\nset format y '1e%T'\nset grid\nset key outside right top spacing 0.9\n";
  s << "set xrange [0:" << (max_iteration >= 0 ? std::max(1, max_iteration) : max_iter) << "]\n";
  const std::string q = GnuplotQuote(fs::absolute(data).string());
  bool multi_problem = false;
  for (const Record* r : runs) multi_problem = multi_problem || r->problem != runs.front()->problem;
  // Legend: leave out the label parts that every selected run shares.
  auto parts = [](const std::string& label) {
    std::vector<std::string> v;
    std::stringstream in(label);
    std::string item;
    while (std::getline(in, item, ',')) v.push_back(item);
    return v;
  };
  std::map<std::string, std::size_t> part_count;
  for (const Record* r : runs)
    for (const std::string& p : parts(r->label)) ++part_count[p];
  auto short_label = [&](const Record& r) {
    std::string out;
    for (const std::string& p : parts(r.label))
      if (runs.size() == 1 || part_count[p] < runs.size()) out += (out.empty() ? "" : ",") + p;
    return out;
  };
  auto series = [&](int column) {
    std::ostringstream p;
    p << "plot ";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const Record& r = *runs[i];
      const std::string label = short_label(r);
      std::string name = r.algorithm + (label.empty() ? "" : " " + label) + (r.start == "given" ? "" : " " + r.start);
      if (multi_problem) name = r.problem + " " + name;
      p << (i ? ", \\\n     " : "") << (i ? "''" : q) << " index " << i << " using 1:" << column
        << " with lines lw 1.5 title " << Title(name);
    }
    return p.str() + "\n";
  };
  s << "set ylabel 'relative objective gap to best known (0 at 1e-16)'\nunset xlabel\n" << series(2);
  s << "set ylabel 'max violation (0 at 1e-16)'\nset xlabel 'iteration'\n" << series(3);
  s << "unset multiplot\n";
  return RunGnuplotScript(output, s.str());
}

PlotOutcome PlotProfile(const Profile& prof, const fs::path& output, const std::string& title,
                        const std::string& metric) {
  const fs::path data = fs::path(output).replace_extension(".dat");
  std::ostringstream d;
  double tmax = 2.0;
  for (double t : prof.taus) tmax = std::max(tmax, t * 1.25);
  for (std::size_t s = 0; s < prof.solvers.size(); ++s) {
    d << "# " << prof.solvers[s] << "\n# tau rho\n";
    for (std::size_t k = 0; k < prof.taus.size(); ++k) d << Num(prof.taus[k]) << ' ' << Num(prof.rho[s][k]) << '\n';
    d << Num(tmax) << ' ' << Num(prof.rho[s].empty() ? 0.0 : prof.rho[s].back()) << "\n\n\n";
  }
  WriteFile(data, d.str());
  std::ostringstream s;
  s << GnuplotTerminal(output, 800, 520);
  s << "set title " << Title(title) << "\nset logscale x 2\nset xrange [1:" << Num(tmax) << "]\nset yrange [0:1.02]\n";
  s << "set xlabel " << Title("tau (" + metric + " within a factor tau of the best)") << "\n";
  s << "set ylabel 'share of problems'\nset grid\nset key right bottom\n";
  const std::string q = GnuplotQuote(fs::absolute(data).string());
  s << "plot ";
  for (std::size_t i = 0; i < prof.solvers.size(); ++i)
    s << (i ? ", \\\n     " : "") << (i ? "''" : q) << " index " << i << " using 1:2 with steps lw 2 title "
      << Title(prof.solvers[i]);
  s << "\n";
  return RunGnuplotScript(output, s.str());
}

PlotOutcome PlotSweep(const std::vector<const Record*>& runs, const std::string& param, const fs::path& output,
                      const std::string& title) {
  // series -> x -> (objectives, iterations)
  struct Point {
    std::vector<double> objective, iterations;
  };
  std::map<std::string, std::map<double, Point>> series;
  std::vector<std::string> order;
  // "name[i]" picks entry i of a pair parameter.
  std::string name_only = param;
  std::size_t entry = 0;
  if (const auto br = param.find('['); br != std::string::npos && param.back() == ']') {
    name_only = param.substr(0, br);
    entry = static_cast<std::size_t>(std::stoul(param.substr(br + 1)));
  }
  for (const Record* r : runs) {
    const nlohmann::json& settings = r->raw.value("settings", nlohmann::json::object());
    if (!settings.contains(name_only)) continue;
    const nlohmann::json& v = settings[name_only];
    double x;
    if (v.is_number()) x = v.get<double>();
    else if (v.is_array() && entry < v.size() && v[entry].is_number()) x = v[entry].get<double>();
    else if (v.is_boolean()) x = v.get<bool>() ? 1 : 0;
    else throw StudyError("plot sweep: setting " + param + " is not numeric");
    std::string rest;
    for (auto it = settings.begin(); it != settings.end(); ++it) {
      if (it.key() == name_only) continue;
      // Only settings that vary are in the label; keep the series name short.
      if (r->label.find(it.key() + "=") == std::string::npos) continue;
      rest += (rest.empty() ? "" : ",") + it.key() + "=" + ValueText(it.value());
    }
    const std::string tag = r->raw.value("tag", std::string());
    const std::string name = r->algorithm + (tag.empty() ? "" : "#" + tag) + (rest.empty() ? "" : " " + rest);
    if (!series.count(name)) order.push_back(name);
    Point& p = series[name][x];
    p.iterations.push_back(r->iterations);
    if (r->feasible && r->objective) p.objective.push_back(*r->objective);
  }
  if (series.empty()) throw StudyError("plot sweep: no run sets \"" + param + "\"");
  const fs::path data = fs::path(output).replace_extension(".dat");
  std::ostringstream d;
  for (const std::string& name : order) {
    d << "# " << name << "\n# " << param << " median_final_objective median_iterations\n";
    for (const auto& [x, p] : series[name])
      d << Num(x) << ' ' << Num(Median(p.objective)) << ' ' << Num(Median(p.iterations)) << '\n';
    d << "\n\n";
  }
  WriteFile(data, d.str());
  std::ostringstream s;
  double xmin = 1e300, xmax = -1e300;
  for (const auto& [name, points] : series)
    for (const auto& [x, p] : points) {
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
  s << GnuplotTerminal(output, 800, 700);
  s << "set multiplot layout 2,1 title " << Title(title) << "\nset grid\nset key outside right top\n";
  if (xmin > 0 && xmax >= 8 * xmin)
    s << "set logscale x 2\nset xrange [" << Num(xmin / 1.2) << ":" << Num(xmax * 1.2) << "]\n";
  const std::string q = GnuplotQuote(fs::absolute(data).string());
  auto plot = [&](int column) {
    std::ostringstream p;
    p << "plot ";
    for (std::size_t i = 0; i < order.size(); ++i)
      p << (i ? ", \\\n     " : "") << (i ? "''" : q) << " index " << i << " using 1:" << column
        << " with linespoints pt 7 lw 2 title " << Title(order[i]);
    return p.str() + "\n";
  };
  s << "set ylabel 'final objective'\nunset xlabel\n" << plot(2);
  s << "set ylabel 'iterations'\nset xlabel " << Title(param) << "\n" << plot(3);
  s << "unset multiplot\n";
  return RunGnuplotScript(output, s.str());
}

}  // namespace study
