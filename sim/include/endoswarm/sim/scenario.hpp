// Scenarios are data (sim/scenarios/*.json, schema in docs/scenarios.md):
// arena, obstacles, bin, chargers, rubbish placement, start area, and the robot,
// sensor and battery settings. Validated on load with every problem listed.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "endoswarm/core/problems.hpp"

namespace endoswarm::sim {

struct Scenario;  // defined by the sim implementation

/// Parses and validates a scenario document; throws ValidationError.
std::shared_ptr<const Scenario> load_scenario(const nlohmann::json& document);

/// Names of the scenarios compiled into the binary ("world1", "world2", ...).
std::vector<std::string> builtin_scenario_names();

/// A built-in scenario by name, or nullptr when there is none by that name.
std::shared_ptr<const Scenario> find_builtin_scenario(std::string_view name);

/// A built-in scenario's name or the path of a scenario file (a regular, readable
/// file of at most 4 MiB); throws ValidationError naming `flag` otherwise.
std::shared_ptr<const Scenario> resolve_scenario(std::string_view name_or_path,
                                                 std::string_view flag = "--scenario");

/// Reads and parses a JSON file (a regular file of at most `max_bytes`); throws
/// ValidationError with `flag` as the problem's path when it cannot.
nlohmann::json read_json_file(const std::string& path, std::string_view flag,
                              std::size_t max_bytes = 4u << 20);

/// The scenario's name.
const std::string& scenario_name(const Scenario& scenario);

/// The scenario document as loaded (geometry and settings, for the API).
const nlohmann::json& scenario_document(const Scenario& scenario);

}  // namespace endoswarm::sim
