// Gnuplot script/data writer and runner. See slp/path/plot.h.
#include "slp/path/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace slp::path {
namespace {

namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// A gnuplot single-quoted string: no escapes are interpreted inside, and a
// quote is written twice. Control characters would end the command line, so
// they are refused rather than escaped.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw std::invalid_argument(
          "plot: text or file name with a control character cannot be "
          "passed to gnuplot: " + s);
    if (c == '\'') out += '\'';
    out += c;
  }
  out += '\'';
  return out;
}

// A number gnuplot reads as floating point (an integer literal would make
// later arithmetic integer division).
std::string Num(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

void WriteFile(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("plot: cannot write " + path.string());
}

bool NonEmptyFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0 && !ec;
}

// One panel: a data column against t, and the limit as a dashed line when it
// is a finite positive number.
void Panel(std::ostream& gp, const std::string& data, const char* title,
           const std::string& ylabel, int column, const char* style,
           const char* key, double limit, const char* limit_key) {
  gp << "set title " << Quote(title) << "\n"
     << "set ylabel " << Quote(ylabel) << "\n"
     << "plot " << Quote(data) << " using 1:" << column << " with " << style
     << " lw 2 lc rgb '#1f77b4' title " << Quote(key);
  if (std::isfinite(limit) && limit > 0.0)
    gp << ", \\\n     " << Num(limit)
       << " with lines dt 2 lw 1.5 lc rgb '#d62728' title " << Quote(limit_key);
  gp << "\n";
}

std::string Terminal(const std::string& ext, int width, int height) {
  std::ostringstream t;
  if (ext == ".svg") {
    t << "set terminal svg size " << width << "," << height
      << " dynamic enhanced font 'sans,11' background rgb 'white'\n";
  } else {
    // pngcairo draws anti-aliased lines; plain png is the fallback when this
    // gnuplot was built without cairo.
    t << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
      << "  set terminal pngcairo size " << width << "," << height
      << " enhanced font 'sans,10' background rgb 'white'\n"
      << "} else {\n"
      << "  set terminal png size " << width << "," << height << "\n"
      << "}\n";
  }
  return t.str();
}

struct Spawned {
  int exit_code = -1;  // -1: did not exit normally.
  std::string stderr_text;
  std::string error;  // Non-empty when the spawn itself failed.
};

// Runs `program script` with stdin and stdout on /dev/null and stderr
// captured. posix_spawn + argument vector: no shell ever sees the names.
Spawned Run(const fs::path& program, const fs::path& script) {
  Spawned r;
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], 2);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[0]);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);

  const std::string prog = program.string();
  const std::string arg = script.string();
  std::string argv0 = "gnuplot";
  char* argv[] = {argv0.data(), const_cast<char*>(arg.c_str()), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, prog.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fd[1]);
  if (rc != 0) {
    close(pipe_fd[0]);
    r.error = "cannot start " + prog + ": " + std::strerror(rc);
    return r;
  }
  char buf[4096];
  for (;;) {
    const ssize_t n = read(pipe_fd[0], buf, sizeof buf);
    if (n > 0) {
      if (r.stderr_text.size() < (1u << 20)) r.stderr_text.append(buf, n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;
  }
  close(pipe_fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.error = std::string("waitpid: ") + std::strerror(errno);
      return r;
    }
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

std::string LastNonEmptyLine(const std::string& s) {
  std::istringstream in(s);
  std::string line, last;
  // gnuplot's useful message is usually the last non-empty line.
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  return last;
}

}  // namespace

std::optional<fs::path> FindExecutableOnPath(std::string_view name) {
  if (name.empty()) return std::nullopt;
  if (name.find('/') != std::string_view::npos) {
    // A path already: PATH is not searched, like execvp.
    const std::string p(name);
    struct stat st {};
    if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        access(p.c_str(), X_OK) == 0)
      return fs::path(p);
    return std::nullopt;
  }
  std::string path_list;
  if (const char* env = std::getenv("PATH")) {
    path_list = env;
  } else {
    // Unset PATH: the POSIX default search path.
    const size_t n = confstr(_CS_PATH, nullptr, 0);
    if (n > 0) {
      std::string buf(n, '\0');
      confstr(_CS_PATH, buf.data(), n);
      path_list = buf.c_str();
    }
  }
  size_t start = 0;
  for (;;) {
    const size_t end = path_list.find(':', start);
    std::string_view dir = std::string_view(path_list).substr(
        start, end == std::string::npos ? std::string::npos : end - start);
    if (dir.empty()) dir = ".";  // POSIX: an empty entry is the current dir.
    std::string candidate;
    candidate.reserve(dir.size() + 1 + name.size());
    candidate.append(dir).append(1, '/').append(name);
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        access(candidate.c_str(), X_OK) == 0)
      return fs::path(candidate);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return std::nullopt;
}

PlotResult WritePlot(const PlotRequest& req) {
  if (req.samples.empty())
    throw std::invalid_argument("plot: no samples to plot");
  const std::string ext = Lower(req.output.extension().string());
  if (ext != ".svg" && ext != ".png")
    throw std::invalid_argument("plot: output " + req.output.string() +
                                " must end in .svg or .png");
  if (req.width <= 0 || req.height <= 0)
    throw std::invalid_argument("plot: figure size must be positive");

  PlotResult res;
  const fs::path out = fs::absolute(req.output);
  std::error_code ec;
  if (out.has_parent_path()) fs::create_directories(out.parent_path(), ec);
  if (ec)
    throw std::runtime_error("plot: cannot create " +
                             out.parent_path().string() + ": " + ec.message());
  const fs::path stem = out.parent_path() / out.stem();
  res.output = out;
  res.script = fs::path(stem.string() + ".gp");
  res.data = fs::path(stem.string() + ".dat");
  const bool history = !req.et_history.empty();
  if (history) {
    res.history_data = fs::path(stem.string() + "_et.dat");
    res.history_output = fs::path(stem.string() + "_et" + out.extension().string());
  }

  // Data: the CSV columns behind a '#' so gnuplot skips the header.
  {
    std::ostringstream csv;
    WriteSamplesCsv(csv, req.samples, req.angle_unit);
    WriteFile(res.data, "# " + csv.str());
  }
  if (history) {
    std::ostringstream h;
    h << std::setprecision(15) << "# iteration,ET\n";
    for (const auto& [k, et] : req.et_history) h << k << ',' << et << '\n';
    WriteFile(res.history_data, h.str());
  }

  // Script.
  const bool deg = req.angle_unit == AngleUnit::kDegrees;
  const double ak = deg ? kRadToDeg : 1.0;
  const std::string au = deg ? "deg" : "rad";
  const std::string lu = req.length_unit.empty() ? "length" : req.length_unit;
  const std::string data = res.data.string();
  const double t0 = req.samples.front().t;
  // A single sample would give an empty x range, which gnuplot rejects.
  const double t1 = std::max(req.samples.back().t, t0 + 1e-9);
  std::ostringstream gp;
  gp << "# gnuplot script written by slp::path::WritePlot; run: gnuplot "
     << Quote(res.script.string()) << "\n"
     << "set encoding utf8\n"
     << Terminal(ext, req.width, req.height)
     << "set output " << Quote(out.string()) << "\n"
     << "set datafile separator comma\n"
     << "set datafile commentschars '#'\n"
     << "set grid\n"
     // Headroom above the largest of curve and limit keeps the key clear.
     << "set key top center horizontal\n"
     << "set xlabel 't [s]'\n"
     << "set xrange [" << Num(t0) << ":" << Num(t1) << "]\n"
     << "set yrange [0:*]\n"
     << "set offsets 0, 0, graph 0.25, 0\n"
     << "set multiplot layout 2,2 title " << Quote(req.title)
     << " noenhanced\n";
  // Accelerations are piecewise constant and the samples are right-continuous
  // at every breakpoint, so 'steps' draws them exactly.
  Panel(gp, data, "Linear speed", "|v| [" + lu + "/s]", 12, "lines", "|v|",
        req.limits.linear_velocity, "K_v");
  Panel(gp, data, "Linear acceleration", "|a| [" + lu + "/s^2]", 16, "steps",
        "|a|", req.limits.linear_acceleration, "K_a");
  Panel(gp, data, "Angular speed (hand frame)", "|ω| [" + au + "/s]", 20,
        "lines", "|ω|", req.limits.angular_velocity * ak, "K_ω");
  Panel(gp, data, "Angular acceleration (hand frame)", "|α| [" + au + "/s^2]",
        24, "steps", "|α|", req.limits.angular_acceleration * ak, "K_α");
  gp << "unset multiplot\n"
     << "set output\n";
  if (history) {
    int max_iter = 0;
    for (const auto& h : req.et_history) max_iter = std::max(max_iter, h.first);
    gp << "\n# ET per iteration\n"
       << "set output " << Quote(res.history_output.string()) << "\n"
       << "set title " << Quote(req.title.empty() ? "ET per iteration"
                                                   : req.title + ": ET per iteration")
       << " noenhanced\n"
       << "set xlabel 'iteration'\n"
       << "set ylabel 'ET [s]'\n"
       << "set xrange [*:*]\n"
       << "set yrange [*:*]\n"
       << "set key top right\n"
       << "set offsets 0.2, 0.2, graph 0.05, graph 0.05\n"
       << (max_iter <= 30 ? "set xtics 1\n" : "")
       << "plot " << Quote(res.history_data.string())
       << " using 1:2 with linespoints lw 2 pt 7 lc rgb '#1f77b4' title 'ET'\n"
       << "set output\n";
  }
  WriteFile(res.script, gp.str());

  std::string written = "script " + res.script.string() + " and data " +
                        res.data.string();
  if (history) written += " and " + res.history_data.string();

  // A figure left over from an earlier run must not pass for this one.
  fs::remove(res.output, ec);
  if (history) fs::remove(res.history_output, ec);

  const auto gnuplot = FindExecutableOnPath("gnuplot");
  if (!gnuplot) {
    res.status = PlotStatus::kGnuplotNotFound;
    res.message = "gnuplot not found; wrote " + written;
    return res;
  }
  res.gnuplot = *gnuplot;
  const Spawned run = Run(*gnuplot, res.script);
  res.gnuplot_stderr = run.stderr_text;
  const bool figures = NonEmptyFile(res.output) &&
                       (!history || NonEmptyFile(res.history_output));
  if (!run.error.empty() || run.exit_code != 0 || !figures) {
    res.status = PlotStatus::kGnuplotFailed;
    std::string why = !run.error.empty()        ? run.error
                      : run.exit_code != 0      ? "exit code " + std::to_string(run.exit_code)
                                                : "no figure written";
    const std::string detail = LastNonEmptyLine(run.stderr_text);
    if (!detail.empty()) why += ": " + detail;
    res.message = "gnuplot failed (" + why + "); wrote " + written;
    return res;
  }
  res.status = PlotStatus::kOk;
  res.message = "wrote " + res.output.string();
  if (history) res.message += " and " + res.history_output.string();
  return res;
}

}  // namespace slp::path
