// The statistics `endoswarm sweep` prints (table, --json, --csv), shared with
// `endoswarm collect`, which prints the same report for the results of a plan
// run elsewhere: the same runs give the same report, whoever ran them.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/run.hpp"

namespace endoswarm::cli {

/// One finished run; `checkpoints` align with the experiment's checkpoints_s.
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
/// `spec` is what was swept (the report's header), `scenario` the scenario as
/// the user named it (a built-in name or a file).
nlohmann::json sweep_json(const sim::ExperimentSpec& spec, const std::string& scenario,
                          const std::vector<SweepRun>& runs, double wall_s);

/// Prints the report in `format`.
void print_sweep_report(std::ostream& out, ReportFormat format, const sim::ExperimentSpec& spec,
                        const std::string& scenario, const std::vector<SweepRun>& runs,
                        double wall_s);

}  // namespace endoswarm::cli
