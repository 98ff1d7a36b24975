// Trace samples as stored since schema version 4 (migrations/0004): one row per
// (run, sample time) whose `robots` BLOB packs every robot's state at that time.
// One INSERT per sample instead of one per robot and sample is what makes
// tracing cheap (docs/api.md, "Tracing").
//
// The BLOB, little-endian: a format byte (1), then one record per robot in
// robot order:
//   int32 robot; float64 x_m, y_m, theta_rad, speed_mps, battery;
//   uint8 flags (1 carrying, 2 beacon, 4 crashed);
//   uint8 n, n bytes of behaviour name;
//   uint8 n, n float64 activations; uint8 n, n float64 concentrations.
#pragma once

#include <sqlite3.h>

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "store/rows.hpp"

namespace endoswarm::store {

/// Starts a packed sample in `blob` (clears it and writes the format byte).
void begin_trace_sample(std::string& blob);
/// Appends one robot's record; throws StoreError when a name or a gland list
/// is longer than 255.
void append_trace_robot(std::string& blob, const TraceRowData& row);

/// Calls `row` for each robot record of the packed sample taken at `t_s`, in
/// stored order, or only for robot `only_robot` when given. `scratch` holds the
/// row passed to `row` (reused to avoid allocations). Throws StoreError when
/// the BLOB is malformed.
void for_each_trace_robot(double t_s, std::string_view blob, std::optional<int> only_robot,
                          TraceRowData& scratch,
                          const std::function<void(const TraceRowData&)>& row);

/// Registers on `db` the aggregate endoswarm_pack_trace(robot, x_m, y_m,
/// theta_rad, speed_mps, battery, carrying, beacon, crashed, behaviour,
/// activation, concentration) that packs the one-row-per-robot traces of
/// schema version 3 into one sample (used by migration 0004).
void register_trace_functions(sqlite3* db);

}  // namespace endoswarm::store
