// Trace and results.csv downloads are read from the store a page at a time
// (Reply::body_source): the pieces are bounded, their bytes are exactly those
// of one whole read, and a download whose run or experiment is deleted midway
// ends in an error instead of a body that looks whole (issue 22, point 7).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "api_test_support.hpp"
#include "service/csv.hpp"
#include "store/v3_traces.hpp"

namespace endoswarm::service::testing {
namespace {

using nlohmann::json;

constexpr const char* download_glands_json = R"(["energy","hunger"])";

// A store, the API over it, and how to finish a run with given results.
struct Downloads {
  explicit Downloads(const std::string& path)
      : store(path), workers(store, 1, fake_run), api(store, workers, {}) {}

  // Experiment `id`'s runs, claimed and succeeded with `checkpoints` each.
  void succeed_all(int runs, const std::vector<store::CheckpointRow>& checkpoints) {
    for (int i = 0; i < runs; ++i) {
      const auto claimed = store.claim_next_run(1.0);
      ASSERT_TRUE(claimed);
      store::RunOutput output;
      output.gland_names_json = download_glands_json;
      output.checkpoints = checkpoints;
      store.finish_run_succeeded(claimed->run.id, output, 2.0);
    }
  }

  // The pieces of a streamed GET, read one by one as the HTTP server would.
  std::vector<std::string> pieces(const std::string& target) {
    Reply reply = api.reply(Request(http::verb::get, target, 11));
    EXPECT_EQ(reply.response.result(), http::status::ok) << reply.response.body();
    EXPECT_TRUE(reply.body_source) << target << " is not streamed";
    std::vector<std::string> out;
    for (bool more = bool(reply.body_source); more;) {
      std::string piece;
      more = reply.body_source(piece);
      out.push_back(std::move(piece));
    }
    return out;
  }

  store::Store store;
  WorkerPool workers;
  Api api;
};

std::string joined(const std::vector<std::string>& pieces) {
  std::string all;
  for (const auto& piece : pieces) all += piece;
  return all;
}

std::size_t largest(const std::vector<std::string>& pieces) {
  std::size_t most = 0;
  for (const auto& piece : pieces) most = std::max(most, piece.size());
  return most;
}

TEST(Downloads, ATraceOfManyPagesStreamsInBoundedPiecesTheBytesOfOneWholeRead) {
  spdlog::set_level(spdlog::level::warn);
  endoswarm::test::TempDir dir;
  Downloads d(dir.file("db.sqlite"));
  const auto rows = endoswarm::test::varied_trace_rows(3, 3000);
  store_succeeded_traced_run(d.store, rows, download_glands_json);

  // The whole CSV as the rows make it, without the store.
  const auto expected = expected_trace_csv(rows, {"energy", "hunger"});

  const auto csv = d.pieces("/api/runs/1/trace?format=csv");
  EXPECT_EQ(joined(csv), expected);
  EXPECT_GE(csv.size(), 4u) << "9000 rows in pages of about 2048";
  EXPECT_LT(largest(csv), 512u * 1024) << "one piece is one page, not the trace";

  // JSON: the same rows, in order, over the same pages.
  const auto body = json::parse(joined(d.pieces("/api/runs/1/trace")));
  ASSERT_EQ(body["rows"].size(), rows.size());
  EXPECT_EQ(body["rows"][4500][0].get<double>(), rows[4500].t_s);
  EXPECT_EQ(body["rows"][4500][1].get<int>(), rows[4500].robot);
  EXPECT_EQ(body,
            json::parse(d.api.handle(Request(http::verb::get, "/api/runs/1/trace", 11)).body()));

  // A robot and a time window that span pages: exactly its rows.
  const auto window = json::parse(
      joined(d.pieces("/api/runs/1/trace?robot=2&from_s=" + std::to_string(rows[30].t_s) +
                      "&to_s=" + std::to_string(rows[8900].t_s))));
  std::size_t in_window = 0;
  for (const auto& row : rows)
    if (row.robot == 2 && row.t_s >= rows[30].t_s && row.t_s <= rows[8900].t_s) ++in_window;
  EXPECT_EQ(window["rows"].size(), in_window);
  EXPECT_GT(in_window, 2000u);
}

TEST(Downloads, ARunDeletedDuringItsTraceDownloadEndsItInAnErrorNotAShortBody) {
  spdlog::set_level(spdlog::level::warn);
  endoswarm::test::TempDir dir;
  Downloads d(dir.file("db.sqlite"));
  store_succeeded_traced_run(d.store, endoswarm::test::varied_trace_rows(3, 3000),
                             download_glands_json);

  Reply reply = d.api.reply(Request(http::verb::get, "/api/runs/1/trace?format=csv", 11));
  ASSERT_TRUE(reply.body_source);
  std::string piece;
  ASSERT_TRUE(reply.body_source(piece)) << "the first page is not the last";
  ASSERT_EQ(d.store.delete_experiment(1), store::DeleteOutcome::deleted);
  EXPECT_THROW(
      {
        for (int i = 0; i < 100 && reply.body_source(piece);) ++i;
      },
      std::runtime_error);
}

TEST(Downloads, ResultsCsvOfManyPagesHasEveryCheckpointInRunOrder) {
  spdlog::set_level(spdlog::level::warn);
  endoswarm::test::TempDir dir;
  Downloads d(dir.file("db.sqlite"));
  // 30 runs (robots 1..3 x 10 repetitions) x 100 checkpoints: 3000 rows.
  std::vector<store::NewRun> runs;
  for (int robots = 3; robots >= 1; --robots)
    for (int repetition = 0; repetition < 10; ++repetition)
      runs.push_back({robots, repetition, std::uint64_t(100 * robots + repetition)});
  const auto id = d.store.create_experiment("many", "{}", runs, 1.0);
  std::vector<store::CheckpointRow> checkpoints;
  for (int i = 0; i < 100; ++i) checkpoints.push_back({10.0 * (i + 1), i % 20, "[1,2,3]"});
  d.succeed_all(30, checkpoints);

  const auto pieces = d.pieces("/api/experiments/" + std::to_string(id) + "/results.csv");
  EXPECT_GE(pieces.size(), 2u);
  const auto csv = joined(pieces);
  std::vector<std::string> lines;
  for (std::size_t start = 0, end; start < csv.size(); start = end + 1) {
    end = csv.find('\n', start);
    lines.push_back(csv.substr(start, end - start));
  }
  ASSERT_EQ(lines.size(), 3001u);
  EXPECT_EQ(lines[0],
            "experiment_id,run_id,robots,repetition,seed,t_s,collected,collected_per_robot,"
            "per_robot");
  // Ordered by robots, repetition, t_s, with nothing repeated at page edges.
  std::tuple<int, int, double> previous{0, -1, 0.0};
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream line(lines[i]);
    for (std::string cell; std::getline(line, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 9u) << lines[i];
    const std::tuple<int, int, double> key{std::stoi(cells[2]), std::stoi(cells[3]),
                                           std::stod(cells[5])};
    EXPECT_LT(previous, key) << "line " << i;
    previous = key;
    EXPECT_EQ(cells[8], "1;2;3");
  }
  EXPECT_EQ(std::get<0>(previous), 3);
  EXPECT_EQ(std::get<1>(previous), 9);
  EXPECT_EQ(std::get<2>(previous), 1000.0);
}

}  // namespace
}  // namespace endoswarm::service::testing
