// Every number `pathplan solve --output` and `pathplan sample --csv` write is
// finite (issue #8): run the executables on the paper's example and on
// extreme random paths and scan the files for nan/inf.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "nlohmann/json.hpp"
#include "random_paths.h"
#include "slp/path/path_io.h"

namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

int Run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc)) << cmd;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void ExpectFiniteJson(const nlohmann::json& j, const std::string& where) {
  if (j.is_number_float()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_array() || j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      ExpectFiniteJson(*it, where + "/" + (j.is_object() ? it.key() : std::string("[]")));
  }
}

void CheckPath(const fs::path& dir, const std::string& name, const fs::path& path_file) {
  const fs::path out = dir / (name + "-result.json");
  const fs::path csv = dir / (name + ".csv");
  for (const char* alg : {"trust-region", "map", "dapa"}) {
    const int rc = Run(std::string(SLP_PATHPLAN_EXE) + " solve " + path_file.string() +
                       " --quiet --algorithm " + alg + " --output " + out.string() + " > " +
                       (dir / "log.txt").string() + " 2>&1");
    ASSERT_TRUE(rc == 0 || rc == 2) << name << " " << alg << ": exit " << rc << "\n"
                                    << ReadAll(dir / "log.txt");
    const std::string text = ReadAll(out);
    // No bare non-finite literal as a value (words such as "infeasible" in
    // messages are fine).
    EXPECT_FALSE(std::regex_search(
        text, std::regex(R"([:\[,]\s*-?(nan|inf|infinity)\b)", std::regex::icase)))
        << name << " " << alg;
    const nlohmann::json j = nlohmann::json::parse(text);
    ExpectFiniteJson(j, name);
    if (rc != 0) continue;
    const double et = j.at("total_time").get<double>();
    // Trajectory integrates blend orientations in sub-steps of at most 2 ms,
    // so sampling a schedule of years takes hours (docs/reliability.md,
    // open issue); sample only schedules of reasonable length here.
    if (et > 1000.0) continue;
    const double dt = et / 200.0;
    const int src = Run(std::string(SLP_PATHPLAN_EXE) + " sample " + path_file.string() +
                        " --schedule " + out.string() + " --dt " + std::to_string(dt) +
                        " --csv " + csv.string() + " > " + (dir / "log.txt").string() + " 2>&1");
    // 3 would be a limit exceeded (MAP/DAPA in the paper's rows did that;
    // every algorithm now defaults to the ratio rows).
    EXPECT_EQ(src, 0) << name << " " << alg << "\n" << ReadAll(dir / "log.txt");
    const std::string csv_text = ReadAll(csv);
    ASSERT_FALSE(csv_text.empty());
    // Header aside, every field is a finite number.
    std::istringstream lines(csv_text);
    std::string line;
    std::getline(lines, line);
    int rows = 0;
    while (std::getline(lines, line)) {
      ++rows;
      std::istringstream fields(line);
      std::string field;
      while (std::getline(fields, field, ',')) {
        char* end = nullptr;
        const double v = std::strtod(field.c_str(), &end);
        ASSERT_TRUE(end != field.c_str() && *end == '\0' && std::isfinite(v))
            << name << " " << alg << " row " << rows << ": '" << field << "'";
      }
    }
    EXPECT_GT(rows, 100);
  }
}

TEST(Outputs, AllNumbersFinite) {
  const fs::path dir = fs::temp_directory_path() / ("slp-outputs-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  CheckPath(dir, "example", fs::path(SLP_SOURCE_DIR) / "problems/path/examples/luh-lin-1981.json");
  for (std::uint64_t index : {0u, 1u, 2u, 3u, 5u, 8u}) {
    const fs::path file = dir / ("random" + std::to_string(index) + ".json");
    slp::path::WritePathFile(validate::RandomValidationPath(77, index), file.string());
    CheckPath(dir, "random" + std::to_string(index), file);
  }
  fs::remove_all(dir);
}

}  // namespace
