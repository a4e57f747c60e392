// Every file of fuzz/corpus and fuzz/crashers through the fuzz entry
// functions, without libFuzzer (issue #8). A finding aborts (or throws
// something other than PathError / NlError), which fails this test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_entries.h"

namespace {

namespace fs = std::filesystem;

std::vector<fs::path> Files(const std::string& kind) {
  std::vector<fs::path> files;
  for (const char* top : {"corpus", "crashers"}) {
    const fs::path dir = fs::path(SLP_SOURCE_DIR) / "fuzz" / top / kind;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.' &&
          e.path().filename() != "README.md")
        files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> Bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(FuzzCorpus, Path) {
  const auto files = Files("path");
  EXPECT_GT(files.size(), 3u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const auto b = Bytes(f);
    EXPECT_EQ(slp_fuzz::FuzzPathJson(b.data(), b.size()), 0);
  }
}

TEST(FuzzCorpus, Nl) {
  const auto files = Files("nl");
  EXPECT_GT(files.size(), 3u);
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const auto b = Bytes(f);
    EXPECT_EQ(slp_fuzz::FuzzNlFile(b.data(), b.size()), 0);
  }
}

}  // namespace
