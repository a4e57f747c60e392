// Tests of slp/path/plot.h: script and data are written, gnuplot (installed
// here) draws the figures, and a missing gnuplot is reported, not thrown.
#include "slp/path/plot.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace slp::path {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

constexpr double kPi = 3.14159265358979323846;

fs::path OutDir(const std::string& name) {
  const fs::path dir = fs::path(SLP_BINARY_DIR) / "test-output" / "plot" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

PlotRequest MakeRequest(const fs::path& output) {
  PathSpec spec;
  spec.name = "corner";
  spec.angle_unit = "deg";
  spec.positions = {Vector3d(0, 0, 0), Vector3d(80, 0, 0), Vector3d(80, 60, 0)};
  spec.axes = {Vector3d(1, 0, 0), Vector3d(0, 1, 0)};
  spec.angles = {kPi / 2, kPi / 3};
  spec.limits = {50.0, 40.0, kPi / 4, kPi / 4};
  Schedule sc;
  sc.segment_times = {2.0, 2.0};
  sc.blend_half_times = {0.5, 1.25, 0.75};
  PlotRequest req;
  req.output = output;
  req.samples = Trajectory(spec, sc).Sample(0.01);
  req.limits = spec.limits;
  req.angle_unit = AngleUnitOf(spec);
  req.title = "corner: it's a \"test\" with _under_scores";
  req.length_unit = "cm";
  return req;
}

// Sets PATH for the scope and restores it (or its absence) afterwards.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& value) {
    if (const char* old = std::getenv("PATH")) old_ = old;
    setenv("PATH", value.c_str(), 1);
  }
  ~ScopedPath() {
    if (old_) setenv("PATH", old_->c_str(), 1);
    else unsetenv("PATH");
  }
  ScopedPath(const ScopedPath&) = delete;
  ScopedPath& operator=(const ScopedPath&) = delete;

 private:
  std::optional<std::string> old_;
};

TEST(PlotWrite, ScriptDataAndSvg) {
  const fs::path dir = OutDir("svg");
  PlotRequest req = MakeRequest(dir / "traj.svg");
  req.et_history = {{0, 42.0}, {1, 26.495}, {2, 22.832}, {3, 20.254}};
  const PlotResult r = WritePlot(req);

  EXPECT_EQ(r.script, dir / "traj.gp");
  EXPECT_EQ(r.data, dir / "traj.dat");
  EXPECT_EQ(r.history_data, dir / "traj_et.dat");
  EXPECT_EQ(r.history_output, dir / "traj_et.svg");
  ASSERT_TRUE(fs::is_regular_file(r.script));
  ASSERT_TRUE(fs::is_regular_file(r.data));
  ASSERT_TRUE(fs::is_regular_file(r.history_data));

  // Data: '#' header then one row per sample; angular columns in degrees.
  std::istringstream data(Slurp(r.data));
  std::string line;
  std::getline(data, line);
  EXPECT_EQ(line.rfind("# t,x,y,z,qw", 0), 0u) << line;
  std::size_t rows = 0;
  double max_w = 0.0;
  while (std::getline(data, line)) {
    ++rows;
    std::stringstream ls(line);
    std::string cell;
    for (int c = 0; c < 20; ++c) std::getline(ls, cell, ',');
    max_w = std::max(max_w, std::stod(cell));
  }
  EXPECT_EQ(rows, req.samples.size());
  EXPECT_NEAR(max_w, 45.0, 1e-9);  // pi/4 rad/s = 45 deg/s.

  // Script: four panels with limits in the path's unit, history figure.
  const std::string gp = Slurp(r.script);
  EXPECT_NE(gp.find("set multiplot layout 2,2"), std::string::npos);
  EXPECT_NE(gp.find("using 1:12"), std::string::npos);
  EXPECT_NE(gp.find("using 1:16"), std::string::npos);
  EXPECT_NE(gp.find("using 1:20"), std::string::npos);
  EXPECT_NE(gp.find("using 1:24"), std::string::npos);
  EXPECT_NE(gp.find("50.0 with lines"), std::string::npos) << gp;  // K_v.
  EXPECT_NE(gp.find("45.0 with lines"), std::string::npos) << gp;  // K_omega in deg.
  EXPECT_NE(gp.find("deg/s"), std::string::npos);
  EXPECT_NE(gp.find("ET per iteration"), std::string::npos);
  EXPECT_NE(gp.find("it''s a"), std::string::npos);  // Quote doubled.

  if (!FindExecutableOnPath("gnuplot")) {
    EXPECT_EQ(r.status, PlotStatus::kGnuplotNotFound);
    GTEST_SKIP() << "gnuplot not on PATH: " << r.message;
  }
  ASSERT_EQ(r.status, PlotStatus::kOk) << r.message << "\n" << r.gnuplot_stderr;
  EXPECT_TRUE(r.ok());
  const std::string svg = Slurp(r.output);
  EXPECT_GT(svg.size(), 1000u);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  const std::string et = Slurp(r.history_output);
  EXPECT_NE(et.find("<svg"), std::string::npos);
  EXPECT_EQ(r.message, "wrote " + r.output.string() + " and " + r.history_output.string());
}

TEST(PlotWrite, PngAndAwkwardFileName) {
  if (!FindExecutableOnPath("gnuplot")) GTEST_SKIP() << "gnuplot not on PATH";
  // A quote, spaces and a '$' in the name: passed to gnuplot as a quoted
  // string and to posix_spawn as an argument, never through a shell.
  const fs::path dir = OutDir("png dir $HOME");
  const PlotRequest req = MakeRequest(dir / "it's a plot;rm -rf x.PNG");
  const PlotResult r = WritePlot(req);
  ASSERT_EQ(r.status, PlotStatus::kOk) << r.message << "\n" << r.gnuplot_stderr;
  const std::string png = Slurp(r.output);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_TRUE(r.history_data.empty());
  EXPECT_TRUE(fs::is_regular_file(dir / "it's a plot;rm -rf x.gp"));
}

TEST(PlotWrite, GnuplotMissingIsReportedGracefully) {
  const fs::path dir = OutDir("nognuplot");
  const fs::path empty_bin = dir / "empty-bin";
  fs::create_directories(empty_bin);
  PlotResult r;
  {
    const ScopedPath path(empty_bin.string());
    EXPECT_FALSE(FindExecutableOnPath("gnuplot"));
    r = WritePlot(MakeRequest(dir / "traj.svg"));
  }
  EXPECT_EQ(r.status, PlotStatus::kGnuplotNotFound);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.message, "gnuplot not found; wrote script " + r.script.string() +
                           " and data " + r.data.string());
  EXPECT_TRUE(fs::is_regular_file(r.script));
  EXPECT_TRUE(fs::is_regular_file(r.data));
  EXPECT_FALSE(fs::exists(r.output));
  // PATH is back.
  EXPECT_NE(std::getenv("PATH"), nullptr);
  EXPECT_NE(std::string(std::getenv("PATH")), empty_bin.string());
}

TEST(PlotWrite, GnuplotFailureIsReported) {
  // A "gnuplot" that exits 1 without drawing.
  const fs::path dir = OutDir("badgnuplot");
  const fs::path bin = dir / "bin";
  fs::create_directories(bin);
  {
    std::ofstream f(bin / "gnuplot");
    f << "#!/bin/sh\necho 'broken gnuplot' >&2\nexit 1\n";
  }
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  PlotResult r;
  {
    const ScopedPath path(bin.string());
    r = WritePlot(MakeRequest(dir / "traj.svg"));
  }
  EXPECT_EQ(r.status, PlotStatus::kGnuplotFailed);
  EXPECT_NE(r.message.find("broken gnuplot"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("exit code 1"), std::string::npos) << r.message;
  EXPECT_TRUE(fs::is_regular_file(r.script));
}

TEST(PlotWrite, BadRequestsThrow) {
  const fs::path dir = OutDir("bad");
  PlotRequest req = MakeRequest(dir / "traj.pdf");
  EXPECT_THROW((void)WritePlot(req), std::invalid_argument);
  req.output = dir / "new\nline.svg";
  EXPECT_THROW((void)WritePlot(req), std::invalid_argument);
  req.output = dir / "ok.svg";
  req.samples.clear();
  EXPECT_THROW((void)WritePlot(req), std::invalid_argument);
}

TEST(PlotWrite, FindExecutableOnPath) {
  const fs::path dir = OutDir("find");
  const fs::path a = dir / "a", b = dir / "b";
  fs::create_directories(a);
  fs::create_directories(b);
  { std::ofstream(a / "tool") << "not executable\n"; }
  { std::ofstream(b / "tool") << "#!/bin/sh\n"; }
  fs::permissions(a / "tool", fs::perms::owner_read | fs::perms::owner_write);
  fs::permissions(b / "tool", fs::perms::owner_all);
  fs::create_directories(a / "dir-not-file");
  const ScopedPath path(a.string() + ":" + b.string());
  // Not executable in a, so b's; a directory of that name does not count.
  ASSERT_TRUE(FindExecutableOnPath("tool"));
  EXPECT_EQ(*FindExecutableOnPath("tool"), b / "tool");
  EXPECT_FALSE(FindExecutableOnPath("dir-not-file"));
  EXPECT_FALSE(FindExecutableOnPath("missing"));
  EXPECT_FALSE(FindExecutableOnPath(""));
}

}  // namespace
}  // namespace slp::path
