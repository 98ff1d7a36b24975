// The README's curl session, as written: extracted from README.md, run by bash
// against a real `endoswarm serve` on a loopback port, and checked to print the
// whole results CSV. If the README drifts from what works, this fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;

// The first ```sh block after `heading` in `markdown`.
std::string shell_block_after(const std::string& markdown, const std::string& heading) {
  const auto at = markdown.find("\n" + heading + "\n");
  if (at == std::string::npos) return {};
  const std::string fence = "```sh\n";
  const auto open = markdown.find(fence, at);
  if (open == std::string::npos) return {};
  const auto body = open + fence.size();
  const auto close = markdown.find("\n```", body);
  if (close == std::string::npos) return {};
  return markdown.substr(body, close - body + 1);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(Readme, TheCurlSessionAsWrittenPrintsTheWholeCsv) {
  const auto readme = read_bytes(std::string(ENDOSWARM_SOURCE_DIR) + "/README.md");
  auto script = shell_block_after(readme, "## A curl session");
  ASSERT_FALSE(script.empty()) << "README.md has no ```sh block under '## A curl session'";

  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "2"}, dir.file("log"));
  // The one change: the README's address becomes this server's ephemeral port.
  const std::string address = "API=http://127.0.0.1:8080\n";
  const auto at = script.find(address);
  ASSERT_NE(at, std::string::npos) << "the session no longer starts with " << address << script;
  script.replace(at, address.size(),
                 "API=http://127.0.0.1:" + std::to_string(server.port()) + "\n");
  write_bytes(dir.file("session.sh"), script);

  const auto result = run_process({"/bin/bash", dir.file("session.sh")});
  ASSERT_EQ(result.status, 0) << result.err;

  // The experiment the session submitted has finished, and the CSV it printed
  // last is the whole one: a row per run and checkpoint.
  const auto experiments = server.get("/api/experiments").json();
  ASSERT_EQ(experiments["experiments"].size(), 1u) << experiments.dump();
  const auto& experiment = experiments["experiments"][0];
  EXPECT_EQ(experiment["status"], "succeeded") << experiment.dump();
  const auto& config = experiment["config"];
  const auto expected_rows = config["robot_counts"].size() *
                             config["runs_per_count"].get<std::size_t>() *
                             config["checkpoints_s"].size();
  EXPECT_EQ(expected_rows, 30u) << "the README's experiment changed: update this test";

  const auto printed = lines_of(result.out);
  const auto header = std::find_if(printed.begin(), printed.end(), [](const std::string& line) {
    return line.rfind("experiment_id,run_id,", 0) == 0;
  });
  ASSERT_NE(header, printed.end()) << result.out;
  const std::vector<std::string> rows(header + 1, printed.end());
  EXPECT_EQ(rows.size(), expected_rows) << result.out;
  const auto id = std::to_string(experiment["id"].get<std::int64_t>());
  const auto csv = server.get("/api/experiments/" + id + "/results.csv").body;
  EXPECT_EQ(std::vector<std::string>(header, printed.end()), lines_of(csv));
  // What it printed while polling ends with the finished status.
  EXPECT_NE(result.out.find("succeeded 15 of 15"), std::string::npos) << result.out;
}

}  // namespace
}  // namespace endoswarm::test
