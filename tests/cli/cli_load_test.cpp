// Load against a real `endoswarm serve` child (issue 8): a thousand experiments
// submitted at once by twenty clients are all stored, once each, and the queue
// drains oldest first. Throughput is printed for the notes, not asserted.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <random>
#include <thread>

#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// "2026-12-14T05:01:02.123Z" as seconds since the epoch.
double unix_seconds(const std::string& iso) {
  std::tm utc{};
  int millis = 0;
  std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &utc.tm_year, &utc.tm_mon, &utc.tm_mday,
              &utc.tm_hour, &utc.tm_min, &utc.tm_sec, &millis);
  utc.tm_year -= 1900;
  utc.tm_mon -= 1;
  return double(timegm(&utc)) + millis / 1000.0;
}

std::vector<json> all_experiments(const ServerProcess& server) {
  std::vector<json> experiments;
  for (std::string cursor;;) {
    std::string target = "/api/experiments?limit=500";
    if (!cursor.empty()) target += "&cursor=" + cursor;
    const auto page = server.get(target).json();
    for (const auto& e : page["experiments"]) experiments.push_back(e);
    if (page["next_cursor"].is_null()) break;
    cursor = page["next_cursor"].get<std::string>();
  }
  return experiments;
}

TEST(Load, AThousandConcurrentSubmissionsAreStoredOnceAndDrainInOrder) {
  TempDir dir;
  ServerProcess server(
      {"--db", dir.file("db.sqlite"), "--workers", "2", "--web-root", "", "--http-threads", "4"},
      dir.file("log"));
  constexpr int clients = 20, each = 50, total = clients * each;
  std::atomic<int> created{0}, refused{0};
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      for (int i = 0; i < each; ++i) {
        // (append: GCC 12's -Wrestrict misfires on "literal" + std::string)
        const auto name =
            std::string("c").append(std::to_string(c)).append("-").append(std::to_string(i));
        const json request = {{"name", name},        {"scenario", "world1"}, {"robot_counts", {1}},
                              {"runs_per_count", 1}, {"duration_s", 1},      {"checkpoints_s", {1}},
                              {"seed", c * each + i}};
        try {
          (server.post("/api/experiments", request).status == 201 ? created : refused)++;
        } catch (const std::exception&) {
          refused++;
        }
      }
    });
  for (auto& thread : threads) thread.join();
  const double submit_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(created, total);
  EXPECT_EQ(refused, 0);

  // Every run done: the queue is empty and no worker is busy.
  ASSERT_TRUE(eventually(
      [&] {
        const auto health = server.get("/api/health").json();
        return health["queue_depth"] == 0 && health["busy_workers"] == 0;
      },
      120s));
  const double drain_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto experiments = all_experiments(server);
  ASSERT_EQ(experiments.size(), std::size_t(total));
  std::map<std::string, int> names;
  for (const auto& e : experiments) {
    ++names[e["name"].get<std::string>()];
    EXPECT_EQ(e["status"], "succeeded") << e.dump();
  }
  EXPECT_EQ(names.size(), std::size_t(total));  // each submission stored once
  // Oldest first: each experiment has one run, and the fair queue claims
  // experiments never served before oldest first. A run's start time
  // is read just before its worker waits for the store's writer lock, so
  // neighbours may be out of order by that wait (milliseconds); anything else
  // than oldest-first (newest first, random) would be off by seconds.
  std::sort(experiments.begin(), experiments.end(),
            [](const json& a, const json& b) { return a["id"] < b["id"]; });
  int out_of_order = 0;
  double latest_start = 0, worst_s = 0;
  for (const auto& e : experiments) {
    const double started = unix_seconds(e["started_at"].get<std::string>());
    worst_s = std::max(worst_s, latest_start - started);
    if (started < latest_start - 0.5) ++out_of_order;
    latest_start = std::max(latest_start, started);
  }
  EXPECT_EQ(out_of_order, 0);
  std::printf(
      "[ measure  ] %d experiments from %d clients: submitted in %.2f s (%.0f/s), all run "
      "after %.2f s; latest start before an older one's by %.3f s\n",
      total, clients, submit_s, total / submit_s, drain_s, worst_s);
  server.signal(SIGTERM);
  EXPECT_EQ(server.wait(30s), 0);
}

}  // namespace
}  // namespace endoswarm::test
