// The tree's shape, checked from its sources (docs/development.md, "Modules"):
// folder = module = CMake target = test executable, and each module includes
// only what it may depend on -- controller <- sim <- server, Box2D types never
// leave sim's source files, the store knows rows, not simulation types.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path source_dir = ENDOSWARM_SOURCE_DIR;

struct Include {
  std::string file;  // relative to the source tree
  int line = 0;
  std::string header;
};

// Every #include of the C++ files below `folder` (a path in the source tree),
// leaving out the folders in `except`.
std::vector<Include> includes_below(const std::string& folder,
                                    const std::vector<std::string>& except = {}) {
  static const std::regex include_line(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  std::vector<Include> found;
  for (const auto& entry : fs::recursive_directory_iterator(source_dir / folder)) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension();
    if (ext != ".cpp" && ext != ".hpp" && ext != ".in") continue;
    const std::string relative = fs::relative(entry.path(), source_dir).generic_string();
    bool skipped = false;
    for (const auto& e : except) skipped = skipped || relative.starts_with(e);
    if (skipped) continue;
    std::ifstream in(entry.path());
    std::string text;
    for (int n = 1; std::getline(in, text); ++n) {
      std::smatch m;
      if (std::regex_search(text, m, include_line)) found.push_back({relative, n, m[1].str()});
    }
  }
  EXPECT_FALSE(found.empty()) << folder << " has no includes: is the source tree at " << source_dir;
  return found;
}

// The includes among `includes` whose header starts with one of `forbidden`.
std::vector<std::string> offending(const std::vector<Include>& includes,
                                   const std::vector<std::string>& forbidden) {
  std::vector<std::string> out;
  for (const auto& i : includes)
    for (const auto& f : forbidden)
      if (i.header.starts_with(f))
        out.push_back(i.file + ":" + std::to_string(i.line) + " " + i.header);
  return out;
}

using Offences = std::vector<std::string>;

TEST(Architecture, CoreIncludesOnlyTheStandardLibraryNlohmannJsonAndItself) {
  for (const auto& i : includes_below("controller/core")) {
    const bool allowed = i.header.find('/') == std::string::npos ||  // <vector>, <cmath>, ...
                         i.header.starts_with("nlohmann/") ||
                         i.header.starts_with("endoswarm/core/");
    EXPECT_TRUE(allowed) << i.file << ":" << i.line << " includes " << i.header;
  }
}

TEST(Architecture, TheControllerKnowsNothingOfBox2DSqliteOrHttp) {
  EXPECT_EQ(offending(includes_below("controller", {"controller/core"}),
                      {"box2d/", "sqlite3", "boost/", "spdlog/", "CLI/", "endoswarm/sim/", "store/",
                       "service/", "cli/"}),
            Offences{});
}

TEST(Architecture, TheSimulatorKnowsNothingOfSqliteOrHttp) {
  EXPECT_EQ(offending(includes_below("sim"),
                      {"sqlite3", "boost/", "spdlog/", "CLI/", "store/", "service/", "cli/"}),
            Offences{});
}

TEST(Architecture, Box2DStaysInsideTheSimulatorsSourceFiles) {
  std::vector<Include> outside;
  for (const char* folder : {"controller", "sim/include", "server", "tests/controller",
                             "tests/store", "tests/server", "tests/cli"})
    for (auto& i : includes_below(folder))
      if (i.header.starts_with("box2d/")) outside.push_back(i);
  Offences named;
  for (const auto& i : outside) named.push_back(i.file + ":" + std::to_string(i.line));
  EXPECT_EQ(named, Offences{});
}

TEST(Architecture, TheStoreKnowsRowsNotSimulationTypes) {
  EXPECT_EQ(offending(includes_below("server/store"), {"endoswarm/sim/", "endoswarm/controller/",
                                                       "box2d/", "boost/", "service/", "cli/"}),
            Offences{});
}

TEST(Architecture, TheServiceDoesNotReachIntoTheCli) {
  EXPECT_EQ(offending(includes_below("server/service"), {"cli/", "box2d/"}), Offences{});
}

TEST(Architecture, EveryModuleHasATestFolderOfItsOwn) {
  const std::pair<const char*, const char*> modules[] = {
      {"controller/core", "tests/core"},  {"controller/src", "tests/controller"},
      {"sim/src", "tests/sim"},           {"server/store", "tests/store"},
      {"server/service", "tests/server"}, {"server/cli", "tests/cli"}};
  for (const auto& [module, tests] : modules) {
    EXPECT_TRUE(fs::is_directory(source_dir / module)) << module;
    bool has_test = false;
    for (const auto& entry : fs::directory_iterator(source_dir / tests))
      has_test = has_test || entry.path().filename().string().ends_with("_test.cpp");
    EXPECT_TRUE(has_test) << module << " has no tests in " << tests;
  }
}

}  // namespace
