// Fuzzes the experiment request validator (POST /api/experiments bodies): any
// bytes either fail to parse as JSON, are rejected with a ValidationError, or give
// a configuration that survives the store round trip and expands into its runs.
// Any other exception, a sanitizer report or a broken invariant is a crash.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "service/experiment_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto body = nlohmann::json::parse(data, data + size, nullptr, false);
  if (body.is_discarded()) return 0;
  endoswarm::service::ExperimentConfig config;
  try {
    config = endoswarm::service::parse_experiment_request(body);
  } catch (const endoswarm::ValidationError& error) {
    if (error.problems().empty()) std::abort();  // a rejection must name a problem
    return 0;
  }
  // What is stored reads back as the same configuration.
  const auto stored = endoswarm::service::to_json(config);
  const auto again = endoswarm::service::config_from_json(stored);
  if (endoswarm::service::to_json(again) != stored) std::abort();
  if (endoswarm::service::expand_runs(config).size() != config.run_count()) std::abort();
  return 0;
}
