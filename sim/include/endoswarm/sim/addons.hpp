// The add-ons (issue 20): every mechanism of the model that the paper does not
// describe, as a named switch with the paper's reading. Each is a merge patch
// over the parameter document or the scenario document that turns it off;
// controller/params/paper.json and the world1_paper scenario are default.json
// and world1 with all of them off (tests/sim/addons_test.cpp checks that; the
// ring obstacles' patch takes world1_paper's obstacles, so they are written once).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/sim/run.hpp"

namespace endoswarm::sim {

struct AddOn {
  /// Stable name, e.g. "restless_spin".
  std::string name;
  /// What the add-on does in this model.
  std::string description;
  /// The paper's reading, which switching the add-on off restores.
  std::string paper;
  /// Merge patch over the parameter document (null: none).
  nlohmann::json params_patch;
  /// Merge patch over the scenario document (null: none).
  nlohmann::json scenario_patch;
  /// The one scenario the patch is written for ("world1"), or empty for any.
  std::string only_scenario;
};

/// Every add-on, in a fixed order.
const std::vector<AddOn>& addons();

/// Whether `addon` applies to the scenario of `base`.
bool addon_applies(const AddOn& addon, const RunConfig& base);

/// `base` with the add-ons `off` switched off (those that apply); the default
/// parameters when base.params is null. Throws ValidationError if a patch no
/// longer loads (a renamed field).
RunConfig with_addons_off(const RunConfig& base, const std::vector<const AddOn*>& off);

}  // namespace endoswarm::sim
