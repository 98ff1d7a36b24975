// The sensors (sensors.hpp): sonar rays and camera blobs against the
// occluder and robot grids.
#include "sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <utility>
#include <vector>

namespace endoswarm::sim {
namespace {

using controller::BlobKind;
using controller::Perception;

// Whether segment a-b meets a shape: Cyrus-Beck clipping against a convex
// (counter-clockwise) polygon, or the segment's distance to a circle's centre.
bool segment_hits(Vec2 a, Vec2 b, const Shape& s) {
  if (s.kind == Shape::Kind::circle) return distance_to_segment(s.center, a, b) <= s.radius_m;
  return !clip_segment(a, b, s.vertices).empty();
}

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

struct Candidate {
  double distance_m;
  double bearing_rad;  // only when bearing_known (else computed if it is reported)
  BlobKind kind;
  int index;  // bin index for bins (its walls do not hide it), else the object's index
  Vec2 target;
  bool bearing_known;
};

// Whether the segment from `from` to the candidate crosses an occluder among `nearby`.
bool occluded(const WorldState& state, Vec2 from, const Candidate& c,
              const std::vector<int>& nearby) {
  const Scenario& sc = state.sc;
  const auto& occluders = state.occluders;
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

}  // namespace

double sonar_range_m(const WorldState& state, int i, double angle_rad, double lateral_m) {
  const Scenario& sc = state.sc;
  const auto& robots = state.robots;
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
  state.occluder_grid.for_each_near_segment(origin, end, 0.0, [&](int id) {
    const auto& o = state.occluders[id];
    if (!apart(o.lo, o.hi)) hit(ray_entry(origin, end, o.shape));
  });
  // Robots are in the grid by their centres: a box the ray meets before its
  // nearest hit so far has its centre within half a diagonal (reach) of that part.
  const double reach = std::hypot(sc.robot.length_m, sc.robot.width_m) / 2 + 1e-6;
  const Vec2 d = end - origin;
  state.robot_grid.for_each_near_segment(origin, end, reach, [&](int id) {
    if (id == i) return;
    const Vec2 c = Vec2{robots[id].x_m, robots[id].y_m} - origin;
    const double along = dot(c, d);
    if (along < -reach * max || along > (nearest * max + reach) * max ||
        std::abs(cross(d, c)) > reach * max)
      return;
    hit(ray_entry(origin, end, std::span<const Vec2>(state.robot_boxes[id])));
  });
  return std::clamp(nearest * max, sc.sonar.min_range_m, max);
}

void camera_blobs(const WorldState& state, int i, Perception& p) {
  const Scenario& sc = state.sc;
  const auto& robots = state.robots;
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
  state.free_pieces.for_each_in_kept(view_lo, view_hi, near_view(state.free_pieces), [&](int id) {
    consider(BlobKind::rubbish, id, state.pieces[id].position);
  });
  state.robot_grid.for_each_in_kept(view_lo, view_hi, near_view(state.robot_grid), [&](int id) {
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
  if (seen_stamp.size() < state.occluders.size()) seen_stamp.assign(state.occluders.size(), 0);
  ++stamp;
  state.occluder_grid.for_each_in_kept(
      view_lo, view_hi, near_view(state.occluder_grid), [&](int id) {
        if (seen_stamp[id] != stamp && !state.occluders[id].arena_wall)
          seen_stamp[id] = stamp, nearby.push_back(id);
      });
  const std::size_t limit = std::min<std::size_t>(sc.camera.max_blobs, controller::max_blobs);
  for (const auto& c : candidates) {
    if (p.blob_count == limit) break;
    if (occluded(state, eye, c, nearby)) continue;
    const double bearing = c.bearing_known ? c.bearing_rad : bearing_of(c.target - eye);
    p.blobs[p.blob_count++] = {c.kind, bearing, c.distance_m};
  }
}

Perception sense(const WorldState& state, int i) {
  const Scenario& sc = state.sc;
  const auto& r = state.robots[i];
  Perception p;
  p.sonar_max_m = sc.sonar.max_range_m;
  p.sonar_left_m = sonar_range_m(state, i, sc.sonar.angles_rad[0], sc.sonar.lateral_m);
  p.sonar_right_m = sonar_range_m(state, i, sc.sonar.angles_rad[1], -sc.sonar.lateral_m);
  p.battery_fraction = r.battery_fraction;
  p.carrying = r.carrying;
  p.docked = r.docked;
  p.last_gripper = r.last_gripper;
  p.last_dock = r.last_dock;
  camera_blobs(state, i, p);
  return p;
}

}  // namespace endoswarm::sim
