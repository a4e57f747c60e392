// Shared helpers for the nl tests: where the .nl files are, reference.csv.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <iterator>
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
/// Tests copy (and cut up) the shared .nl files here, so the directory also
/// gets a copy of their README.md: its licence notice travels with copies.
inline std::string ScratchDir(const std::string& name) {
  std::filesystem::path p =
      std::filesystem::path(SLP_BINARY_DIR) / "tests" / "nl_scratch" / name;
  std::filesystem::create_directories(p);
  const std::filesystem::path notice = p / "README.md";
  if (!std::filesystem::exists(notice)) {
    std::error_code ec;
    std::filesystem::copy_file(std::filesystem::path(NlDir()) / "README.md", notice, ec);
  }
  return p.string();
}

/// Writes `text` to ScratchDir(dir)/name and returns the path.
inline std::string WriteScratchFile(const std::string& dir, const std::string& name,
                                    const std::string& text) {
  std::string path = ScratchDir(dir) + "/" + name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

/// The whole file (empty if unreadable).
inline std::string ReadFileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A shared library that is certainly loaded (libstdc++ or libm) and has no
/// slp entry points, found through /proc/self/maps.
inline std::string SomeSharedLibrary() {
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    const auto pos = line.find('/');
    if (pos == std::string::npos) continue;
    const std::string path = line.substr(pos);
    if (path.find("libstdc++.so") != std::string::npos ||
        path.find("libm.so") != std::string::npos) {
      return path;
    }
  }
  return "";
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

// A hand-written .nl model (text format):
// maximize x0^2 + x1^2 + x1  s.t. 1 <= x0 + x1 <= 2 (range),
// x0 - x1 = 0.5 (equality), -1 <= x0 <= 3, x1 >= 0; x0 = (1, 0.5).
inline constexpr const char* kCraftedNl =
    "g3 1 1 0\t# problem crafted\n"
    " 2 2 1 1 1\t# vars, constraints, objectives, ranges, eqns\n"
    " 0 1\t# nonlinear constraints, objectives\n"
    " 0 0\t# network constraints: nonlinear, linear\n"
    " 0 2 0\t# nonlinear vars in constraints, objectives, both\n"
    " 0 0 0 1\t# linear network variables; functions; arith, flags\n"
    " 0 0 0 0 0\t# discrete variables: binary, integer, nonlinear (b,c,o)\n"
    " 4 2\t# nonzeros in Jacobian, gradients\n"
    " 0 0\t# max name lengths: constraints, variables\n"
    " 0 0 0 0 0\t# common exprs: b,c,o,c1,o1\n"
    "C0\nn0\nC1\nn0\n"
    "O0 1\no0\no5\nv0\nn2\no5\nv1\nn2\n"
    "x2\n0 1\n1 0.5\n"
    "r\n0 1 2\n4 0.5\n"
    "b\n0 -1 3\n2 0\n"
    "k1\n2\n"
    "J0 2\n0 1\n1 1\n"
    "J1 2\n0 1\n1 -1\n"
    "G0 2\n0 0\n1 1\n";

}  // namespace slp_nl_test
