// Shared helpers for the nl tests: where the .nl files are, reference.csv.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace slp_nl_test {

/// Directory of the shared .nl problems: $SLP_NL_DIR, else
/// <source>/../shared/nl, else /work/shared/nl.
inline std::string NlDir() {
  if (const char* env = std::getenv("SLP_NL_DIR"); env && *env) return env;
  std::filesystem::path candidate =
      std::filesystem::path(SLP_SOURCE_DIR).parent_path() / "shared" / "nl";
  if (std::filesystem::exists(candidate / "reference.csv")) {
    return candidate.string();
  }
  return "/work/shared/nl";
}

/// A scratch directory under the build tree (created on demand).
inline std::string ScratchDir(const std::string& name) {
  std::filesystem::path p =
      std::filesystem::path(SLP_BINARY_DIR) / "tests" / "nl_scratch" / name;
  std::filesystem::create_directories(p);
  return p.string();
}

/// One CSV record split on commas, honouring double quotes.
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(field);
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  out.push_back(field);
  return out;
}

/// reference.csv as one map (column -> value) per row, keyed by file stem.
inline std::map<std::string, std::map<std::string, std::string>> ReadReference() {
  std::map<std::string, std::map<std::string, std::string>> rows;
  std::ifstream in(NlDir() + "/reference.csv");
  std::string line;
  if (!std::getline(in, line)) return rows;
  const std::vector<std::string> header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields = SplitCsvLine(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) {
      row[header[i]] = fields[i];
    }
    std::string file = row["file"];
    std::string stem = std::filesystem::path(file).stem().string();
    rows[stem] = row;
  }
  return rows;
}

/// All .nl files in NlDir(), sorted.
inline std::vector<std::string> NlFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(NlDir())) {
    if (e.path().extension() == ".nl") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace slp_nl_test
