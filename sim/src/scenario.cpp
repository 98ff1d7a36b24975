// Scenario loading and validation: every problem with its JSON pointer path.
#include "endoswarm/sim/scenario.hpp"

#include <cmath>
#include <mutex>
#include <numbers>

#include "endoswarm/core/embedded.hpp"
#include "endoswarm/core/json_reader.hpp"
#include "scenario_model.hpp"

ENDOSWARM_DECLARE_EMBEDDED(endoswarm::sim::data)

namespace endoswarm::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
constexpr double huge_m = 1e5;

std::string at(const std::string& path, std::size_t i) {
  return path + "/" + std::to_string(i);
}

// A point [x, y] in metres.
std::optional<Vec2> point(JsonReader& r, const nlohmann::json& value, const std::string& path) {
  const auto xy = r.pair(value, path);
  if (!xy) return std::nullopt;
  return Vec2{(*xy)[0], (*xy)[1]};
}

std::optional<Vec2> point(JsonReader& r, const nlohmann::json& parent, const std::string& path,
                          std::string_view key) {
  if (!parent.is_object() || !parent.contains(key)) return std::nullopt;
  return point(r, parent.at(std::string(key)), path + "/" + std::string(key));
}

// One obstacle: a rectangle, a convex polygon or a circle.
std::optional<Shape> read_obstacle(JsonReader& r, const nlohmann::json& o, const std::string& p,
                                   double robot_width_m) {
  if (!o.is_object() || !o.contains("shape") || !o["shape"].is_string()) {
    r.fail(p + "/shape", "must be \"rectangle\", \"polygon\" or \"circle\"");
    return std::nullopt;
  }
  const auto kind = o["shape"].get<std::string>();
  Shape s;
  if (kind == "rectangle") {
    r.object(o, p, {"shape", "center_m", "size_m", "angle_deg"}, {"center_m", "size_m"});
    const auto c = point(r, o, p, "center_m");
    const auto size = point(r, o, p, "size_m");
    const auto angle = o.contains("angle_deg") ? r.number(o, p, "angle_deg", -360, 360)
                                               : std::optional<double>(0.0);
    if (size && (size->x <= 0 || size->y <= 0)) r.fail(p + "/size_m", "sizes must be positive");
    if (!c || !size || !angle || size->x <= 0 || size->y <= 0) return std::nullopt;
    s.vertices = rectangle(*c, size->x, size->y, *angle * deg);
  } else if (kind == "polygon") {
    r.object(o, p, {"shape", "vertices_m"}, {"vertices_m"});
    const auto* vs = r.array(o, p, "vertices_m");
    if (!vs) return std::nullopt;
    if (vs->size() < 3 || vs->size() > 8) {
      r.fail(p + "/vertices_m",
             "a polygon has 3 to 8 vertices (got " + std::to_string(vs->size()) + ")");
      return std::nullopt;
    }
    bool ok = true;
    for (std::size_t i = 0; i < vs->size(); ++i) {
      const auto v = point(r, (*vs)[i], at(p + "/vertices_m", i));
      if (v) s.vertices.push_back(*v);
      ok = ok && v;
    }
    if (!ok) return std::nullopt;
    if (signed_area(s.vertices) < 0) std::reverse(s.vertices.begin(), s.vertices.end());
    if (std::abs(signed_area(s.vertices)) < 0.01) {
      r.fail(p + "/vertices_m", "the polygon is degenerate (area below 0.01 m^2)");
      return std::nullopt;
    }
    if (!is_strictly_convex(s.vertices)) {
      r.fail(p + "/vertices_m", "the polygon must be convex (split concave obstacles)");
      return std::nullopt;
    }
  } else if (kind == "circle") {
    r.object(o, p, {"shape", "center_m", "radius_m"}, {"center_m", "radius_m"});
    const auto c = point(r, o, p, "center_m");
    const auto radius = r.number(o, p, "radius_m", 0, huge_m, true);
    if (!c || !radius) return std::nullopt;
    s.kind = Shape::Kind::circle;
    s.center = *c;
    s.radius_m = *radius;
  } else {
    r.fail(p + "/shape", "must be \"rectangle\", \"polygon\" or \"circle\" (got \"" + kind + "\")");
    return std::nullopt;
  }
  if (min_width(s) < robot_width_m)
    r.fail(p, "is narrower than a robot (" + JsonReader::format(min_width(s)) +
                  " m): front sonars would miss it");
  return s;
}

bool inside_arena(const Shape& s, const Scenario& sc) {
  const auto [lo, hi] = bounds(s);
  return lo.x >= 0 && lo.y >= 0 && hi.x <= sc.arena_width_m && hi.y <= sc.arena_height_m;
}

// The bin: a square with walls on all four sides and an opening in one of them.
std::optional<BinSpec> read_bin(JsonReader& r, const nlohmann::json& b, const std::string& p,
                                const RobotSpec& robot) {
  if (!r.object(
          b, p,
          {"center_m", "size_m", "wall_thickness_m", "opening_side", "opening_width_m", "marker"},
          {"center_m", "size_m", "wall_thickness_m", "opening_side", "opening_width_m"}))
    return std::nullopt;
  BinSpec bin;
  const auto c = point(r, b, p, "center_m");
  const auto size = r.number(b, p, "size_m", 0, huge_m, true);
  const auto wall = r.number(b, p, "wall_thickness_m", 0, huge_m, true);
  const auto side = r.string(b, p, "opening_side");
  const auto opening = r.number(b, p, "opening_width_m", 0, huge_m, true);
  int side_index = -1;
  if (side) {
    const char* names[] = {"east", "north", "west", "south"};
    for (int i = 0; i < 4; ++i)
      if (*side == names[i]) side_index = i;
    if (side_index < 0) r.fail(p + "/opening_side", "must be east, north, west or south");
  }
  if (!c || !size || !wall || !opening || side_index < 0) return std::nullopt;
  const double inner = *size - 2 * *wall;
  if (inner <= robot.length_m) {
    r.fail(p + "/size_m", "the bin's inside must be larger than a robot");
    return std::nullopt;
  }
  if (*opening >= inner || *opening <= robot.width_m) {
    r.fail(p + "/opening_width_m", "must be wider than a robot and narrower than the bin's inside");
    return std::nullopt;
  }
  bin.center = *c;
  bin.size_m = *size;
  bin.wall_thickness_m = *wall;
  const double h = *size / 2, t = *wall;
  bin.zone_min = {c->x - h + t, c->y - h + t};
  bin.zone_max = {c->x + h - t, c->y + h - t};
  // The opening's outward normal.
  const Vec2 out{std::round(std::cos(side_index * std::numbers::pi / 2)),
                 std::round(std::sin(side_index * std::numbers::pi / 2))};
  bin.entrance = {c->x + out.x * h, c->y + out.y * h};
  bin.marker = *c;
  if (const auto marker = r.string(b, p, "marker")) {
    if (*marker == "entrance") {
      bin.marker = {c->x + out.x * h / 2, c->y + out.y * h / 2};
    } else if (*marker != "centre") {
      r.fail(p + "/marker", "must be \"centre\" or \"entrance\"");
    }
  }
  // Side i's wall runs along the direction perpendicular to its outward normal.
  for (int i = 0; i < 4; ++i) {
    const double nx = std::round(std::cos(i * std::numbers::pi / 2));
    const double ny = std::round(std::sin(i * std::numbers::pi / 2));
    const Vec2 mid{c->x + nx * (h - t / 2), c->y + ny * (h - t / 2)};
    const bool along_y = nx != 0;  // east and west walls run along y
    auto add = [&](Vec2 centre, double len) {
      if (len <= 1e-9) return;
      Shape w;
      w.vertices = along_y ? rectangle(centre, t, len) : rectangle(centre, len, t);
      bin.walls.push_back(w);
    };
    if (i != side_index) {
      add(mid, *size);
      continue;
    }
    const double piece = (*size - *opening) / 2;
    const double off = *opening / 2 + piece / 2;
    if (along_y) {
      add({mid.x, mid.y - off}, piece);
      add({mid.x, mid.y + off}, piece);
    } else {
      add({mid.x - off, mid.y}, piece);
      add({mid.x + off, mid.y}, piece);
    }
  }
  return bin;
}

void read_robot(JsonReader& r, const nlohmann::json& doc, RobotSpec& robot) {
  const std::string p = "/robot";
  if (!doc.contains("robot")) return;
  const auto& o = doc["robot"];
  const std::initializer_list<std::string_view> keys = {
      "length_m",          "width_m",           "wheel_base_m",          "max_wheel_speed_mps",
      "max_speed_mps",     "max_turn_rate_dps", "max_linear_accel_mps2", "max_angular_accel_dps2",
      "density_kg_per_m2", "gripper_reach_m",   "gripper_width_m",       "dock_margin_m"};
  if (!r.object(o, p, keys, keys)) return;
  auto set = [&](std::string_view key, double& field, double scale, double lo, double hi) {
    if (auto v = r.number(o, p, key, lo, hi, true)) field = *v * scale;
  };
  set("length_m", robot.length_m, 1, 0, 10);
  set("width_m", robot.width_m, 1, 0, 10);
  set("wheel_base_m", robot.wheel_base_m, 1, 0, 10);
  set("max_wheel_speed_mps", robot.max_wheel_speed_mps, 1, 0, 10);
  set("max_speed_mps", robot.max_speed_mps, 1, 0, 10);
  set("max_turn_rate_dps", robot.max_turn_rate_radps, deg, 0, 3600);
  set("max_linear_accel_mps2", robot.max_linear_accel_mps2, 1, 0, 1000);
  set("max_angular_accel_dps2", robot.max_angular_accel_radps2, deg, 0, 36000);
  set("density_kg_per_m2", robot.density_kg_per_m2, 1, 0, 1e6);
  set("gripper_reach_m", robot.gripper_reach_m, 1, 0, 10);
  set("gripper_width_m", robot.gripper_width_m, 1, 0, 10);
  if (auto v = r.number(o, p, "dock_margin_m", 0, 10)) robot.dock_margin_m = *v;
}

void read_sensors(JsonReader& r, const nlohmann::json& doc, Scenario& sc) {
  if (doc.contains("sonar")) {
    const auto& o = doc["sonar"];
    if (r.object(o, "/sonar", {"angles_deg", "min_range_m", "max_range_m", "lateral_offset_m"},
                 {"angles_deg", "min_range_m", "max_range_m"})) {
      if (const auto* a = r.array(o, "/sonar", "angles_deg")) {
        if (a->size() != 2) r.fail("/sonar/angles_deg", "must list two angles: left, right");
        for (std::size_t i = 0; i < a->size(); ++i)
          if (auto v = r.number_value((*a)[i], at("/sonar/angles_deg", i), -180, 180))
            sc.sonar.angles_rad.push_back(*v * deg);
      }
      const auto lo = r.number(o, "/sonar", "min_range_m", 0, 100);
      const auto hi = r.number(o, "/sonar", "max_range_m", 0, 100, true);
      if (lo) sc.sonar.min_range_m = *lo;
      if (hi) sc.sonar.max_range_m = *hi;
      if (lo && hi && *lo >= *hi) r.fail("/sonar/min_range_m", "must be below max_range_m");
      if (auto v = r.number(o, "/sonar", "lateral_offset_m", 0, sc.robot.width_m / 2))
        sc.sonar.lateral_m = *v;
    }
  }
  if (doc.contains("camera")) {
    const auto& o = doc["camera"];
    if (r.object(o, "/camera", {"fov_deg", "range_m", "max_blobs", "bin_seen_through_walls"},
                 {"fov_deg", "range_m", "max_blobs"})) {
      if (auto v = r.number(o, "/camera", "fov_deg", 0, 360, true)) sc.camera.fov_rad = *v * deg;
      if (auto v = r.number(o, "/camera", "range_m", 0, 1000, true)) sc.camera.range_m = *v;
      if (auto v = r.integer(o, "/camera", "max_blobs", 1, 24)) sc.camera.max_blobs = int(*v);
      if (auto it = o.find("bin_seen_through_walls"); it != o.end()) {
        if (it->is_boolean())
          sc.camera.bin_seen_through_walls = it->get<bool>();
        else
          r.fail("/camera/bin_seen_through_walls", "must be true or false");
      }
    }
  }
}

void read_settings(JsonReader& r, const nlohmann::json& doc, Scenario& sc) {
  if (doc.contains("battery")) {
    const auto& o = doc["battery"];
    const std::initializer_list<std::string_view> keys = {
        "capacity_j", "idle_drain_w", "motion_drain_j_per_m", "charge_w", "initial_fraction"};
    if (r.object(o, "/battery", keys, keys)) {
      if (auto v = r.number(o, "/battery", "capacity_j", 0, 1e12, true)) sc.battery.capacity_j = *v;
      if (auto v = r.number(o, "/battery", "idle_drain_w", 0, 1e9)) sc.battery.idle_drain_w = *v;
      if (auto v = r.number(o, "/battery", "motion_drain_j_per_m", 0, 1e9))
        sc.battery.motion_drain_j_per_m = *v;
      if (auto v = r.number(o, "/battery", "charge_w", 0, 1e9, true)) sc.battery.charge_w = *v;
      if (auto v = r.number(o, "/battery", "initial_fraction", 0, 1, true))
        sc.battery.initial_fraction = *v;
    }
  }
  if (doc.contains("crash")) {
    const auto& o = doc["crash"];
    if (r.object(o, "/crash", {"policy", "stall_s", "stuck_s"}, {"policy", "stall_s"})) {
      if (auto v = r.string(o, "/crash", "policy")) {
        if (*v == "disable")
          sc.crash_policy = CrashPolicy::disable;
        else if (*v == "stall_and_recover")
          sc.crash_policy = CrashPolicy::stall_and_recover;
        else
          r.fail("/crash/policy", "must be \"disable\" or \"stall_and_recover\"");
      }
      if (auto v = r.number(o, "/crash", "stall_s", 0, 86400)) sc.crash_stall_s = *v;
      if (auto v = r.number(o, "/crash", "stuck_s", 0, 60)) sc.crash_stuck_s = *v;
    }
  }
  if (doc.contains("timing")) {
    const auto& o = doc["timing"];
    const std::initializer_list<std::string_view> keys = {
        "tick_s", "substeps", "velocity_iterations", "position_iterations"};
    if (r.object(o, "/timing", keys, keys)) {
      if (auto v = r.number(o, "/timing", "tick_s", 0, 1, true)) sc.timing.tick_s = *v;
      if (auto v = r.integer(o, "/timing", "substeps", 1, 100)) sc.timing.substeps = int(*v);
      if (auto v = r.integer(o, "/timing", "velocity_iterations", 1, 100))
        sc.timing.velocity_iterations = int(*v);
      if (auto v = r.integer(o, "/timing", "position_iterations", 1, 100))
        sc.timing.position_iterations = int(*v);
    }
  }
  if (doc.contains("metrics")) {
    const auto& o = doc["metrics"];
    if (r.object(o, "/metrics", {"coverage_cell_m", "sample_interval_s", "entrance_radius_m"},
                 {"coverage_cell_m", "sample_interval_s"})) {
      if (auto v = r.number(o, "/metrics", "coverage_cell_m", 0.05, 100)) sc.coverage_cell_m = *v;
      if (auto v = r.number(o, "/metrics", "sample_interval_s", 0.01, 3600))
        sc.metrics_sample_interval_s = *v;
      if (o.contains("entrance_radius_m"))
        if (auto v = r.number(o, "/metrics", "entrance_radius_m", 0.0, 100))
          sc.entrance_radius_m = *v;
    }
  }
}

// Start areas, their lattice of free start slots, and the initial heading.
void read_start(JsonReader& r, const nlohmann::json& doc, Scenario& sc) {
  if (!doc.contains("start")) return;
  const auto& o = doc["start"];
  if (!r.object(o, "/start", {"areas", "spacing_m", "heading_deg"},
                {"areas", "spacing_m", "heading_deg"}))
    return;
  const double diagonal_m = std::hypot(sc.robot.length_m, sc.robot.width_m);
  const auto spacing = r.number(o, "/start", "spacing_m", diagonal_m, 100);
  if (o.contains("heading_deg")) {
    if (o["heading_deg"] == "random") {
      sc.start_heading_random = true;
    } else if (auto v = r.number(o, "/start", "heading_deg", -360, 360)) {
      sc.start_heading_random = false;
      sc.start_heading_rad = *v * deg;
    }
  }
  const auto* areas = r.array(o, "/start", "areas");
  if (!areas || !spacing) return;
  if (areas->empty()) r.fail("/start/areas", "must list at least one area");
  const auto solids = sc.solid_shapes();
  std::vector<std::vector<Vec2>> slots_by_area;
  std::vector<std::size_t> start_area_index;  // of each accepted area in /start/areas
  for (std::size_t i = 0; i < areas->size(); ++i) {
    const auto& a = (*areas)[i];
    const std::string p = at("/start/areas", i);
    if (!r.object(a, p, {"center_m", "size_m"}, {"center_m", "size_m"})) continue;
    const auto c = point(r, a, p, "center_m");
    const auto size = point(r, a, p, "size_m");
    if (!c || !size) continue;
    if (size->x < *spacing || size->y < *spacing) {
      r.fail(p + "/size_m", "must hold at least one robot (spacing_m on each side)");
      continue;
    }
    const Vec2 lo{c->x - size->x / 2, c->y - size->y / 2},
        hi{c->x + size->x / 2, c->y + size->y / 2};
    if (lo.x < 0 || lo.y < 0 || hi.x > sc.arena_width_m || hi.y > sc.arena_height_m) {
      r.fail(p, "lies outside the arena");
      continue;
    }
    Shape rect;
    rect.vertices = rectangle(*c, size->x, size->y);
    bool blocked = false;
    for (std::size_t k = 0; k < solids.size() && !blocked; ++k)
      blocked = shapes_overlap(rect, solids[k]);
    for (const auto& b : sc.bins) {
      Shape zone;
      zone.vertices = rectangle(b.center, b.size_m, b.size_m);
      blocked = blocked || shapes_overlap(rect, zone);
    }
    for (const auto& ch : sc.chargers) {
      Shape disc{Shape::Kind::circle, {}, ch.center, ch.radius_m};
      blocked = blocked || shapes_overlap(rect, disc);
    }
    if (blocked) {
      r.fail(p, "is not free: it overlaps an obstacle, a bin or a charger");
      continue;
    }
    // Areas that overlap would put robots of both on top of each other (their
    // lattices are not aligned); areas that only touch keep spacing_m between them.
    bool overlaps_area = false;
    for (std::size_t k = 0; k < sc.start_areas.size() && !overlaps_area; ++k) {
      const auto& [olo, ohi] = sc.start_areas[k];
      if (lo.x < ohi.x && olo.x < hi.x && lo.y < ohi.y && olo.y < hi.y) {
        r.fail(p, "overlaps start area " + std::to_string(start_area_index[k]) +
                      " (robots of the two would start on top of each other)");
        overlaps_area = true;
      }
    }
    if (overlaps_area) continue;
    sc.start_areas.push_back({lo, hi});
    start_area_index.push_back(i);
    // Lattice points, nearest the area's centre first.
    std::vector<Vec2> slots;
    const int nx = static_cast<int>(std::floor(size->x / *spacing));
    const int ny = static_cast<int>(std::floor(size->y / *spacing));
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        slots.push_back({lo.x + (x + 0.5) * (size->x / nx), lo.y + (y + 0.5) * (size->y / ny)});
    std::stable_sort(slots.begin(), slots.end(),
                     [&](Vec2 a1, Vec2 b1) { return length(a1 - *c) < length(b1 - *c); });
    slots_by_area.push_back(std::move(slots));
  }
  // Robots fill the areas in turn so that a swarm spreads over all of them.
  for (std::size_t k = 0;; ++k) {
    bool any = false;
    for (const auto& slots : slots_by_area)
      if (k < slots.size()) sc.start_slots.push_back(slots[k]), any = true;
    if (!any) break;
  }
}

// Overlaps between bins, chargers and obstacles, and objects outside the arena.
void check_layout(JsonReader& r, Scenario& sc) {
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i)
    if (!inside_arena(sc.obstacles[i], sc)) r.fail(at("/obstacles", i), "lies outside the arena");
  for (std::size_t i = 0; i < sc.bins.size(); ++i) {
    Shape outer;
    outer.vertices = rectangle(sc.bins[i].center, sc.bins[i].size_m, sc.bins[i].size_m);
    if (!inside_arena(outer, sc)) r.fail(at("/bins", i), "lies outside the arena");
    for (std::size_t k = 0; k < sc.obstacles.size(); ++k)
      if (shapes_overlap(outer, sc.obstacles[k]))
        r.fail(at("/bins", i), "overlaps obstacle " + std::to_string(k));
    for (std::size_t k = 0; k < i; ++k) {
      Shape other;
      other.vertices = rectangle(sc.bins[k].center, sc.bins[k].size_m, sc.bins[k].size_m);
      if (shapes_overlap(outer, other)) r.fail(at("/bins", i), "overlaps bin " + std::to_string(k));
    }
  }
  for (std::size_t i = 0; i < sc.chargers.size(); ++i) {
    const auto& ch = sc.chargers[i];
    Shape disc{Shape::Kind::circle, {}, ch.center, ch.radius_m};
    if (!inside_arena(disc, sc)) r.fail(at("/chargers", i), "lies outside the arena");
    for (std::size_t k = 0; k < sc.obstacles.size(); ++k)
      if (shapes_overlap(disc, sc.obstacles[k]))
        r.fail(at("/chargers", i), "overlaps obstacle " + std::to_string(k));
    for (std::size_t k = 0; k < sc.bins.size(); ++k) {
      Shape outer;
      outer.vertices = rectangle(sc.bins[k].center, sc.bins[k].size_m, sc.bins[k].size_m);
      if (shapes_overlap(disc, outer))
        r.fail(at("/chargers", i), "overlaps bin " + std::to_string(k));
    }
    for (std::size_t k = 0; k < i; ++k)
      if (length(ch.center - sc.chargers[k].center) < ch.radius_m + sc.chargers[k].radius_m)
        r.fail(at("/chargers", i), "overlaps charger " + std::to_string(k));
  }
}

// Free floor for rubbish: cells of 0.25 m whose centre is a valid rubbish spot.
void check_rubbish_room(JsonReader& r, const Scenario& sc) {
  const double cell = std::max(0.25, std::sqrt(sc.arena_width_m * sc.arena_height_m / 4e5));
  long free_cells = 0;
  for (double y = cell / 2; y < sc.arena_height_m; y += cell)
    for (double x = cell / 2; x < sc.arena_width_m; x += cell)
      free_cells += sc.rubbish_spot_free({x, y});
  const double free_area_m2 = free_cells * cell * cell;
  const double needed_m2 = sc.rubbish_count * std::pow(2 * sc.rubbish_clearance_m, 2);
  if (needed_m2 > free_area_m2 / 4)
    r.fail("/rubbish/count", "is too large for the free floor (" +
                                 JsonReader::format(free_area_m2) + " m^2 free for " +
                                 std::to_string(sc.rubbish_count) + " pieces)");
}

}  // namespace

std::shared_ptr<const Scenario> load_scenario(const nlohmann::json& doc) {
  JsonReader r;
  auto sc = std::make_shared<Scenario>();
  sc->document = doc;
  const std::initializer_list<std::string_view> keys = {
      "name",  "description", "arena",  "obstacles", "bins",  "chargers", "rubbish", "start",
      "robot", "sonar",       "camera", "battery",   "crash", "timing",   "metrics"};
  const std::initializer_list<std::string_view> required = {
      "name",  "arena", "obstacles", "bins",    "chargers", "rubbish", "start",
      "robot", "sonar", "camera",    "battery", "crash",    "timing",  "metrics"};
  if (!r.object(doc, "", keys, required)) throw ValidationError("scenario", r.problems);
  if (auto name = r.string(doc, "", "name")) {
    sc->name = *name;
    if (name->empty()) r.fail("/name", "must not be empty");
  }
  if (doc.contains("description") && !doc["description"].is_string())
    r.fail("/description", "must be a string");
  if (doc.contains("arena") &&
      r.object(doc["arena"], "/arena", {"width_m", "height_m", "wall_thickness_m"},
               {"width_m", "height_m", "wall_thickness_m"})) {
    if (auto v = r.number(doc["arena"], "/arena", "width_m", 0, 10000, true))
      sc->arena_width_m = *v;
    if (auto v = r.number(doc["arena"], "/arena", "height_m", 0, 10000, true))
      sc->arena_height_m = *v;
    if (auto v = r.number(doc["arena"], "/arena", "wall_thickness_m", 0, 100, true))
      sc->wall_thickness_m = *v;
  }
  read_robot(r, doc, sc->robot);
  read_sensors(r, doc, *sc);
  read_settings(r, doc, *sc);
  if (const auto* obstacles = r.array(doc, "", "obstacles"))
    for (std::size_t i = 0; i < obstacles->size(); ++i)
      if (auto s = read_obstacle(r, (*obstacles)[i], at("/obstacles", i), sc->robot.width_m))
        sc->obstacles.push_back(*s);
  if (const auto* bins = r.array(doc, "", "bins")) {
    if (bins->empty()) r.fail("/bins", "must list at least one bin");
    for (std::size_t i = 0; i < bins->size(); ++i)
      if (auto b = read_bin(r, (*bins)[i], at("/bins", i), sc->robot)) sc->bins.push_back(*b);
  }
  if (const auto* chargers = r.array(doc, "", "chargers")) {
    for (std::size_t i = 0; i < chargers->size(); ++i) {
      const auto& c = (*chargers)[i];
      const std::string p = at("/chargers", i);
      if (!r.object(c, p, {"center_m", "radius_m"}, {"center_m", "radius_m"})) continue;
      const auto centre = point(r, c, p, "center_m");
      const auto radius = r.number(c, p, "radius_m", 0, 100, true);
      if (centre && radius) sc->chargers.push_back({*centre, *radius});
    }
  }
  if (doc.contains("rubbish") &&
      r.object(doc["rubbish"], "/rubbish", {"count", "clearance_m"}, {"count", "clearance_m"})) {
    if (auto v = r.integer(doc["rubbish"], "/rubbish", "count", 0, 1000000))
      sc->rubbish_count = int(*v);
    if (auto v = r.number(doc["rubbish"], "/rubbish", "clearance_m", 0, 100))
      sc->rubbish_clearance_m = *v;
  }
  if (r.problems.empty()) check_layout(r, *sc);
  if (r.problems.empty()) {
    sc->solid.build(sc->solid_shapes(), sc->arena_width_m, sc->arena_height_m, 2.0);
    read_start(r, doc, *sc);
  }
  if (r.problems.empty()) check_rubbish_room(r, *sc);
  if (!r.problems.empty()) throw ValidationError("scenario", r.problems);
  return sc;
}

std::vector<std::string> builtin_scenario_names() {
  std::vector<std::string> names;
  for (const auto& f : data::embedded_files()) {
    std::string n(f.name);
    if (n.size() > 5 && n.ends_with(".json")) names.push_back(n.substr(0, n.size() - 5));
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::shared_ptr<const Scenario> find_builtin_scenario(std::string_view name) {
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::shared_ptr<const Scenario>>> cache;
  std::lock_guard lock(mutex);
  for (const auto& [n, s] : cache)
    if (n == name) return s;
  const auto text = find_embedded(data::embedded_files(), std::string(name) + ".json");
  if (!text) return nullptr;
  auto s = load_scenario(nlohmann::json::parse(*text));
  cache.emplace_back(std::string(name), s);
  return s;
}

const std::string& scenario_name(const Scenario& scenario) {
  return scenario.name;
}

const nlohmann::json& scenario_document(const Scenario& scenario) {
  return scenario.document;
}

}  // namespace endoswarm::sim
