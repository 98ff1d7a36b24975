// Traces as schema version 3 stored them (one row per robot and sample in the
// `traces` table), for the tests that migrate such a database (store and
// service tests), and a varied set of rows to store.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "store/rows.hpp"
#include "store/sqlite.hpp"

namespace endoswarm::test {

/// Inserts `rows` of run `run_id` as the version-3 store wrote them.
inline void insert_v3_trace_rows(store::Connection& connection, std::int64_t run_id,
                                 std::span<const store::TraceRowData> rows) {
  store::WriteTransaction transaction(connection);
  auto insert = connection.prepare(
      "INSERT OR REPLACE INTO traces (run_id, t_s, robot, x_m, y_m, theta_rad, speed_mps, "
      "battery, carrying, behaviour, activation, concentration, beacon, crashed) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  for (const auto& row : rows) {
    insert->bind(1, run_id).bind(2, row.t_s).bind(3, row.robot).bind(4, row.x_m);
    insert->bind(5, row.y_m).bind(6, row.theta_rad).bind(7, row.speed_mps).bind(8, row.battery);
    insert->bind(9, row.carrying ? 1 : 0).bind(10, row.behaviour);
    insert->bind_blob(11, row.activation.data(), row.activation.size() * sizeof(double));
    insert->bind_blob(12, row.concentration.data(), row.concentration.size() * sizeof(double));
    insert->bind(13, row.beacon ? 1 : 0).bind(14, row.crashed ? 1 : 0);
    insert->run();
  }
  transaction.commit();
}

/// `samples` samples 0.5 s apart of `robots` robots, in (t_s, robot) order, with
/// values that need every digit (thirds, tiny and large numbers), flags and
/// behaviours that change, and two glands.
inline std::vector<store::TraceRowData> varied_trace_rows(int robots, int samples) {
  const char* behaviours[] = {"networks", "recharge", "escape", "search_bin"};
  std::vector<store::TraceRowData> rows;
  for (int sample = 0; sample < samples; ++sample)
    for (int robot = 0; robot < robots; ++robot) {
      store::TraceRowData row;
      row.t_s = sample * 0.5;
      row.robot = robot;
      row.x_m = sample / 3.0 + robot;
      row.y_m = -1.0 / (robot + 7) - sample * 1e-9;
      row.theta_rad = 3.141592653589793 * (sample % 5) / 7.0;
      row.speed_mps = sample % 4 == 0 ? 0.0 : 0.3 + 1e-17 * sample;
      row.battery = 1.0 - sample * 0.001 - robot * 1e-300;
      row.carrying = (sample + robot) % 3 == 0;
      row.beacon = sample % 2 == 1;
      row.crashed = robot == robots - 1 && sample > samples / 2;
      row.behaviour = behaviours[(sample / 2 + robot) % 4];
      row.activation = {0.1 * robot, 1.0 / (sample + 3)};
      row.concentration = {2.5e10 + sample, 1.0 / 3.0 - robot};
      rows.push_back(row);
    }
  return rows;
}

}  // namespace endoswarm::test
