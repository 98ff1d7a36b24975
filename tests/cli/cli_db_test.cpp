// `endoswarm db` and the start-up check through the real executable: a damaged
// file is refused untouched (exit 2), `db check` finds what is wrong, `db
// backup` copies a file in use into one that serves the same data, and `db
// vacuum` refuses a file a server holds.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>

#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// Overwrites the last page of `db` (a table or index page of the schema) with
// garbage, as a bad sector or a stray write would.
void damage_last_page(const std::string& db) {
  constexpr std::size_t page_bytes = 4096;
  const auto size = std::filesystem::file_size(db);
  ASSERT_GE(size, 4 * page_bytes);
  std::fstream file(db, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(size - page_bytes));
  const std::string garbage(page_bytes, '\xab');
  file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
}

TEST(Db, ADamagedFileIsRefusedUntouchedAndCheckSaysWhy) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  ASSERT_EQ(endoswarm({"migrate", "--db", db}).status, 0);
  damage_last_page(db);
  const auto damaged_bytes = read_bytes(db);
  for (const auto& extra : {std::vector<std::string>{}, std::vector<std::string>{"--check-db"}}) {
    std::vector<std::string> args = {"serve", "--port", "0", "--db", db, "--web-root", ""};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto refused = endoswarm(args);
    EXPECT_EQ(refused.status, 2) << refused.err;
    EXPECT_NE(refused.err.find("it is damaged (PRAGMA "), std::string::npos) << refused.err;
    EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  }
  EXPECT_EQ(endoswarm({"migrate", "--db", db}).status, 2);
  EXPECT_EQ(read_bytes(db), damaged_bytes) << "the damaged file was written to";
  for (const auto& quick : {std::vector<std::string>{}, std::vector<std::string>{"--quick"}}) {
    std::vector<std::string> args = {"db", "check", "--db", db};
    args.insert(args.end(), quick.begin(), quick.end());
    const auto checked = endoswarm(args);
    EXPECT_EQ(checked.status, 1) << checked.out << checked.err;
    EXPECT_NE(checked.out.find(": damaged\n"), std::string::npos) << checked.out;
  }
  EXPECT_EQ(read_bytes(db), damaged_bytes);
  const auto missing = endoswarm({"db", "check", "--db", dir.file("none.sqlite")});
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("none.sqlite")));
}

TEST(Db, ABackupTakenWhileServingServesTheSameData) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  const auto copy = dir.file("copy.sqlite");
  ServerProcess server({"--db", db, "--workers", "1", "--web-root", ""}, dir.file("log"));
  const json request = {{"scenario", "world1"}, {"robot_counts", {1, 2}},   {"runs_per_count", 1},
                        {"duration_s", 20},     {"checkpoints_s", {10, 20}}, {"seed", 3},
                        {"trace_interval_s", 1}};
  const auto id = server.post("/api/experiments", request).json()["id"].get<std::int64_t>();
  const auto finished = wait_for_experiment(server, id);
  ASSERT_EQ(finished["status"], "succeeded");
  const auto backed_up = endoswarm({"db", "backup", "--db", db, "--to", copy});
  ASSERT_EQ(backed_up.status, 0) << backed_up.err;
  EXPECT_EQ(backed_up.out.rfind("backed up ", 0), 0u) << backed_up.out;
  const auto checked = endoswarm({"db", "check", "--db", copy});
  EXPECT_EQ(checked.status, 0) << checked.out;
  EXPECT_EQ(endoswarm({"db", "backup", "--db", db, "--to", copy}).status, 2);  // exists
  // The vacuum of a file in use is refused, naming the server.
  const auto vacuum = endoswarm({"db", "vacuum", "--db", db});
  EXPECT_EQ(vacuum.status, 2) << vacuum.err;
  EXPECT_NE(vacuum.err.find("(PID " + std::to_string(server.pid()) + ")"), std::string::npos)
      << vacuum.err;
  const auto run = server.get("/api/runs/2/trace?format=csv").body;
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30s), 0);
  // The copy serves what the original did.
  ServerProcess restored({"--db", copy, "--workers", "1", "--web-root", ""}, dir.file("log2"));
  EXPECT_EQ(restored.get("/api/experiments/" + std::to_string(id)).json(), finished);
  EXPECT_EQ(restored.get("/api/runs/2/trace?format=csv").body, run);
  restored.signal(SIGTERM);
  ASSERT_EQ(restored.wait(30s), 0);
  const auto vacuumed = endoswarm({"db", "vacuum", "--db", copy});
  EXPECT_EQ(vacuumed.status, 0) << vacuumed.err;
  EXPECT_EQ(endoswarm({"db", "check", "--db", copy}).status, 0);
}

}  // namespace
}  // namespace endoswarm::test
