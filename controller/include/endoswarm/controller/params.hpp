// Controller parameters: one versioned JSON file (controller/params/default.json)
// holding network sizes and weights, alpha and beta of every gland, gland
// activation settings, fixed-action-pattern thresholds and success
// probabilities. Loading validates every field and reports every problem with
// its JSON path.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "endoswarm/controller/problems.hpp"

namespace endoswarm::controller {

struct Params;  // defined by the controller implementation (params.hpp grows it)

/// Parses and validates a parameter document; throws ValidationError listing
/// every problem (JSON pointer paths such as "/glands/2/beta").
std::shared_ptr<const Params> load_params(const nlohmann::json& document);

/// The built-in controller/params/default.json, parsed once.
const std::shared_ptr<const Params>& default_params();

/// The built-in default.json as a JSON document.
const nlohmann::json& default_params_json();

/// default.json with `overrides` applied as an RFC 7386 merge patch, validated.
std::shared_ptr<const Params> params_with_overrides(const nlohmann::json& overrides);

/// The gland names in parameter-file order (trace columns a_NAME, c_NAME).
std::vector<std::string> gland_names(const Params& params);

/// The document the parameters were loaded from (for storing with a run).
const nlohmann::json& params_document(const Params& params);

}  // namespace endoswarm::controller
