// The world of one run: builds its state (world_state.hpp) from the scenario,
// runs a tick's steps in order over the sensors, actuators, batteries and
// crashes (sensors.cpp, drive.cpp, battery.cpp, crashes.cpp), and is the
// public World API.
#include "endoswarm/sim/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "battery.hpp"
#include "crashes.hpp"
#include "drive.hpp"
#include "endoswarm/sim/seeds.hpp"
#include "sensors.hpp"
#include "world_state.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::AttemptOutcome;

// Uniform double in [0, 1) from 53 random bits (fully specified, unlike std:: distributions).
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

void add_static_polygon(b2World& world, const std::vector<Vec2>& vertices, FixtureKind kind,
                        int index) {
  b2BodyDef def;
  b2Body* body = world.CreateBody(&def);
  b2Vec2 points[b2_maxPolygonVertices];
  for (std::size_t i = 0; i < vertices.size(); ++i)
    points[i].Set(static_cast<float>(vertices[i].x), static_cast<float>(vertices[i].y));
  b2PolygonShape shape;
  shape.Set(points, static_cast<int>(vertices.size()));
  b2FixtureDef fd;
  fd.shape = &shape;
  fd.userData.pointer = fixture_tag(kind, index);
  body->CreateFixture(&fd);
}

void build_static(WorldState& state) {
  const Scenario& sc = state.sc;
  b2World& world = *state.world;
  auto& occluders = state.occluders;
  auto& occluder_grid = state.occluder_grid;
  const double w = sc.arena_width_m, h = sc.arena_height_m, t = sc.wall_thickness_m;
  occluder_grid.reset(w, h, 2.0);
  auto add_occluder = [&](const Shape& shape, int bin, bool arena_wall) {
    const auto [lo, hi] = bounds(shape);
    occluder_grid.insert(lo, hi, static_cast<int>(occluders.size()));
    occluders.push_back({shape, lo, hi, bin, arena_wall});
  };
  const std::vector<Vec2> walls[] = {
      rectangle({w / 2, -t / 2}, w + 2 * t, t), rectangle({w / 2, h + t / 2}, w + 2 * t, t),
      rectangle({-t / 2, h / 2}, t, h), rectangle({w + t / 2, h / 2}, t, h)};
  for (int i = 0; i < 4; ++i) {
    add_static_polygon(world, walls[i], FixtureKind::wall, i);
    add_occluder({Shape::Kind::polygon, walls[i], {}, 0.0}, -1, true);
  }
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& o = sc.obstacles[i];
    add_occluder(o, -1, false);
    if (o.kind == Shape::Kind::polygon) {
      add_static_polygon(world, o.vertices, FixtureKind::obstacle, static_cast<int>(i));
      continue;
    }
    b2BodyDef def;
    def.position.Set(static_cast<float>(o.center.x), static_cast<float>(o.center.y));
    b2Body* body = world.CreateBody(&def);
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(o.radius_m);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.userData.pointer = fixture_tag(FixtureKind::obstacle, static_cast<int>(i));
    body->CreateFixture(&fd);
  }
  for (std::size_t b = 0; b < sc.bins.size(); ++b)
    for (const auto& wall : sc.bins[b].walls) {
      add_static_polygon(world, wall.vertices, FixtureKind::bin_wall, static_cast<int>(b));
      add_occluder(wall, static_cast<int>(b), false);
    }
}

void add_piece(WorldState& state, Vec2 p) {
  state.pieces.push_back({p, PieceState::free});
  state.free_pieces.insert(p, static_cast<int>(state.pieces.size()) - 1);
}

// Uniform in free space, at least the clearance from obstacles and from each other.
void place_rubbish(WorldState& state, std::mt19937_64& rng) {
  const Scenario& sc = state.sc;
  auto& pieces = state.pieces;
  auto& free_pieces = state.free_pieces;
  free_pieces.reset(sc.arena_width_m, sc.arena_height_m, std::max(1.0, sc.camera.range_m / 2));
  const double c = sc.rubbish_clearance_m;
  for (int i = 0; i < sc.rubbish_count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const Vec2 p{uniform01(rng) * sc.arena_width_m, uniform01(rng) * sc.arena_height_m};
      if (!sc.rubbish_spot_free(p)) continue;
      bool near_other = false;
      free_pieces.for_each_near(
          p, c, [&](int id) { near_other = near_other || length(pieces[id].position - p) < c; });
      if (near_other) continue;
      add_piece(state, p);
      placed = true;
    }
    if (!placed) throw std::runtime_error("could not place rubbish in the free space");
  }
  for (const auto& p : pieces) state.initial_rubbish.push_back(p.position);
}

void add_robot(WorldState& state, int i, Vec2 at, double heading) {
  const Scenario& sc = state.sc;
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position.Set(static_cast<float>(at.x), static_cast<float>(at.y));
  def.angle = static_cast<float>(heading);
  b2Body* body = state.world->CreateBody(&def);
  b2PolygonShape box;
  box.SetAsBox(static_cast<float>(sc.robot.length_m / 2), static_cast<float>(sc.robot.width_m / 2));
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = static_cast<float>(sc.robot.density_kg_per_m2);
  fd.friction = 0.0f;
  fd.userData.pointer = fixture_tag(FixtureKind::robot, i);
  body->CreateFixture(&fd);
  state.bodies.push_back(body);
  RobotState r;
  r.battery_j = sc.battery.capacity_j * sc.battery.initial_fraction;
  state.robots.push_back(r);
  state.commanded_speed_mps.push_back(0);
  state.commanded_turn_radps.push_back(0);
  state.target_speed_mps.push_back(0);
  state.target_turn_radps.push_back(0);
  state.docked_at.push_back(-1);
  state.carried.push_back(-1);
}

// One control tick: each robot's action in index order (beacon, gripper, dock,
// wheel targets), the physics substeps, then crashes, poses and batteries.
void step_world(WorldState& state, std::span<const Action> actions, std::vector<Event>& events) {
  const Scenario& sc = state.sc;
  auto& robots = state.robots;
  const double t = state.time_s() + sc.timing.tick_s;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    auto& r = robots[i];
    r.last_gripper = AttemptOutcome::none;
    r.last_dock = AttemptOutcome::none;
    if (stopped(r)) continue;
    const Action& a = actions[i];
    r.beacon_on = a.beacon_on;
    use_gripper(state, static_cast<int>(i), a.gripper, events, t);
    dock_or_undock(state, static_cast<int>(i), a, events, t);
    set_wheel_targets(state, static_cast<int>(i), a);
  }
  auto& before = state.before;
  before.resize(robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) before[i] = {robots[i].x_m, robots[i].y_m};
  step_physics(state);
  ++state.ticks;
  handle_crashes(state, events, t);
  refresh_robots(state);
  drain_and_charge(state, before, events, t);
}

}  // namespace

WorldState::WorldState(std::shared_ptr<const Scenario> s, int count, std::uint64_t seed)
    : scenario(std::move(s)), sc(*scenario), world(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  listen_for_contacts(*this);
  build_static(*this);
  std::mt19937_64 rng(mix_seed(seed ^ 0x5eed0f5ce4a210ULL));
  place_rubbish(*this, rng);
  if (count < 1 || count > static_cast<int>(sc.start_slots.size()))
    throw ValidationError("run",
                          {{"/robots", "the scenario's start areas hold " +
                                           std::to_string(sc.start_slots.size()) + " robots"}});
  for (int i = 0; i < count; ++i) {
    const double heading = sc.start_heading_random ? (uniform01(rng) * 2 - 1) * std::numbers::pi
                                                   : sc.start_heading_rad;
    add_robot(*this, i, sc.start_slots[i], heading);
  }
  robot_grid.reset(sc.arena_width_m, sc.arena_height_m, 2.0);
  refresh_robots(*this);
}

// Members go in reverse: the contact listener before the Box2D world that
// points to it (which calls no listener as it is destroyed).
WorldState::~WorldState() = default;

void refresh_robots(WorldState& state) {
  const Scenario& sc = state.sc;
  auto& robots = state.robots;
  auto& robot_grid = state.robot_grid;
  auto& robot_boxes = state.robot_boxes;
  const auto& bodies = state.bodies;
  const auto& commanded_speed_mps = state.commanded_speed_mps;
  const auto& commanded_turn_radps = state.commanded_turn_radps;
  robot_grid.clear();
  robot_boxes.resize(robots.size());
  const double hx = sc.robot.length_m / 2, hy = sc.robot.width_m / 2;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    auto& r = robots[i];
    const b2Vec2 p = bodies[i]->GetPosition();
    r.x_m = p.x;
    r.y_m = p.y;
    r.theta_rad = wrap_angle(bodies[i]->GetAngle());
    r.speed_mps = commanded_speed_mps[i];
    r.turn_radps = commanded_turn_radps[i];
    r.battery_fraction = r.battery_j / sc.battery.capacity_j;
    robot_grid.insert({r.x_m, r.y_m}, static_cast<int>(i));
    const double cs = std::cos(r.theta_rad), sn = std::sin(r.theta_rad);
    for (int k = 0; k < 4; ++k) {
      const double cx = (k == 1 || k == 2) ? hx : -hx, cy = k >= 2 ? hy : -hy;
      robot_boxes[i][k] = {r.x_m + cs * cx - sn * cy, r.y_m + sn * cx + cs * cy};
    }
  }
}
void place_robot(WorldState& state, int index, Vec2 at, double theta_rad) {
  b2Body* body = state.bodies.at(index);
  body->SetTransform(b2Vec2(static_cast<float>(at.x), static_cast<float>(at.y)),
                     static_cast<float>(theta_rad));
  body->SetLinearVelocity(b2Vec2(0, 0));
  body->SetAngularVelocity(0);
  state.commanded_speed_mps[index] = state.commanded_turn_radps[index] = 0;
  refresh_robots(state);
}

void set_rubbish(WorldState& state, const std::vector<Vec2>& points) {
  state.pieces.clear();
  state.carried.assign(state.robots.size(), -1);
  for (auto& r : state.robots) r.carrying = false;
  state.free_pieces.clear();
  for (const auto& p : points) add_piece(state, p);
}

struct World::Impl {
  Impl(std::shared_ptr<const Scenario> scenario, int robots, std::uint64_t seed)
      : state(std::move(scenario), robots, seed) {}
  WorldState state;
};

World::World(std::shared_ptr<const Scenario> scenario, int robots, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(scenario), robots, seed)) {}
World::~World() = default;

const Scenario& World::scenario() const noexcept {
  return impl_->state.sc;
}
int World::robot_count() const noexcept {
  return static_cast<int>(impl_->state.robots.size());
}
double World::time_s() const noexcept {
  return impl_->state.time_s();
}
const RobotState& World::robot(int index) const {
  return impl_->state.robots.at(index);
}
int World::collected() const noexcept {
  return impl_->state.collected;
}

std::vector<std::array<double, 2>> World::free_rubbish() const {
  std::vector<std::array<double, 2>> out;
  free_rubbish(out);
  return out;
}

void World::free_rubbish(std::vector<std::array<double, 2>>& out) const {
  out.clear();
  for (const auto& p : impl_->state.pieces)
    if (p.state == PieceState::free) out.push_back({p.position.x, p.position.y});
}

void World::place_robot(int index, double x_m, double y_m, double theta_rad) {
  sim::place_robot(impl_->state, index, {x_m, y_m}, theta_rad);
}

void World::set_rubbish(const std::vector<std::array<double, 2>>& points) {
  std::vector<Vec2> at;
  at.reserve(points.size());
  for (const auto& p : points) at.push_back({p[0], p[1]});
  sim::set_rubbish(impl_->state, at);
}

void World::set_battery(int index, double battery_j) {
  impl_->state.robots.at(index).battery_j = battery_j;
  impl_->state.robots.at(index).battery_fraction = battery_j / impl_->state.sc.battery.capacity_j;
}

controller::Perception World::sense(int index) const {
  return sim::sense(impl_->state, index);
}

void World::step(std::span<const controller::Action> actions, std::vector<Event>& events) {
  if (actions.size() != impl_->state.robots.size())
    throw std::invalid_argument("World::step: one action per robot");
  step_world(impl_->state, actions, events);
}

double World::physics_wall_s() const noexcept {
  return impl_->state.physics_wall_s;
}

void World::step_physics_only() {
  step_physics(impl_->state);
  ++impl_->state.ticks;
  refresh_robots(impl_->state);
}

WorldView World::view() const {
  const auto& sc = impl_->state.sc;
  const auto point = [](Vec2 v) { return Point{v.x, v.y}; };
  const auto points = [&](const std::vector<Vec2>& vs) {
    std::vector<Point> out;
    out.reserve(vs.size());
    for (const auto v : vs) out.push_back(point(v));
    return out;
  };
  WorldView view;
  view.scenario = sc.name;
  view.arena_width_m = sc.arena_width_m;
  view.arena_height_m = sc.arena_height_m;
  for (const auto& o : sc.obstacles) {
    if (o.kind == Shape::Kind::circle)
      view.obstacles.push_back({.shape = ObstacleView::Shape::circle,
                                .center_m = point(o.center),
                                .radius_m = o.radius_m,
                                .vertices_m = {}});
    else
      view.obstacles.push_back(
          {.shape = ObstacleView::Shape::polygon, .vertices_m = points(o.vertices)});
  }
  for (const auto& b : sc.bins) {
    BinView bin{.center_m = point(b.center),
                .size_m = b.size_m,
                .zone_min_m = point(b.zone_min),
                .zone_max_m = point(b.zone_max),
                .walls_m = {}};
    for (const auto& w : b.walls) bin.walls_m.push_back(points(w.vertices));
    view.bins.push_back(std::move(bin));
  }
  for (const auto& c : sc.chargers)
    view.chargers.push_back({.center_m = point(c.center), .radius_m = c.radius_m});
  view.rubbish = points(impl_->state.initial_rubbish);
  view.robots = robot_count();
  view.robot_length_m = sc.robot.length_m;
  view.robot_width_m = sc.robot.width_m;
  return view;
}

}  // namespace endoswarm::sim
