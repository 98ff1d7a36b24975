// Small scenarios for sim tests: world1's settings with a chosen layout.
#pragma once

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/core/embedded.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/world.hpp"

namespace endoswarm::sim::test {

/// world1's document (settings and layout) as a starting point.
inline nlohmann::json world1_document() {
  return scenario_document(*find_builtin_scenario("world1"));
}

/// A 10 m x 10 m room: a 1 m square obstacle at (5, 5), a bin in the north-west
/// corner (opening south), one charger at (8.5, 8.5), no rubbish, a start area
/// in the south-west corner, crash policy `disable`.
inline nlohmann::json room_document() {
  auto d = world1_document();
  d["name"] = "room";
  d["arena"] = {{"width_m", 10.0}, {"height_m", 10.0}, {"wall_thickness_m", 0.2}};
  d["obstacles"] = nlohmann::json::array(
      {{{"shape", "rectangle"}, {"center_m", {5.0, 5.0}}, {"size_m", {1.0, 1.0}}}});
  d["bins"] = nlohmann::json::array({{{"center_m", {1.5, 8.5}},
                                      {"size_m", 2.2},
                                      {"wall_thickness_m", 0.1},
                                      {"opening_side", "south"},
                                      {"opening_width_m", 1.2}}});
  d["chargers"] = nlohmann::json::array({{{"center_m", {8.5, 8.5}}, {"radius_m", 0.5}}});
  d["rubbish"] = {{"count", 0}, {"clearance_m", 0.3}};
  // Both sonars at the front centre, so ranges are simple to state; world1's
  // corner mount has its own test (Sonar.CornerMountedRaysMissANarrowObstacleHeadOn).
  d["sonar"]["lateral_offset_m"] = 0.0;
  d["start"] = {
      {"areas", nlohmann::json::array({{{"center_m", {2.0, 2.0}}, {"size_m", {3.0, 3.0}}}})},
      {"spacing_m", 0.7},
      {"heading_deg", 0}};
  return d;
}

/// The room of room_document() with `patch` merged in (JSON merge patch), loaded.
inline std::shared_ptr<const Scenario> room(
    const nlohmann::json& patch = nlohmann::json::object()) {
  auto d = room_document();
  d.merge_patch(patch);
  return load_scenario(d);
}

/// Steps the world `ticks` times with the same action for every robot; the events.
inline std::vector<Event> run_ticks(World& w, int ticks, const controller::Action& a = {}) {
  std::vector<Event> events;
  const std::vector<controller::Action> actions(w.robot_count(), a);
  for (int i = 0; i < ticks; ++i) w.step(actions, events);
  return events;
}

/// How many of `events` are of `kind` with this success.
inline int count_events(const std::vector<Event>& events, EventKind kind, bool success) {
  int n = 0;
  for (const auto& e : events) n += e.kind == kind && e.success == success;
  return n;
}

/// The smallest distance between two robots' centres, in metres.
inline double nearest_robot_distance_m(const World& world) {
  double nearest_m = 1e300;
  for (int i = 0; i < world.robot_count(); ++i)
    for (int j = i + 1; j < world.robot_count(); ++j)
      nearest_m = std::min(nearest_m, std::hypot(world.robot(i).x_m - world.robot(j).x_m,
                                                 world.robot(i).y_m - world.robot(j).y_m));
  return nearest_m;
}

}  // namespace endoswarm::sim::test
