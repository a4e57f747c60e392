// runner.cpp — the thread pool, JSON Lines output, resume and progress.
#include "runner.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "plan.h"

namespace study {

using nlohmann::json;

namespace {

json Num(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

// SuiteSparse is linked with libgomp: keep each solve on its own thread.
void SingleThreadedOpenMp() {
  using Fn = void (*)(int);
  static Fn fn = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "omp_set_num_threads"));
  if (fn) fn(1);
}

}  // namespace

json RunOne(const Study& study, const Run& run) {
  const ProblemSpec& problem = study.problems.at(run.problem);
  json j;
  j["key"] = run.key;
  j["index"] = run.index;
  j["study"] = study.name;
  j["problem"] = problem.id;
  j["kind"] = ToString(problem.kind);
  j["algorithm"] = slp::ToString(run.algorithm);
  json settings = json::object();
  for (const Setting& s : run.settings) settings[s.name] = s.value;
  j["settings"] = settings;
  j["label"] = run.label;
  if (!run.tag.empty()) j["tag"] = run.tag;
  j["start"] = run.start.id;
  if (problem.reference) j["reference"] = *problem.reference;
  try {
    Instance inst = MakeInstance(study, run);
    const slp::SolveResult r = slp::Solve(*inst.problem, inst.options);
    const bool has_point = static_cast<int>(r.x.size()) == inst.n;
    j["status"] = slp::ToString(r.status);
    j["message"] = r.message;
    j["n"] = inst.n;
    j["m"] = inst.m;
    j["feasible"] = r.feasible;
    j["objective"] = has_point ? Num(r.objective) : json(nullptr);
    j["iterations"] = r.iterations;
    j["lp_solves"] = r.lp_solves;
    j["lp_iterations"] = r.lp_iterations;
    j["seconds"] = r.solve_seconds;
    j["max_violation"] = has_point ? Num(r.max_violation) : json(nullptr);
    if (inst.relative_violation)
      j["relative_violation"] = has_point ? Num(inst.relative_violation(r.x)) : json(nullptr);
    j["kkt"] = {{"stationarity", Num(r.kkt.stationarity)},
                {"complementarity", Num(r.kkt.complementarity)},
                {"feasibility", Num(r.kkt.feasibility)},
                {"multipliers", r.kkt.multiplier_source}};
    json f = json::array(), v = json::array();
    for (const slp::IterationRecord& h : r.history) {
      f.push_back(Num(h.objective));
      v.push_back(Num(h.max_violation));
    }
    j["history"] = {{"objective", f}, {"violation", v}};
  } catch (const std::exception& e) {
    j["status"] = "error";
    j["message"] = e.what();
    j["feasible"] = false;
    j["objective"] = nullptr;
    j["iterations"] = 0;
    j["lp_solves"] = 0;
    j["seconds"] = 0.0;
    j["max_violation"] = nullptr;
  }
  return j;
}

std::set<std::string> ReadDoneKeys(const std::string& file, bool repair, bool retry_errors) {
  std::set<std::string> keys;
  std::ifstream in(file, std::ios::binary);
  if (!in) return keys;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  std::size_t complete = text.rfind('\n');
  complete = complete == std::string::npos ? 0 : complete + 1;
  if (complete < text.size() && repair) {
    if (truncate(file.c_str(), static_cast<off_t>(complete)) != 0)
      throw StudyError(file + ": cannot cut the incomplete last line: " + std::strerror(errno));
  }
  std::size_t b = 0, line = 0;
  while (b < complete) {
    const std::size_t e = text.find('\n', b);
    ++line;
    const std::string s = text.substr(b, e - b);
    b = e + 1;
    if (s.find_first_not_of(" \t\r") == std::string::npos) continue;
    json j;
    try {
      j = json::parse(s);
    } catch (const json::exception&) {
      throw StudyError(file + ":" + std::to_string(line) + ": not a JSON object (is this a results file?)");
    }
    if (!j.is_object() || !j.contains("key") || !j["key"].is_string())
      throw StudyError(file + ":" + std::to_string(line) + ": record without a string \"key\"");
    if (retry_errors && j.value("status", "") == "error") continue;
    keys.insert(j["key"].get<std::string>());
  }
  return keys;
}

RunnerReport RunStudy(const Study& study, const RunnerOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  std::ostream& log = opt.log ? *opt.log : std::cerr;
  if (opt.output.empty()) throw StudyError("no results file given");

  const std::vector<Run> all = SelectShard(ExpandRuns(study), opt.shard);
  const std::set<std::string> done = ReadDoneKeys(opt.output, true, opt.retry_errors);
  RunnerReport report;
  report.total = all.size();
  std::vector<const Run*> serial, parallel;
  for (const Run& r : all) {
    if (done.count(r.key)) {
      ++report.skipped;
      continue;
    }
    (study.problems[r.problem].serial ? serial : parallel).push_back(&r);
  }
  const std::size_t todo_all = serial.size() + parallel.size();
  const std::size_t todo =
      opt.limit >= 0 ? std::min<std::size_t>(todo_all, static_cast<std::size_t>(opt.limit)) : todo_all;

  if (auto parent = std::filesystem::path(opt.output).parent_path(); !parent.empty())
    std::filesystem::create_directories(parent);
  const int fd = open(opt.output.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw StudyError(opt.output + ": cannot open for appending: " + std::strerror(errno));

  int jobs = opt.jobs > 0 ? opt.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(jobs, std::max<std::size_t>(todo, 1))));
  const int progress = opt.progress >= 0 ? opt.progress : (isatty(STDERR_FILENO) ? 2 : 1);

  std::mutex mu;  // Guards the file, the counters and the log.
  std::atomic<std::size_t> next_serial{0}, next_parallel{0}, started{0};
  std::string write_error;
  auto last_line = Clock::now();
  std::size_t last_reported = 0;

  auto draw = [&](bool final) {
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::size_t n = report.ran;
    const double eta = n > 0 ? el / n * (todo - n) : 0.0;
    char buf[256];
    if (progress == 2) {
      const int width = 30;
      const int fill = todo ? static_cast<int>(width * n / todo) : width;
      std::string bar(fill, '#');
      bar.resize(width, '.');
      std::snprintf(buf, sizeof buf, "\r[%s] %zu/%zu  converged %zu  errors %zu  %.1fs  eta %.0fs\033[K%s",
                    bar.c_str(), n, todo, report.converged, report.errors, el, eta, final ? "\n" : "");
      log << buf << std::flush;
    } else if (progress == 1) {
      std::snprintf(buf, sizeof buf, "slp-study: %zu/%zu runs done (%zu converged, %zu errors), %.1f s, eta %.0f s\n",
                    n, todo, report.converged, report.errors, el, eta);
      log << buf << std::flush;
    }
  };

  auto take = [&](bool may_serial) -> const Run* {
    if (opt.stop && opt.stop->load()) return nullptr;
    if (started.fetch_add(1) >= todo) return nullptr;
    if (may_serial) {
      const std::size_t i = next_serial.fetch_add(1);
      if (i < serial.size()) return serial[i];
    }
    const std::size_t i = next_parallel.fetch_add(1);
    if (i < parallel.size()) return parallel[i];
    started.fetch_sub(1);
    return nullptr;
  };

  auto worker = [&](int id) {
    SingleThreadedOpenMp();
    while (const Run* run = take(id == 0)) {
      json rec = RunOne(study, *run);
      std::string line = rec.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
      std::lock_guard<std::mutex> lock(mu);
      std::size_t off = 0;
      while (off < line.size()) {
        const ssize_t w = write(fd, line.data() + off, line.size() - off);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
          write_error = std::strerror(errno);
          break;
        }
        off += static_cast<std::size_t>(w);
      }
      ++report.ran;
      const std::string status = rec.value("status", "");
      if (status == "converged") ++report.converged;
      if (status == "error") {
        ++report.errors;
        if (report.errors <= 5)
          log << (progress == 2 ? "\r\033[K" : "") << "slp-study: " << run->key << ": "
              << rec.value("message", "") << "\n";
      }
      const auto now = Clock::now();
      if (progress == 2 ||
          (progress == 1 && (now - last_line > std::chrono::seconds(10) ||
                             (now - last_line > std::chrono::seconds(1) &&
                              report.ran - last_reported >= std::max<std::size_t>(1, todo / 10))))) {
        draw(false);
        last_line = now;
        last_reported = report.ran;
      }
    }
  };

  if (progress >= 1)
    log << "slp-study: " << study.name << ": " << report.total << " runs in shard " << opt.shard.index << "/"
        << opt.shard.count << ", " << report.skipped << " already in " << opt.output << ", running " << todo
        << " on " << jobs << (jobs == 1 ? " thread" : " threads") << "\n";
  std::vector<std::thread> threads;
  for (int i = 1; i < jobs; ++i) threads.emplace_back(worker, i);
  worker(0);
  for (auto& t : threads) t.join();
  close(fd);
  if ((progress == 2 && todo > 0) || (progress == 1 && report.ran != last_reported)) draw(true);
  report.remaining = todo_all - report.ran;
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!write_error.empty()) throw StudyError(opt.output + ": write failed: " + write_error);
  return report;
}

}  // namespace study
