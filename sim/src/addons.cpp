// The add-ons' patches. The ring obstacles' first lengths are world1_paper's:
// those of world1 before commit 2e0d4bb halved them (same centres and angles).
#include "endoswarm/sim/addons.hpp"

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::sim {

const std::vector<AddOn>& addons() {
  using nlohmann::json;
  static const std::vector<AddOn> all = [] {
    const json zero_refractory = {{"refractory_s", 0.0}};
    std::vector<AddOn> a;
    a.push_back({"restless_spin",
                 "wander turns in place for restless_turn_s when the robot has stood still for "
                 "restless_s",
                 "wander only adds a varying turn to the summed networks",
                 {{"wander", {{"restless_s", 0.0}}}},
                 nullptr,
                 ""});
    a.push_back({"look_around",
                 "a robot that carries with the bin out of view turns in place to look for it",
                 "no look-around: the networks steer",
                 {{"wander", {{"look_around_s", 0.0}, {"look_around_every_s", 0.0}}}},
                 nullptr,
                 ""});
    a.push_back({"refractory",
                 "a pattern that ended unsuccessfully is not stimulated again for refractory_s",
                 "\"it is possible that the behaviour will be restimulated immediately\"",
                 {{"faps",
                   {{"pickup", zero_refractory},
                    {"drop", zero_refractory},
                    {"recharge", zero_refractory}}}},
                 nullptr,
                 ""});
    a.push_back({"yield_to_robot_ahead",
                 "a pattern waits while another robot is nearer its target within yield_m",
                 "no waiting",
                 {{"approach", {{"yield_m", 0.0}}}},
                 nullptr,
                 ""});
    a.push_back({"drop_turn",
                 "after a successful drop the robot turns in place for turn_after_s",
                 "the pattern ends with the drop",
                 {{"faps", {{"drop", {{"turn_after_s", nullptr}}}}}},
                 nullptr,
                 ""});
    a.push_back({"recharge_to_95",
                 "recharging ends at a battery of full_fraction 0.95",
                 "recharge until full",
                 {{"faps", {{"recharge", {{"full_fraction", 1.0}}}}}},
                 nullptr,
                 ""});
    a.push_back({"crash_grace",
                 "a contact is a crash only after stuck_s of pushing into it, and never for a "
                 "robot that commands no motion",
                 "a collision is a crash",
                 nullptr,
                 {{"crash", {{"stuck_s", nullptr}}}},
                 ""});
    a.push_back({"bin_seen_through_walls",
                 "the camera sees a bin through that bin's own walls",
                 "\"robots cannot see the inside of the bin from the outside\"",
                 nullptr,
                 {{"camera", {{"bin_seen_through_walls", false}}}},
                 ""});
    // The first lengths live in one place, the world1_paper scenario file.
    a.push_back({"short_ring_obstacles",
                 "the five obstacles ringing world1's bin are half their first length",
                 "the obstacles of figure 3 at the lengths first measured from it",
                 nullptr,
                 {{"obstacles",
                   scenario_document(*find_builtin_scenario("world1_paper"))["obstacles"]}},
                 "world1"});
    return a;
  }();
  return all;
}

bool addon_applies(const AddOn& addon, const RunConfig& base) {
  return addon.only_scenario.empty() ||
         (base.scenario && scenario_name(*base.scenario) == addon.only_scenario);
}

RunConfig with_addons_off(const RunConfig& base, const std::vector<const AddOn*>& off) {
  RunConfig config = base;
  const auto& params = base.params ? base.params : controller::default_params();
  nlohmann::json params_doc = controller::params_document(*params);
  nlohmann::json scenario_doc = base.scenario ? scenario_document(*base.scenario) : nullptr;
  bool params_changed = false, scenario_changed = false;
  for (const AddOn* addon : off) {
    if (!addon_applies(*addon, base)) continue;
    if (!addon->params_patch.is_null()) {
      params_doc.merge_patch(addon->params_patch);
      params_changed = true;
    }
    if (!addon->scenario_patch.is_null() && !scenario_doc.is_null()) {
      scenario_doc.merge_patch(addon->scenario_patch);
      scenario_changed = true;
    }
  }
  if (params_changed) config.params = controller::load_params(params_doc);
  if (scenario_changed) config.scenario = load_scenario(scenario_doc);
  return config;
}

}  // namespace endoswarm::sim
