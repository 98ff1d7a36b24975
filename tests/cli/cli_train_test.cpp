// `endoswarm train --out FILE` regenerates controller/params/default.json byte
// for byte and prints each network's losses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/run_process.hpp"

namespace {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream contents;
  contents << file.rdbuf();
  return contents.str();
}

TEST(CliTrain, RegeneratesTheDefaultParameterFileByteForByte) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("endoswarm_train_" + std::to_string(::getpid()) + ".json");
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "train", "--out", out.string()});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string written = read_file(out);
  std::filesystem::remove(out);
  const std::string stored =
      read_file(std::filesystem::path(ENDOSWARM_SOURCE_DIR) / "controller/params/default.json");
  ASSERT_FALSE(stored.empty());
  EXPECT_TRUE(written == stored) << "endoswarm train output differs from default.json";
  const auto summary = nlohmann::json::parse(r.out);
  for (const char* name :
       {"obstacle_avoid", "separation", "cohesion", "seek_rubbish", "seek_power", "seek_bin"}) {
    const auto& n = summary.at("networks").at(name);
    EXPECT_LT(n.at("final_loss").get<double>(), 0.01) << name;
    EXPECT_LT(n.at("final_loss").get<double>(), n.at("initial_loss").get<double>()) << name;
  }
}

TEST(CliTrain, RequiresOut) {
  const auto r = endoswarm::test::run_process({ENDOSWARM_EXE, "train"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

TEST(CliTrain, UnwritableOutFailsWithStatusOne) {
  const auto r = endoswarm::test::run_process(
      {ENDOSWARM_EXE, "train", "--out", "/nonexistent-dir/params.json"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
}

}  // namespace
