// pathplan-validate — randomized validation of every algorithm on paths
// from the corners of the input space, checked independently of the solver.
//
//   pathplan-validate --count 10000 --seed 1 [--algorithms map,dapa,trust-region]
//                     [--subset-every 10] [--out-dir D] [--jobs 2]
//   pathplan-validate --replay case1.json case2.json ...
//
// Exit code 0 when no run failed, 1 when any did, 2 on bad arguments.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "checks.h"
#include "heap.h"
#include "plan.h"
#include "random_paths.h"
#include "slp/path/path_io.h"

namespace {

struct Stats {
  long runs = 0;
  std::array<long, validate::kNumFailureKinds> failures{};
  long success_infeasible = 0;  // counted in addition to the primary kind
  std::array<double, 4> sampled_worst{}, recomputed_worst{};
  // The sampled ratios where the rounding allowance is below 1e-9 (the
  // sampled check resolves 1e-9 there), and how many runs had a larger one.
  std::array<double, 4> resolved_worst{};
  std::array<long, 4> unresolved{};
  double model_violation_worst = 0.0;
  double position_error_worst = 0.0;
  double orientation_drift_worst = 0.0;
  double commuting_orientation_worst = 0.0;
  double slowest = 0.0;
  double solve_seconds = 0.0;
  std::map<std::string, long> statuses;

  void Add(const validate::CaseResult& c) {
    ++runs;
    ++failures[static_cast<int>(c.failure)];
    if (c.also_success_infeasible) ++success_infeasible;
    for (int k = 0; k < 4; ++k) {
      sampled_worst[k] = std::max(sampled_worst[k], c.sampled_ratio[k]);
      recomputed_worst[k] = std::max(recomputed_worst[k], c.recomputed_ratio[k]);
      if (c.sampled_allowance[k] <= 1e-9) resolved_worst[k] = std::max(resolved_worst[k], c.sampled_ratio[k]);
      else ++unresolved[k];
    }
    model_violation_worst = std::max(model_violation_worst, c.model_violation);
    position_error_worst = std::max(position_error_worst, c.final_position_error);
    orientation_drift_worst = std::max(orientation_drift_worst, c.final_orientation_error);
    if (c.rotations_commute)
      commuting_orientation_worst = std::max(commuting_orientation_worst, c.final_orientation_error);
    slowest = std::max(slowest, c.solve_seconds);
    solve_seconds += c.solve_seconds;
    ++statuses[c.failure == validate::FailureKind::kException ? "exception"
                                                                : slp::ToString(c.status)];
  }
  void Merge(const Stats& o) {
    runs += o.runs;
    for (int k = 0; k < validate::kNumFailureKinds; ++k) failures[k] += o.failures[k];
    success_infeasible += o.success_infeasible;
    for (int k = 0; k < 4; ++k) {
      sampled_worst[k] = std::max(sampled_worst[k], o.sampled_worst[k]);
      recomputed_worst[k] = std::max(recomputed_worst[k], o.recomputed_worst[k]);
      resolved_worst[k] = std::max(resolved_worst[k], o.resolved_worst[k]);
      unresolved[k] += o.unresolved[k];
    }
    model_violation_worst = std::max(model_violation_worst, o.model_violation_worst);
    position_error_worst = std::max(position_error_worst, o.position_error_worst);
    orientation_drift_worst = std::max(orientation_drift_worst, o.orientation_drift_worst);
    commuting_orientation_worst = std::max(commuting_orientation_worst, o.commuting_orientation_worst);
    slowest = std::max(slowest, o.slowest);
    solve_seconds += o.solve_seconds;
    for (const auto& [k, v] : o.statuses) statuses[k] += v;
  }
  [[nodiscard]] long total_failures() const {
    long f = success_infeasible;
    for (int k = 1; k < validate::kNumFailureKinds; ++k) f += failures[k];
    return f;
  }
};

void Print(std::ostream& out, const std::string& name, const Stats& s) {
  char line[256];
  out << "== " << name << ": " << s.runs << " runs, " << s.total_failures() << " failures\n";
  for (int k = 1; k < validate::kNumFailureKinds; ++k)
    if (k != static_cast<int>(validate::FailureKind::kSuccessInfeasible))
    out << "   " << validate::ToString(static_cast<validate::FailureKind>(k)) << ": "
        << s.failures[k] << "\n";
  out << "   success-infeasible: " << s.success_infeasible << "\n";
  std::snprintf(line, sizeof line,
                "   worst ratio (sampled)    K_v %.15f  K_a %.15f  K_omega %.15f  K_alpha %.15f\n",
                s.sampled_worst[0], s.sampled_worst[1], s.sampled_worst[2], s.sampled_worst[3]);
  out << line;
  std::snprintf(line, sizeof line,
                "   worst ratio (sampled, rounding allowance <= 1e-9) K_v %.15f  K_a %.15f  "
                "K_omega %.15f  K_alpha %.15f\n",
                s.resolved_worst[0], s.resolved_worst[1], s.resolved_worst[2], s.resolved_worst[3]);
  out << line;
  std::snprintf(line, sizeof line,
                "   runs with a larger allowance (judged by the recomputation): K_v %ld  K_a %ld  "
                "K_omega %ld  K_alpha %ld\n",
                s.unresolved[0], s.unresolved[1], s.unresolved[2], s.unresolved[3]);
  out << line;
  std::snprintf(line, sizeof line,
                "   worst ratio (recomputed) K_v %.15f  K_a %.15f  K_omega %.15f  K_alpha %.15f\n",
                s.recomputed_worst[0], s.recomputed_worst[1], s.recomputed_worst[2],
                s.recomputed_worst[3]);
  out << line;
  std::snprintf(line, sizeof line,
                "   worst model relative violation %.3e; final position error %.3e (relative); "
                "orientation drift max %.3e rad (commuting rotations: %.3e rad)\n",
                s.model_violation_worst, s.position_error_worst, s.orientation_drift_worst,
                s.commuting_orientation_worst);
  out << line;
  std::snprintf(line, sizeof line, "   solve time total %.2f s, slowest %.3f s\n", s.solve_seconds,
                s.slowest);
  out << line;
  out << "   statuses:";
  for (const auto& [k, v] : s.statuses) out << " " << k << "=" << v;
  out << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  pathplan::TuneHeapForRepeatedSolves();
  CLI::App app{"Randomized validation of pathplan's algorithms"};
  long count = 1000;
  std::uint64_t seed = 1;
  std::uint64_t first = 0;
  std::string algorithms = "map,dapa,trust-region";
  long subset_every = 1;
  std::string out_dir;
  std::string save_dir;
  int jobs = 2;
  validate::CheckSettings settings;
  std::vector<std::string> replay;
  long progress = 0;
  bool verbose = false;
  bool xfail_violations = false;
  app.add_option("--count", count, "Number of random paths")->check(CLI::NonNegativeNumber);
  app.add_option("--seed", seed, "Run seed");
  app.add_option("--first", first, "Index of the first path (to split or resume a run)");
  app.add_option("--algorithms", algorithms, "Comma-separated: map, dapa, trust-region");
  app.add_option("--subset-every", subset_every,
                 "MAP and DAPA only on every N-th path (trust-region on all)")
      ->check(CLI::PositiveNumber);
  app.add_option("--out-dir", out_dir, "Write every failing path file here");
  app.add_option("--save-paths", save_dir, "Write every generated path file here");
  app.add_option("--jobs", jobs, "Threads (each solve is single-threaded)")->check(CLI::Range(1, 64));
  app.add_option("--max-iterations", settings.max_iterations, "Per solve")->check(CLI::PositiveNumber);
  app.add_option("--time-limit", settings.time_limit, "Per solve, wall seconds")
      ->check(CLI::PositiveNumber);
  std::string row_form;
  app.add_option("--row-form", row_form, "paper | scaled | ratio (default: pathplan's, ratio)")
      ->check(CLI::IsMember({"paper", "scaled", "ratio"}));
  app.add_option("--replay", replay, "Check these path files instead of random ones");
  app.add_option("--progress", progress, "Print a line every N paths (0: never)");
  app.add_flag("--verbose", verbose, "One line per run");
  app.add_flag("--xfail-limit-violations", xfail_violations,
               "Count and print limit violations (and success-infeasible) but do not fail on "
               "them: the known open issue of docs/reliability.md");
  CLI11_PARSE(app, argc, argv);

  std::vector<slp::Algorithm> algs;
  try {
    std::stringstream ss(algorithms);
    std::string a;
    while (std::getline(ss, a, ','))
      if (!a.empty()) algs.push_back(pathplan::ParseAlgorithm(a));
  } catch (const std::exception& e) {
    std::cerr << "pathplan-validate: " << e.what() << "\n";
    return 2;
  }
  if (row_form == "paper") settings.row_form = slp::path::RowForm::kPaper;
  if (row_form == "scaled") settings.row_form = slp::path::RowForm::kScaled;
  if (row_form == "ratio") settings.row_form = slp::path::RowForm::kRatio;
  if (algs.empty()) {
    std::cerr << "pathplan-validate: no algorithm\n";
    return 2;
  }
  if (!out_dir.empty()) std::filesystem::create_directories(out_dir);
  if (!save_dir.empty()) std::filesystem::create_directories(save_dir);

  const long total = replay.empty() ? count : static_cast<long>(replay.size());
  std::atomic<long> next{0};
  std::atomic<long> done{0};
  std::mutex mutex;
  std::map<slp::Algorithm, Stats> global;
  const auto start = std::chrono::steady_clock::now();

  auto worker = [&] {
    std::map<slp::Algorithm, Stats> local;
    for (;;) {
      const long k = next.fetch_add(1);
      if (k >= total) break;
      slp::path::PathSpec spec;
      std::string label;
      try {
        if (replay.empty()) {
          spec = validate::RandomValidationPath(seed, first + static_cast<std::uint64_t>(k));
          label = "seed" + std::to_string(seed) + "-index" + std::to_string(first + k);
        } else {
          spec = slp::path::ReadPathFile(replay[k]);
          label = replay[k];
        }
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        std::cout << "FAIL " << label << ": cannot make the path: " << e.what() << "\n";
        validate::CaseResult c;
        c.failure = validate::FailureKind::kException;
        local[algs.front()].Add(c);
        continue;
      }
      if (!save_dir.empty() && replay.empty()) slp::path::WritePathFile(spec, save_dir + "/" + label + ".json");
      for (slp::Algorithm alg : algs) {
        if (alg != slp::Algorithm::kTrustRegion && replay.empty() && k % subset_every != 0) continue;
        const validate::CaseResult c = validate::SolveAndCheck(spec, alg, settings);
        local[alg].Add(c);
        if (verbose) {
          std::lock_guard<std::mutex> lock(mutex);
          char et[32];
          std::snprintf(et, sizeof et, "%.12g", c.objective);
          std::cout << "RUN " << label << " " << slp::ToString(alg) << " "
                    << slp::ToString(c.status) << " it " << c.iterations << " ET "
                    << et << " viol "
                    << c.model_violation << ": " << c.message << "\n";
        }
        if (c.failure != validate::FailureKind::kNone) {
          std::lock_guard<std::mutex> lock(mutex);
          std::string file;
          if (!out_dir.empty()) {
            std::string base = replay.empty() ? label
                                              : std::filesystem::path(label).stem().string();
            file = out_dir + "/" + base + "-" + slp::ToString(alg) + "-" +
                   validate::ToString(c.failure) + ".json";
            try {
              slp::path::WritePathFile(spec, file);
            } catch (const std::exception& e) {
              file = std::string("(not written: ") + e.what() + ")";
            }
          }
          std::cout << "FAIL " << label << " " << slp::ToString(alg) << " "
                    << validate::ToString(c.failure) << ": " << c.detail
                    << (file.empty() ? "" : " -> " + file) << std::endl;
        }
      }
      const long d = ++done;
      if (progress > 0 && d % progress == 0) {
        std::lock_guard<std::mutex> lock(mutex);
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::cout << "progress " << d << "/" << total << " paths, " << el << " s" << std::endl;
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [alg, s] : local) global[alg].Merge(s);
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Stats all;
  std::cout << "pathplan-validate: " << total << " paths"
            << (replay.empty() ? ", seed " + std::to_string(seed) : std::string(" (replay)"))
            << ", " << jobs << " threads, wall " << seconds << " s\n";
  for (slp::Algorithm alg : algs) {
    Print(std::cout, slp::ToString(alg), global[alg]);
    all.Merge(global[alg]);
  }
  std::cout << "TOTAL " << all.runs << " runs, " << all.total_failures() << " failures\n";
  long failing = all.total_failures();
  if (xfail_violations) {
    const long known = all.failures[static_cast<int>(validate::FailureKind::kLimitViolation)] +
                       all.success_infeasible;
    failing -= known;
    std::cout << "(--xfail-limit-violations: " << known
              << " limit-violation/success-infeasible counts tolerated as the known open issue; "
              << failing << " other failures)\n";
  }
  return failing == 0 ? 0 : 1;
}
