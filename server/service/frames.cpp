// The live view's wire format: WorldView and Frame to JSON (frames.hpp).
#include "service/frames.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace endoswarm::service {
namespace {

using nlohmann::json;

// A number rounded to 1 / per_unit.
double rounded(double value, double per_unit) {
  return std::round(value * per_unit) / per_unit;
}

json point(const sim::Point& p) {
  return {p[0], p[1]};
}

json points(const std::vector<sim::Point>& list) {
  auto out = json::array();
  for (const auto& p : list) out.push_back(point(p));
  return out;
}

}  // namespace

json to_json(const sim::WorldView& world) {
  auto obstacles = json::array();
  for (const auto& o : world.obstacles) {
    if (o.shape == sim::ObstacleView::Shape::circle)
      obstacles.push_back(
          {{"shape", "circle"}, {"center_m", point(o.center_m)}, {"radius_m", o.radius_m}});
    else
      obstacles.push_back({{"shape", "polygon"}, {"vertices_m", points(o.vertices_m)}});
  }
  auto bins = json::array();
  for (const auto& b : world.bins) {
    auto walls = json::array();
    for (const auto& w : b.walls_m) walls.push_back(points(w));
    bins.push_back({{"center_m", point(b.center_m)},
                    {"size_m", b.size_m},
                    {"zone_min_m", point(b.zone_min_m)},
                    {"zone_max_m", point(b.zone_max_m)},
                    {"walls_m", walls}});
  }
  auto chargers = json::array();
  for (const auto& c : world.chargers)
    chargers.push_back({{"center_m", point(c.center_m)}, {"radius_m", c.radius_m}});
  return {{"scenario", world.scenario},
          {"arena", {{"width_m", world.arena_width_m}, {"height_m", world.arena_height_m}}},
          {"obstacles", obstacles},
          {"bin", bins.empty() ? json() : bins[0]},
          {"bins", bins},
          {"chargers", chargers},
          {"rubbish", points(world.rubbish)},
          {"robots", world.robots},
          {"robot_size_m", {world.robot_length_m, world.robot_width_m}},
          {"glands", world.glands}};
}

json to_json(const sim::Frame& frame) {
  FrameJson document;
  return document.update(frame);
}

void FrameJson::build(const sim::Frame& frame) {
  glands_ = frame.glands;
  const std::size_t glands = std::min(glands_.size(), controller::max_glands);
  auto robots = json::array();
  for (std::size_t i = 0; i < frame.robots.size(); ++i) {
    json hormones = json::object();
    for (std::size_t g = 0; g < glands; ++g) hormones[glands_[g]] = 0.0;
    robots.push_back({{"id", static_cast<int>(i)},
                      {"x", 0.0},
                      {"y", 0.0},
                      {"theta", 0.0},
                      {"carrying", false},
                      {"beacon", false},
                      {"battery", 0.0},
                      {"behaviour", ""},
                      {"hormones", std::move(hormones)},
                      {"docked", false},
                      {"crashed", false}});
  }
  document_ = {
      {"t_s", 0.0}, {"collected", 0}, {"robots", std::move(robots)}, {"rubbish", json::array()}};
  // Pointers to the values, stable from now on: nothing is added or removed.
  slots_.clear();
  for (auto& robot : document_["robots"]) {
    Slots slots{&robot["x"].get_ref<double&>(),
                &robot["y"].get_ref<double&>(),
                &robot["theta"].get_ref<double&>(),
                &robot["battery"].get_ref<double&>(),
                &robot["carrying"].get_ref<bool&>(),
                &robot["beacon"].get_ref<bool&>(),
                &robot["docked"].get_ref<bool&>(),
                &robot["crashed"].get_ref<bool&>(),
                &robot["behaviour"].get_ref<std::string&>(),
                {}};
    auto& hormones = robot["hormones"];
    for (std::size_t g = 0; g < glands; ++g)
      slots.hormones.push_back(&hormones[glands_[g]].get_ref<double&>());
    slots_.push_back(std::move(slots));
  }
}

const json& FrameJson::update(const sim::Frame& frame) {
  if (document_.is_null() || slots_.size() != frame.robots.size() || glands_ != frame.glands)
    build(frame);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    const auto& robot = frame.robots[i];
    auto& slot = slots_[i];
    *slot.x = rounded(robot.x_m, 1e3);
    *slot.y = rounded(robot.y_m, 1e3);
    *slot.theta = rounded(robot.theta_rad, 1e3);
    *slot.battery = rounded(robot.battery, 1e3);
    *slot.carrying = robot.carrying;
    *slot.beacon = robot.beacon;
    *slot.docked = robot.docked;
    *slot.crashed = robot.crashed;
    *slot.behaviour = controller::fap_name(robot.behaviour);
    for (std::size_t g = 0; g < slot.hormones.size(); ++g)
      *slot.hormones[g] = rounded(robot.concentration[g], 1e4);
  }
  document_["t_s"] = frame.t_s;
  document_["collected"] = frame.collected;
  // The free rubbish, [x, y] pairs overwritten in place (the list only shrinks
  // as pieces are picked up, and grows when one is dropped outside a bin).
  auto& rubbish = document_["rubbish"].get_ref<json::array_t&>();
  if (rubbish.size() > frame.rubbish.size()) rubbish.resize(frame.rubbish.size());
  while (rubbish.size() < frame.rubbish.size()) rubbish.push_back(json::array({0.0, 0.0}));
  for (std::size_t i = 0; i < frame.rubbish.size(); ++i) {
    auto& pair = rubbish[i].get_ref<json::array_t&>();
    pair[0].get_ref<double&>() = rounded(frame.rubbish[i][0], 1e3);
    pair[1].get_ref<double&>() = rounded(frame.rubbish[i][1], 1e3);
  }
  return document_;
}

}  // namespace endoswarm::service
