// The Box2D world of one run: bodies, sensors, actuators, batteries, crashes.
#include "endoswarm/sim/world.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <stdexcept>

#include "endoswarm/sim/seeds.hpp"
#include "scenario_model.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::AttemptOutcome;
using controller::BlobKind;
using controller::GripperCommand;
using controller::Perception;

// What a fixture is, packed into its user data: kind in the high bits, index low.
enum class FixtureKind : std::uintptr_t { wall = 1, obstacle = 2, bin_wall = 3, robot = 4 };
constexpr int kind_shift = 24;
std::uintptr_t tag(FixtureKind kind, int index) {
  return (static_cast<std::uintptr_t>(kind) << kind_shift) | static_cast<std::uintptr_t>(index);
}
FixtureKind kind_of(b2Fixture* f) {
  return static_cast<FixtureKind>(f->GetUserData().pointer >> kind_shift);
}
int index_of(b2Fixture* f) {
  return static_cast<int>(f->GetUserData().pointer & ((std::uintptr_t{1} << kind_shift) - 1));
}

double wrap_angle(double a) {
  while (a > std::numbers::pi) a -= 2 * std::numbers::pi;
  while (a < -std::numbers::pi) a += 2 * std::numbers::pi;
  return a;
}

// Uniform double in [0, 1) from 53 random bits (fully specified, unlike std:: distributions).
double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Contacts of robots with anything solid, collected during Box2D's Step.
class CrashListener : public b2ContactListener {
 public:
  std::vector<int> crashed;
  void BeginContact(b2Contact* contact) override {
    b2Fixture* a = contact->GetFixtureA();
    b2Fixture* b = contact->GetFixtureB();
    if (kind_of(a) == FixtureKind::robot) crashed.push_back(index_of(a));
    if (kind_of(b) == FixtureKind::robot) crashed.push_back(index_of(b));
  }
};

// Whether segment a-b meets a shape: Cyrus-Beck clipping against a convex
// (counter-clockwise) polygon, or the segment's distance to a circle's centre.
bool segment_hits(Vec2 a, Vec2 b, const Shape& s) {
  if (s.kind == Shape::Kind::circle) return distance_to_segment(s.center, a, b) <= s.radius_m;
  return !clip_segment(a, b, s.vertices).empty();
}

// A static shape the sensors cannot see through: an obstacle, a bin wall or an
// arena wall, with its bounds.
struct Occluder {
  Shape shape;
  Vec2 lo, hi;
  int bin = -1;             // the bin of a bin wall, else -1
  bool arena_wall = false;  // the camera skips these (never between two points inside)
};

// Bounds of a camera's view (the sector within `range` of `eye` and `half_fov` of
// `heading_rad`), widened by a centimetre so that rounding cannot leave out
// anything that the exact tests accept.
std::pair<Vec2, Vec2> view_bounds(Vec2 eye, double heading_rad, double half_fov, double range) {
  const double margin = 0.01;
  if (half_fov >= std::numbers::pi)
    return {{eye.x - range - margin, eye.y - range - margin},
            {eye.x + range + margin, eye.y + range + margin}};
  Vec2 lo = eye, hi = eye;
  auto include = [&](double a) {
    const Vec2 q{eye.x + range * std::cos(a), eye.y + range * std::sin(a)};
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
  };
  include(heading_rad - half_fov);
  include(heading_rad + half_fov);
  for (int k = 0; k < 4; ++k)  // the arc's extreme points east, north, west and south
    if (std::abs(wrap_angle(k * std::numbers::pi / 2 - heading_rad)) <= half_fov)
      include(k * std::numbers::pi / 2);
  return {{lo.x - margin, lo.y - margin}, {hi.x + margin, hi.y + margin}};
}

enum class PieceState : std::uint8_t { free, carried, binned };

struct Piece {
  Vec2 position;
  PieceState state = PieceState::free;
};

struct Candidate {
  double distance_m;
  double bearing_rad;  // only when bearing_known (else computed if it is reported)
  BlobKind kind;
  int index;  // bin index for bins (its walls do not hide it), else the object's index
  Vec2 target;
  bool bearing_known;
};

}  // namespace

struct World::Impl {
  std::shared_ptr<const Scenario> scenario;
  const Scenario& sc;
  b2World world{b2Vec2(0.0f, 0.0f)};
  // What the sonars and the camera cannot see through, in a 2 m grid.
  std::vector<Occluder> occluders;
  UniformGrid occluder_grid;
  CrashListener crashes;
  std::vector<b2Body*> bodies;
  std::vector<RobotState> robots;
  std::vector<double> commanded_speed_mps, commanded_turn_radps;
  std::vector<double> target_speed_mps, target_turn_radps;
  std::vector<int> docked_at;  // charger index or -1
  std::vector<Piece> pieces;
  std::vector<Vec2> initial_rubbish;
  UniformGrid free_pieces, robot_grid;
  // Each robot's box (corners counter-clockwise), as of the last refresh.
  std::vector<std::array<Vec2, 4>> robot_boxes;
  int collected = 0;
  long long ticks = 0;

  Impl(std::shared_ptr<const Scenario> s, int count, std::uint64_t seed)
      : scenario(std::move(s)), sc(*scenario) {
    world.SetContactListener(&crashes);
    build_static();
    std::mt19937_64 rng(mix_seed(seed ^ 0x5eed0f5ce4a210ULL));
    place_rubbish(rng);
    if (count < 1 || count > static_cast<int>(sc.start_slots.size()))
      throw ValidationError("run",
                            {{"/robots", "the scenario's start areas hold " +
                                             std::to_string(sc.start_slots.size()) + " robots"}});
    for (int i = 0; i < count; ++i) {
      const double heading = sc.start_heading_random ? (uniform01(rng) * 2 - 1) * std::numbers::pi
                                                     : sc.start_heading_rad;
      add_robot(i, sc.start_slots[i], heading);
    }
    robot_grid.reset(sc.arena_width_m, sc.arena_height_m, 2.0);
    refresh_robots();
  }

  void add_static_polygon(const std::vector<Vec2>& vertices, FixtureKind kind, int index) {
    b2BodyDef def;
    b2Body* body = world.CreateBody(&def);
    b2Vec2 points[b2_maxPolygonVertices];
    for (std::size_t i = 0; i < vertices.size(); ++i)
      points[i].Set(static_cast<float>(vertices[i].x), static_cast<float>(vertices[i].y));
    b2PolygonShape shape;
    shape.Set(points, static_cast<int>(vertices.size()));
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.userData.pointer = tag(kind, index);
    body->CreateFixture(&fd);
  }

  void build_static() {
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
      add_static_polygon(walls[i], FixtureKind::wall, i);
      add_occluder({Shape::Kind::polygon, walls[i], {}, 0.0}, -1, true);
    }
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto& o = sc.obstacles[i];
      add_occluder(o, -1, false);
      if (o.kind == Shape::Kind::polygon) {
        add_static_polygon(o.vertices, FixtureKind::obstacle, static_cast<int>(i));
        continue;
      }
      b2BodyDef def;
      def.position.Set(static_cast<float>(o.center.x), static_cast<float>(o.center.y));
      b2Body* body = world.CreateBody(&def);
      b2CircleShape circle;
      circle.m_radius = static_cast<float>(o.radius_m);
      b2FixtureDef fd;
      fd.shape = &circle;
      fd.userData.pointer = tag(FixtureKind::obstacle, static_cast<int>(i));
      body->CreateFixture(&fd);
    }
    for (std::size_t b = 0; b < sc.bins.size(); ++b)
      for (const auto& wall : sc.bins[b].walls) {
        add_static_polygon(wall.vertices, FixtureKind::bin_wall, static_cast<int>(b));
        add_occluder(wall, static_cast<int>(b), false);
      }
  }

  // Uniform in free space, at least the clearance from obstacles and from each other.
  void place_rubbish(std::mt19937_64& rng) {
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
        add_piece(p);
        placed = true;
      }
      if (!placed) throw std::runtime_error("could not place rubbish in the free space");
    }
    for (const auto& p : pieces) initial_rubbish.push_back(p.position);
  }

  void add_piece(Vec2 p) {
    pieces.push_back({p, PieceState::free});
    free_pieces.insert(p, static_cast<int>(pieces.size()) - 1);
  }

  void add_robot(int i, Vec2 at, double heading) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(static_cast<float>(at.x), static_cast<float>(at.y));
    def.angle = static_cast<float>(heading);
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(sc.robot.length_m / 2),
                 static_cast<float>(sc.robot.width_m / 2));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.density = static_cast<float>(sc.robot.density_kg_per_m2);
    fd.friction = 0.0f;
    fd.userData.pointer = tag(FixtureKind::robot, i);
    body->CreateFixture(&fd);
    bodies.push_back(body);
    RobotState r;
    r.battery_j = sc.battery.capacity_j * sc.battery.initial_fraction;
    robots.push_back(r);
    commanded_speed_mps.push_back(0);
    commanded_turn_radps.push_back(0);
    target_speed_mps.push_back(0);
    target_turn_radps.push_back(0);
    docked_at.push_back(-1);
  }

  // Copies poses out of Box2D and rebuilds the robot grid.
  void refresh_robots() {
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

  // Range of one sonar ray: the nearest entry into an obstacle, a bin wall, an
  // arena wall or another robot's box along the ray, within [min, max] range
  // (Box2D's ray-cast semantics, see ray_entry).
  double sonar(int i, double angle_rad, double lateral_m) const {
    const auto& r = robots[i];
    const double front = sc.robot.length_m / 2;
    const double cs = std::cos(r.theta_rad), sn = std::sin(r.theta_rad);
    const Vec2 origin{r.x_m + front * cs - lateral_m * sn, r.y_m + front * sn + lateral_m * cs};
    const double a = r.theta_rad + angle_rad;
    const double max = sc.sonar.max_range_m;
    const Vec2 end{origin.x + max * std::cos(a), origin.y + max * std::sin(a)};
    const Vec2 lo{std::min(origin.x, end.x), std::min(origin.y, end.y)};
    const Vec2 hi{std::max(origin.x, end.x), std::max(origin.y, end.y)};
    auto apart = [&](const Vec2& slo, const Vec2& shi) {
      return shi.x < lo.x || slo.x > hi.x || shi.y < lo.y || slo.y > hi.y;
    };
    double nearest = 1.0;
    auto hit = [&](double t) {
      if (t >= 0 && t < nearest) nearest = t;
    };
    occluder_grid.for_each_near_segment(origin, end, 0.0, [&](int id) {
      const auto& o = occluders[id];
      if (!apart(o.lo, o.hi)) hit(ray_entry(origin, end, o.shape));
    });
    // Robots are in the grid by their centres: a box the ray meets before its
    // nearest hit so far has its centre within half a diagonal (reach) of that part.
    const double reach = std::hypot(sc.robot.length_m, sc.robot.width_m) / 2 + 1e-6;
    const Vec2 d = end - origin;
    robot_grid.for_each_near_segment(origin, end, reach, [&](int id) {
      if (id == i) return;
      const Vec2 c = Vec2{robots[id].x_m, robots[id].y_m} - origin;
      const double along = dot(c, d);
      if (along < -reach * max || along > (nearest * max + reach) * max ||
          std::abs(cross(d, c)) > reach * max)
        return;
      hit(ray_entry(origin, end, std::span<const Vec2>(robot_boxes[id])));
    });
    return std::clamp(nearest * max, sc.sonar.min_range_m, max);
  }

  // Whether the segment from `from` to the candidate crosses an occluder among `nearby`.
  bool occluded(Vec2 from, const Candidate& c, const std::vector<int>& nearby) const {
    const Vec2 to = c.target;
    const Vec2 lo{std::min(from.x, to.x), std::min(from.y, to.y)};
    const Vec2 hi{std::max(from.x, to.x), std::max(from.y, to.y)};
    const int ignored_bin =
        c.kind == BlobKind::bin && sc.camera.bin_seen_through_walls ? c.index : -1;
    for (const int id : nearby) {
      const auto& o = occluders[id];
      if (o.hi.x < lo.x || o.lo.x > hi.x || o.hi.y < lo.y || o.lo.y > hi.y) continue;
      if (ignored_bin >= 0 && o.bin == ignored_bin) continue;
      if (segment_hits(from, to, o.shape)) return true;
    }
    return false;
  }

  Perception sense(int i) const {
    const auto& r = robots[i];
    Perception p;
    p.sonar_max_m = sc.sonar.max_range_m;
    p.sonar_left_m = sonar(i, sc.sonar.angles_rad[0], sc.sonar.lateral_m);
    p.sonar_right_m = sonar(i, sc.sonar.angles_rad[1], -sc.sonar.lateral_m);
    p.battery_fraction = r.battery_fraction;
    p.carrying = r.carrying;
    p.docked = r.docked;
    p.last_gripper = r.last_gripper;
    p.last_dock = r.last_dock;
    camera(i, p);
    return p;
  }

  void camera(int i, Perception& p) const {
    thread_local std::vector<Candidate> candidates;
    candidates.clear();
    const auto& r = robots[i];
    const Vec2 eye{r.x_m, r.y_m};
    const double range = sc.camera.range_m, half_fov = sc.camera.fov_rad / 2;
    const double cs = std::cos(r.theta_rad), sn = std::sin(r.theta_rad);
    // A conservative cone test before the exact one (cheap rejection of most
    // candidates), and a cone well inside the field of view whose candidates pass
    // the exact test for sure (their bearing, an atan2, waits until it is reported).
    const bool narrow = half_fov < 1.5;
    const double cone_slope = narrow ? std::tan(half_fov) * 1.001 + 1e-9 : 0.0;
    const double sure_slope = narrow && half_fov > 1e-3 ? std::tan(half_fov) * 0.999 : -1.0;
    auto bearing_of = [&](Vec2 d) { return wrap_angle(std::atan2(d.y, d.x) - r.theta_rad); };
    auto consider = [&](BlobKind kind, int index, Vec2 target) {
      const Vec2 d = target - eye;
      const double dist2 = dot(d, d);
      if (dist2 > range * range || dist2 < 1e-18) return;
      bool sure = false;
      if (narrow) {
        const double ahead = cs * d.x + sn * d.y, side = std::abs(cs * d.y - sn * d.x);
        if (ahead <= 0 || side > cone_slope * ahead) return;
        sure = side <= sure_slope * ahead;
      }
      const double dist = std::sqrt(dist2);
      if (dist > range) return;
      const double bearing = sure ? 0.0 : bearing_of(d);
      if (std::abs(bearing) > half_fov) return;
      candidates.push_back({dist, bearing, kind, index, target, !sure});
    };
    // Everything the camera may see lies in its view (the sector), and so does
    // every occluder that can hide it (each sight line lies in the view): the
    // cells of the view's bounds that come near the sector (below a half-turn
    // field of view, the disc and the two half-planes bounding it, widened by
    // half a cell's diagonal).
    const auto [view_lo, view_hi] = view_bounds(eye, r.theta_rad, half_fov, range);
    const double left = r.theta_rad + half_fov, right = r.theta_rad - half_fov;
    const Vec2 left_out{-std::sin(left), std::cos(left)},
        right_out{std::sin(right), -std::cos(right)};
    auto near_view = [&](const UniformGrid& grid) {
      const double slack = grid.cell_reach_m() + 0.01;
      return [&, slack](Vec2 center) {
        const Vec2 d = center - eye;
        if (dot(d, d) > (range + slack) * (range + slack)) return false;
        return half_fov >= std::numbers::pi / 2 ||
               (dot(left_out, d) <= slack && dot(right_out, d) <= slack);
      };
    };
    free_pieces.for_each_in_kept(view_lo, view_hi, near_view(free_pieces), [&](int id) {
      consider(BlobKind::rubbish, id, pieces[id].position);
    });
    robot_grid.for_each_in_kept(view_lo, view_hi, near_view(robot_grid), [&](int id) {
      if (id == i) return;
      const Vec2 q{robots[id].x_m, robots[id].y_m};
      consider(BlobKind::robot, id, q);
      if (robots[id].beacon_on) consider(BlobKind::beacon, id, q);
    });
    for (std::size_t b = 0; b < sc.bins.size(); ++b)
      consider(BlobKind::bin, static_cast<int>(b), sc.bins[b].marker);
    for (std::size_t c = 0; c < sc.chargers.size(); ++c)
      consider(BlobKind::charger, static_cast<int>(c), sc.chargers[c].center);
    // Nearest first; ties broken by kind and index so the order is total.
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
      if (a.kind != b.kind) return a.kind < b.kind;
      return a.index < b.index;
    });
    // Occluders near the robot, each once.
    thread_local std::vector<int> nearby, seen_stamp;
    thread_local int stamp = 0;
    nearby.clear();
    if (seen_stamp.size() < occluders.size()) seen_stamp.assign(occluders.size(), 0);
    ++stamp;
    occluder_grid.for_each_in_kept(view_lo, view_hi, near_view(occluder_grid), [&](int id) {
      if (seen_stamp[id] != stamp && !occluders[id].arena_wall)
        seen_stamp[id] = stamp, nearby.push_back(id);
    });
    const std::size_t limit = std::min<std::size_t>(sc.camera.max_blobs, controller::max_blobs);
    for (const auto& c : candidates) {
      if (p.blob_count == limit) break;
      if (occluded(eye, c, nearby)) continue;
      const double bearing = c.bearing_known ? c.bearing_rad : bearing_of(c.target - eye);
      p.blobs[p.blob_count++] = {c.kind, bearing, c.distance_m};
    }
  }

  bool stopped(const RobotState& r) const { return r.crashed || r.battery_empty; }

  void gripper(int i, GripperCommand command, std::vector<Event>& events, double t) {
    auto& r = robots[i];
    if (command == GripperCommand::hold) return;
    if (command == GripperCommand::close) {
      int best = -1;
      double best_d = 1e300;
      if (!r.carrying) {
        const double reach = sc.robot.length_m / 2 + sc.robot.gripper_reach_m;
        const double cs = std::cos(r.theta_rad), sn = std::sin(r.theta_rad);
        free_pieces.for_each_near({r.x_m, r.y_m}, reach, [&](int id) {
          const Vec2 d = pieces[id].position - Vec2{r.x_m, r.y_m};
          const double ahead = cs * d.x + sn * d.y, side = -sn * d.x + cs * d.y;
          if (ahead < 0 || ahead > reach || std::abs(side) > sc.robot.gripper_width_m / 2) return;
          const double dist = length(d);
          if (dist < best_d || (dist == best_d && id < best)) best = id, best_d = dist;
        });
      }
      if (best >= 0) {
        free_pieces.erase(pieces[best].position, best);
        pieces[best].state = PieceState::carried;
        r.carrying = true;
        carried_piece(i) = best;
      }
      r.last_gripper = best >= 0 ? AttemptOutcome::succeeded : AttemptOutcome::failed;
      events.push_back({t, i, EventKind::pickup, best >= 0});
      return;
    }
    // Open: into the bin when inside a bin zone, else the piece falls to the floor.
    bool in_bin = false;
    for (const auto& b : sc.bins)
      in_bin = in_bin || (r.x_m > b.zone_min.x && r.x_m < b.zone_max.x && r.y_m > b.zone_min.y &&
                          r.y_m < b.zone_max.y);
    const bool success = r.carrying && in_bin;
    if (r.carrying) {
      const int id = carried_piece(i);
      r.carrying = false;
      carried_piece(i) = -1;
      pieces[id].position = {r.x_m, r.y_m};
      if (success) {
        pieces[id].state = PieceState::binned;
        ++r.collected;
        ++collected;
      } else {
        pieces[id].state = PieceState::free;
        free_pieces.insert(pieces[id].position, id);
      }
    }
    r.last_gripper = success ? AttemptOutcome::succeeded : AttemptOutcome::failed;
    events.push_back({t, i, EventKind::drop, success});
  }

  std::vector<int> carried;
  int& carried_piece(int i) {
    if (carried.size() < robots.size()) carried.resize(robots.size(), -1);
    return carried[i];
  }

  void dock(int i, const Action& a, std::vector<Event>& events, double t) {
    auto& r = robots[i];
    const bool moving = a.left_wheel_mps != 0 || a.right_wheel_mps != 0;
    const bool full = r.battery_j >= sc.battery.capacity_j;
    if (r.docked && (a.undock || (full && moving && !a.dock))) {
      r.docked = false;
      docked_at[i] = -1;
      events.push_back({t, i, EventKind::undock, true});
    }
    if (!a.dock || r.docked) return;
    const double reach = sc.robot.width_m / 2 + sc.robot.dock_margin_m;
    int found = -1;
    for (std::size_t c = 0; c < sc.chargers.size() && found < 0; ++c) {
      if (length(Vec2{r.x_m, r.y_m} - sc.chargers[c].center) > sc.chargers[c].radius_m + reach)
        continue;
      const bool taken =
          std::find(docked_at.begin(), docked_at.end(), static_cast<int>(c)) != docked_at.end();
      if (!taken) found = static_cast<int>(c);
    }
    r.last_dock = found >= 0 ? AttemptOutcome::succeeded : AttemptOutcome::failed;
    if (found >= 0) {
      r.docked = true;
      docked_at[i] = found;
      ++r.recharges;
    }
    events.push_back({t, i, EventKind::dock, found >= 0});
  }

  void set_targets(int i, const Action& a) {
    const auto& rb = sc.robot;
    const auto& r = robots[i];
    if (stopped(r) || r.docked || r.stalled_until_s > time_s()) {
      target_speed_mps[i] = target_turn_radps[i] = 0;
      return;
    }
    const double left =
        std::clamp(a.left_wheel_mps, -rb.max_wheel_speed_mps, rb.max_wheel_speed_mps);
    const double right =
        std::clamp(a.right_wheel_mps, -rb.max_wheel_speed_mps, rb.max_wheel_speed_mps);
    target_speed_mps[i] = std::clamp((left + right) / 2, -rb.max_speed_mps, rb.max_speed_mps);
    target_turn_radps[i] = std::clamp((right - left) / rb.wheel_base_m, -rb.max_turn_rate_radps,
                                      rb.max_turn_rate_radps);
  }

  double time_s() const { return static_cast<double>(ticks) * sc.timing.tick_s; }

  // Box2D substeps with velocity control under the acceleration limits.
  double physics_wall_s = 0;

  void physics(bool control) {
    const auto start = std::chrono::steady_clock::now();
    const double dt = sc.timing.tick_s / sc.timing.substeps;
    for (int s = 0; s < sc.timing.substeps; ++s) {
      if (control) {
        for (std::size_t i = 0; i < bodies.size(); ++i) {
          if (bodies[i]->GetType() != b2_dynamicBody) continue;
          const double dv = sc.robot.max_linear_accel_mps2 * dt;
          const double dw = sc.robot.max_angular_accel_radps2 * dt;
          commanded_speed_mps[i] +=
              std::clamp(target_speed_mps[i] - commanded_speed_mps[i], -dv, dv);
          commanded_turn_radps[i] +=
              std::clamp(target_turn_radps[i] - commanded_turn_radps[i], -dw, dw);
          const float angle = bodies[i]->GetAngle();
          const auto v = static_cast<float>(commanded_speed_mps[i]);
          bodies[i]->SetLinearVelocity(b2Vec2(v * std::cos(angle), v * std::sin(angle)));
          bodies[i]->SetAngularVelocity(static_cast<float>(commanded_turn_radps[i]));
        }
      }
      world.Step(static_cast<float>(dt), sc.timing.velocity_iterations,
                 sc.timing.position_iterations);
    }
    physics_wall_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // Whether robot i touches anything solid now (Box2D's contacts with manifold points).
  bool touching(int i) const {
    for (const b2ContactEdge* e = bodies[i]->GetContactList(); e; e = e->next)
      if (e->contact->IsTouching()) return true;
    return false;
  }

  void handle_crashes(std::vector<Event>& events, double t) {
    std::sort(crashes.crashed.begin(), crashes.crashed.end());
    crashes.crashed.erase(std::unique(crashes.crashed.begin(), crashes.crashed.end()),
                          crashes.crashed.end());
    for (const int i : crashes.crashed) ++robots[i].contacts;
    if (sc.crash_stuck_s > 0) {
      // A contact is a crash only once the robot has pushed into it for stuck_s:
      // it could not steer out (as a Pioneer stalled in Stage stays stalled). A
      // robot that commands no motion is not stalled, whoever touches it: one
      // that waits, or is docked, does not crash when another drives into it.
      crashes.crashed.clear();
      for (std::size_t i = 0; i < robots.size(); ++i) {
        auto& r = robots[i];
        const bool pushing = target_speed_mps[i] != 0.0 || target_turn_radps[i] != 0.0;
        if (stopped(r) || r.stalled_until_s > t || !pushing) {
          r.contact_s = 0;
          continue;
        }
        r.contact_s = touching(static_cast<int>(i)) ? r.contact_s + sc.timing.tick_s : 0.0;
        if (r.contact_s >= sc.crash_stuck_s - 1e-9) crashes.crashed.push_back(static_cast<int>(i));
      }
    }
    for (const int i : crashes.crashed) {
      auto& r = robots[i];
      if (r.crashed || r.stalled_until_s > t) continue;
      r.contact_s = 0;
      ++r.crashes;
      events.push_back({t, i, EventKind::crash, true});
      if (sc.crash_policy == CrashPolicy::disable) {
        r.crashed = true;
        halt(i);
      } else {
        r.stalled_until_s = t + sc.crash_stall_s;
        commanded_speed_mps[i] = commanded_turn_radps[i] = 0;
        target_speed_mps[i] = target_turn_radps[i] = 0;
      }
    }
    crashes.crashed.clear();
  }

  // Stops a robot for good; it stays where it is as an obstacle.
  void halt(int i) {
    commanded_speed_mps[i] = commanded_turn_radps[i] = 0;
    target_speed_mps[i] = target_turn_radps[i] = 0;
    bodies[i]->SetLinearVelocity(b2Vec2(0, 0));
    bodies[i]->SetAngularVelocity(0);
    bodies[i]->SetType(b2_staticBody);
    if (robots[i].docked) robots[i].docked = false, docked_at[i] = -1;
  }

  std::vector<Vec2> before;  // positions before the tick's physics (kept to reuse)

  void step(std::span<const Action> actions, std::vector<Event>& events) {
    const double t = time_s() + sc.timing.tick_s;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      auto& r = robots[i];
      r.last_gripper = AttemptOutcome::none;
      r.last_dock = AttemptOutcome::none;
      if (stopped(r)) continue;
      const Action& a = actions[i];
      r.beacon_on = a.beacon_on;
      gripper(static_cast<int>(i), a.gripper, events, t);
      dock(static_cast<int>(i), a, events, t);
      set_targets(static_cast<int>(i), a);
    }
    before.resize(robots.size());
    for (std::size_t i = 0; i < robots.size(); ++i) before[i] = {robots[i].x_m, robots[i].y_m};
    physics(true);
    ++ticks;
    handle_crashes(events, t);
    refresh_robots();
    // Batteries: drain with time and distance, charge while docked.
    const auto& bat = sc.battery;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      auto& r = robots[i];
      const double moved = length(Vec2{r.x_m, r.y_m} - before[i]);
      r.distance_m += moved;
      if (r.battery_empty) continue;
      double delta = -bat.idle_drain_w * sc.timing.tick_s - bat.motion_drain_j_per_m * moved;
      if (r.docked) delta += bat.charge_w * sc.timing.tick_s;
      r.battery_j = std::clamp(r.battery_j + delta, 0.0, bat.capacity_j);
      r.battery_fraction = r.battery_j / bat.capacity_j;
      if (r.battery_j <= 0) {
        r.battery_empty = true;
        r.beacon_on = false;
        events.push_back({t, static_cast<int>(i), EventKind::battery_empty, true});
        if (bodies[i]->GetType() == b2_dynamicBody) halt(static_cast<int>(i));
      }
    }
  }
};

World::World(std::shared_ptr<const Scenario> scenario, int robots, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(std::move(scenario), robots, seed)) {}
World::~World() = default;

const Scenario& World::scenario() const noexcept {
  return impl_->sc;
}
int World::robot_count() const noexcept {
  return static_cast<int>(impl_->robots.size());
}
double World::time_s() const noexcept {
  return impl_->time_s();
}
const RobotState& World::robot(int index) const {
  return impl_->robots.at(index);
}
int World::collected() const noexcept {
  return impl_->collected;
}

std::vector<std::array<double, 2>> World::free_rubbish() const {
  std::vector<std::array<double, 2>> out;
  for (const auto& p : impl_->pieces)
    if (p.state == PieceState::free) out.push_back({p.position.x, p.position.y});
  return out;
}

void World::place_robot(int index, double x_m, double y_m, double theta_rad) {
  b2Body* body = impl_->bodies.at(index);
  body->SetTransform(b2Vec2(static_cast<float>(x_m), static_cast<float>(y_m)),
                     static_cast<float>(theta_rad));
  body->SetLinearVelocity(b2Vec2(0, 0));
  body->SetAngularVelocity(0);
  impl_->commanded_speed_mps[index] = impl_->commanded_turn_radps[index] = 0;
  impl_->refresh_robots();
}

void World::set_rubbish(const std::vector<std::array<double, 2>>& points) {
  auto& im = *impl_;
  im.pieces.clear();
  im.carried.assign(im.robots.size(), -1);
  for (auto& r : im.robots) r.carrying = false;
  im.free_pieces.clear();
  for (const auto& p : points) im.add_piece({p[0], p[1]});
}

void World::set_battery(int index, double battery_j) {
  impl_->robots.at(index).battery_j = battery_j;
  impl_->robots.at(index).battery_fraction = battery_j / impl_->sc.battery.capacity_j;
}

controller::Perception World::sense(int index) const {
  return impl_->sense(index);
}

void World::step(std::span<const controller::Action> actions, std::vector<Event>& events) {
  if (actions.size() != impl_->robots.size())
    throw std::invalid_argument("World::step: one action per robot");
  impl_->step(actions, events);
}

double World::physics_wall_s() const noexcept {
  return impl_->physics_wall_s;
}

void World::step_physics_only() {
  impl_->physics(true);
  ++impl_->ticks;
  impl_->refresh_robots();
}

nlohmann::json World::world_json() const {
  const auto& sc = impl_->sc;
  auto points = [](const std::vector<Vec2>& vs) {
    auto a = nlohmann::json::array();
    for (const auto v : vs) a.push_back({v.x, v.y});
    return a;
  };
  auto obstacles = nlohmann::json::array();
  for (const auto& o : sc.obstacles) {
    if (o.kind == Shape::Kind::circle)
      obstacles.push_back(
          {{"shape", "circle"}, {"center_m", {o.center.x, o.center.y}}, {"radius_m", o.radius_m}});
    else
      obstacles.push_back({{"shape", "polygon"}, {"vertices_m", points(o.vertices)}});
  }
  auto bins = nlohmann::json::array();
  for (const auto& b : sc.bins) {
    auto walls = nlohmann::json::array();
    for (const auto& w : b.walls) walls.push_back(points(w.vertices));
    bins.push_back({{"center_m", {b.center.x, b.center.y}},
                    {"size_m", b.size_m},
                    {"zone_min_m", {b.zone_min.x, b.zone_min.y}},
                    {"zone_max_m", {b.zone_max.x, b.zone_max.y}},
                    {"walls_m", walls}});
  }
  auto chargers = nlohmann::json::array();
  for (const auto& c : sc.chargers)
    chargers.push_back({{"center_m", {c.center.x, c.center.y}}, {"radius_m", c.radius_m}});
  return {{"scenario", sc.name},
          {"arena", {{"width_m", sc.arena_width_m}, {"height_m", sc.arena_height_m}}},
          {"obstacles", obstacles},
          {"bin", bins.empty() ? nlohmann::json() : bins[0]},
          {"bins", bins},
          {"chargers", chargers},
          {"rubbish", points(impl_->initial_rubbish)},
          {"robots", robot_count()},
          {"robot_size_m", {sc.robot.length_m, sc.robot.width_m}}};
}

}  // namespace endoswarm::sim
