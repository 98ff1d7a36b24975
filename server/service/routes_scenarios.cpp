// Scenarios, controller parameters and their schema, and the OpenAPI document.
#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/core/embedded.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/routes.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::service::data)

namespace endoswarm::service {
namespace {
using nlohmann::json;
}  // namespace

Reply Routes::list_scenarios() {
  json list = json::array();
  for (const auto& name : sim::builtin_scenario_names()) {
    json entry = {{"name", name}, {"link", "/api/scenarios/" + name}};
    if (const auto scenario = sim::find_builtin_scenario(name)) {
      const auto& document = sim::scenario_document(*scenario);
      if (document.contains("description")) entry["description"] = document["description"];
    }
    list.push_back(std::move(entry));
  }
  return json_response(request_, json{{"scenarios", list}});
}

Reply Routes::get_scenario() {
  const auto& name = target_.segments[2];
  const auto scenario = sim::find_builtin_scenario(name);
  if (!scenario) not_found("scenario '" + name + "'");
  json body = sim::scenario_document(*scenario);
  if (body.is_object() && !body.contains("name")) body["name"] = name;
  return json_response(request_, body);
}

Reply Routes::default_params() {
  return json_response(request_, controller::default_params_json());
}

Reply Routes::params_schema() {
  return json_response(request_, controller::params_schema());
}

Reply Routes::openapi() {
  const auto document = find_embedded(data::embedded_files(), "openapi.json");
  if (!document) not_found("the OpenAPI document");
  return json_response(request_, http::status::ok, std::string(*document));
}

}  // namespace endoswarm::service
