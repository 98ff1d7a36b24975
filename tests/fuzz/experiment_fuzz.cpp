// Fuzzes the experiment reader (sim::from_json, what POST /api/experiments
// bodies go through): any bytes either fail to parse as JSON, are rejected with
// a ValidationError, or give an experiment that survives the store round trip
// and expands into its runs. Any other exception, a sanitizer report or a
// broken invariant is a crash.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/experiment.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto body = nlohmann::json::parse(data, data + size, nullptr, false);
  if (body.is_discarded()) return 0;
  endoswarm::sim::ExperimentSpec spec;
  try {
    spec = endoswarm::sim::from_json(body, endoswarm::sim::request_limits);
  } catch (const endoswarm::ValidationError& error) {
    if (error.problems().empty()) std::abort();  // a rejection must name a problem
    return 0;
  }
  // What is stored reads back as the same experiment, and it is valid.
  const auto stored = endoswarm::sim::to_json(spec);
  const auto again = endoswarm::sim::from_stored_json(stored);
  if (endoswarm::sim::to_json(again) != stored) std::abort();
  if (!endoswarm::sim::validate(again, endoswarm::sim::request_limits).empty()) std::abort();
  if (endoswarm::sim::expand(spec).size() != spec.run_count()) std::abort();
  return 0;
}
