// Packed trace samples (schema version 4): every robot's record read back
// exactly, the documented byte layout, reading one robot, the 255 limits,
// malformed BLOBs refused, and endoswarm_pack_trace in a real database.
#include "store/trace_samples.hpp"

#include <gmock/gmock.h>

#include <cstring>

#include "store/sqlite.hpp"
#include "store/temp_dir.hpp"
#include "store/v3_traces.hpp"

namespace endoswarm::store {
namespace {

using ::testing::HasSubstr;

// The sample packed from `rows`, in their order.
std::string packed_sample(std::span<const TraceRowData> rows) {
  std::string blob;
  begin_trace_sample(blob);
  for (const auto& row : rows) append_trace_robot(blob, row);
  return blob;
}

// The rows read back from `blob` (taken at `t_s`), for `only_robot` or all.
std::vector<TraceRowData> unpacked_sample(double t_s, std::string_view blob,
                                          std::optional<int> only_robot = std::nullopt) {
  std::vector<TraceRowData> rows;
  TraceRowData scratch;
  for_each_trace_robot(t_s, blob, only_robot, scratch,
                       [&](const TraceRowData& row) { rows.push_back(row); });
  return rows;
}

template <class T>
T read_at(const std::string& blob, std::size_t offset) {
  T value;
  std::memcpy(&value, blob.data() + offset, sizeof(T));
  return value;
}

// Sample 3 (t_s 1.5) of three robots from varied_trace_rows.
std::vector<TraceRowData> third_sample() {
  const auto rows = endoswarm::test::varied_trace_rows(3, 4);
  return {rows.begin() + 9, rows.end()};
}

TEST(TraceSamples, ReadBackEveryRobotExactly) {
  const auto rows = third_sample();
  ASSERT_EQ(rows[0].t_s, 1.5);
  EXPECT_EQ(unpacked_sample(1.5, packed_sample(rows)), rows);
  // Each robot on its own: all flag combinations, empty names and gland lists.
  for (int flags = 0; flags < 8; ++flags) {
    TraceRowData row;
    row.t_s = 2.0;
    row.robot = flags;
    row.carrying = flags & 1;
    row.beacon = flags & 2;
    row.crashed = flags & 4;
    const std::vector<TraceRowData> one = {row};
    EXPECT_EQ(unpacked_sample(2.0, packed_sample(one)), one) << "flags " << flags;
  }
}

TEST(TraceSamples, HaveTheDocumentedLittleEndianLayout) {
  TraceRowData row;
  row.robot = 258;
  row.x_m = 1.5;
  row.battery = 0.25;
  row.carrying = true;
  row.crashed = true;
  row.behaviour = "drop";
  row.activation = {0.5};
  row.concentration = {};
  const std::string blob = packed_sample(std::vector<TraceRowData>{row});
  ASSERT_EQ(blob.size(), 1u + 4 + 5 * 8 + 1 + (1 + 4) + (1 + 8) + 1);
  EXPECT_EQ(blob[0], 1);  // the format byte
  EXPECT_EQ(blob.substr(1, 4), std::string("\x02\x01\x00\x00", 4));
  EXPECT_EQ(read_at<double>(blob, 5), 1.5);
  EXPECT_EQ(read_at<double>(blob, 5 + 4 * 8), 0.25);
  EXPECT_EQ(blob[45], 1 | 4);  // carrying, crashed
  EXPECT_EQ(blob.substr(46, 5),
            "\x04"
            "drop");
  EXPECT_EQ(blob[51], 1);
  EXPECT_EQ(read_at<double>(blob, 52), 0.5);
  EXPECT_EQ(blob[60], 0);
}

TEST(TraceSamples, OnlyRobotReadsThatRobotsRecordAlone) {
  const auto rows = third_sample();
  const auto blob = packed_sample(rows);
  EXPECT_EQ(unpacked_sample(1.5, blob, 1), std::vector<TraceRowData>{rows[1]});
  EXPECT_EQ(unpacked_sample(1.5, blob, 2), std::vector<TraceRowData>{rows[2]});
  EXPECT_TRUE(unpacked_sample(1.5, blob, 7).empty());
}

TEST(TraceSamples, RefuseNamesAndGlandListsLongerThan255) {
  TraceRowData row;
  std::string blob;
  row.behaviour = std::string(255, 'b');
  row.activation.assign(255, 0.5);
  EXPECT_NO_THROW(append_trace_robot(blob, row));
  row.behaviour = std::string(256, 'b');
  EXPECT_THROW(append_trace_robot(blob, row), StoreError);
  row.behaviour.clear();
  row.concentration.assign(256, 0.5);
  EXPECT_THROW(append_trace_robot(blob, row), StoreError);
}

TEST(TraceSamples, MalformedBlobsAreRefused) {
  const auto blob = packed_sample(third_sample());
  const auto error_of = [](std::string_view bad) -> std::string {
    try {
      unpacked_sample(0, bad);
    } catch (const StoreError& error) {
      return error.what();
    }
    return "accepted";
  };
  EXPECT_THAT(error_of(std::string_view(blob).substr(0, blob.size() - 1)), HasSubstr("truncated"));
  EXPECT_THAT(error_of(""), HasSubstr("truncated"));
  EXPECT_THAT(error_of("\x02"), HasSubstr("unknown format"));
  EXPECT_TRUE(unpacked_sample(0, "\x01").empty());
}

TEST(TraceSamples, PackTraceAggregatePacksVersion3RowsInRobotOrder) {
  endoswarm::test::TempDir dir;
  Connection connection(dir.file("v3.db"), OpenMode::read_write_create);
  register_trace_functions(connection.handle());
  connection.exec(
      "CREATE TABLE traces (run_id INTEGER, t_s REAL, robot INTEGER, x_m REAL, y_m REAL, "
      "theta_rad REAL, speed_mps REAL, battery REAL, carrying INTEGER, behaviour TEXT, "
      "activation BLOB, concentration BLOB, beacon INTEGER, crashed INTEGER, "
      "PRIMARY KEY (run_id, t_s, robot))");
  const auto rows = third_sample();
  // Stored out of robot order: 2, 0, 1.
  endoswarm::test::insert_v3_trace_rows(connection, 1,
                                        std::vector<TraceRowData>{rows[2], rows[0], rows[1]});
  auto pack = connection.prepare(
      "SELECT endoswarm_pack_trace(robot, x_m, y_m, theta_rad, speed_mps, battery, carrying, "
      "beacon, crashed, behaviour, activation, concentration) FROM "
      "(SELECT * FROM traces WHERE run_id = ? ORDER BY rowid DESC)");
  pack->bind(1, 1);
  ASSERT_TRUE(pack->step());
  EXPECT_EQ(std::string(pack->blob(0)), packed_sample(rows));
  EXPECT_EQ(unpacked_sample(1.5, pack->blob(0)), rows);
  // No rows: a sample of no robots.
  auto none = connection.prepare(
      "SELECT endoswarm_pack_trace(robot, x_m, y_m, theta_rad, speed_mps, battery, carrying, "
      "beacon, crashed, behaviour, activation, concentration) FROM traces WHERE run_id = 2");
  ASSERT_TRUE(none->step());
  EXPECT_EQ(std::string(none->blob(0)), "\x01");
}

}  // namespace
}  // namespace endoswarm::store
