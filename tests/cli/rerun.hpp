// `endoswarm run` for one run of a served experiment: the result the service's
// run must equal (same scenario, robots, seed, duration and checkpoints).
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/run_process.hpp"

namespace endoswarm::test {

/// [300, 1200] -> "300,1200", as --checkpoints takes it.
inline std::string number_list(const nlohmann::json& values) {
  std::string text;
  for (const auto& v : values) {
    if (!text.empty()) text.push_back(',');
    text += v.dump();
  }
  return text;
}

/// Runs `endoswarm run` for `run` (robots, seed) of the experiment `config`;
/// with `trace_csv`, also writes its trace at the experiment's trace interval.
inline nlohmann::json rerun(const nlohmann::json& config, const nlohmann::json& run,
                            const std::string& trace_csv = "") {
  std::vector<std::string> argv = {ENDOSWARM_EXE,   "run",
                                   "--scenario",    config["scenario"].get<std::string>(),
                                   "--robots",      run["robots"].dump(),
                                   "--seed",        run["seed"].dump(),
                                   "--duration",    config["duration_s"].dump(),
                                   "--checkpoints", number_list(config["checkpoints_s"])};
  if (!trace_csv.empty()) {
    argv.insert(argv.end(),
                {"--trace-csv", trace_csv, "--trace-interval", config["trace_interval_s"].dump()});
  }
  const auto result = run_process(argv);
  EXPECT_EQ(result.status, 0) << result.err;
  return nlohmann::json::parse(result.out);
}

}  // namespace endoswarm::test
