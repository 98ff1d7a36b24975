// The statistics `endoswarm sweep` prints (table, --json, --csv), shared with
// `endoswarm collect`, which prints the same report for the results of a plan
// run elsewhere: the same runs give the same report, whoever ran them.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/run.hpp"

namespace endoswarm::cli {

/// What was swept (the report's header).
struct SweepHeader {
  std::string scenario;
  /// Sorted, without repeats.
  std::vector<int> robot_counts;
  int runs = 0;  // repetitions per robot count
  double duration_s = 0;
  std::uint64_t seed = 0;
  std::vector<double> checkpoints_s;
};

/// One finished run; `checkpoints` align with SweepHeader::checkpoints_s.
struct SweepRun {
  int robots = 0;
  int repetition = 0;
  std::uint64_t seed = 0;
  std::vector<sim::Checkpoint> checkpoints;
  int crashes = 0;
};

enum class ReportFormat { table, json, csv };

/// The --json document: header, per robot count the boxplots at each checkpoint
/// and every run, then wall_s and real_time_factor.
nlohmann::json sweep_json(const SweepHeader& header, const std::vector<SweepRun>& runs,
                          double wall_s);

/// Prints the report in `format`.
void print_sweep_report(std::ostream& out, ReportFormat format, const SweepHeader& header,
                        const std::vector<SweepRun>& runs, double wall_s);

}  // namespace endoswarm::cli
