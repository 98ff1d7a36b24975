// Plane geometry on doubles for scenario validation, rubbish placement and the
// camera: convex polygons (counter-clockwise) and circles. Box2D-free.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace endoswarm::sim {

struct Vec2 {
  double x = 0.0, y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec2 operator*(double s, Vec2 a) {
  return {s * a.x, s * a.y};
}
inline double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
inline double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
inline double length(Vec2 a) {
  return std::sqrt(dot(a, a));
}

/// A static shape: a convex polygon (vertices counter-clockwise) or a circle.
struct Shape {
  enum class Kind { polygon, circle };
  Kind kind = Kind::polygon;
  std::vector<Vec2> vertices;
  Vec2 center;
  double radius_m = 0.0;
};

/// Signed area; positive when the vertices run counter-clockwise.
inline double signed_area(const std::vector<Vec2>& v) {
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) twice += cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * twice;
}

/// Whether a polygon is strictly convex (every turn the same way, none straight).
inline bool is_strictly_convex(const std::vector<Vec2>& v) {
  if (v.size() < 3) return false;
  int sign = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % v.size()], c = v[(i + 2) % v.size()];
    const double turn = cross(b - a, c - b);
    if (std::abs(turn) < 1e-9) return false;
    const int s = turn > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  // A convex polygon turns once in total; a star turns more than once.
  double winding = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2 a = v[i], b = v[(i + 1) % v.size()], c = v[(i + 2) % v.size()];
    winding += std::atan2(cross(b - a, c - b), dot(b - a, c - b));
  }
  return std::abs(std::abs(winding) - 2.0 * M_PI) < 1e-6;
}

/// A rectangle centred at `c`, `w` by `h` metres, rotated by `angle_rad`.
inline std::vector<Vec2> rectangle(Vec2 c, double w, double h, double angle_rad = 0.0) {
  const double cs = std::cos(angle_rad), sn = std::sin(angle_rad);
  std::vector<Vec2> out;
  for (const Vec2 corner :
       {Vec2{-w / 2, -h / 2}, Vec2{w / 2, -h / 2}, Vec2{w / 2, h / 2}, Vec2{-w / 2, h / 2}})
    out.push_back({c.x + cs * corner.x - sn * corner.y, c.y + sn * corner.x + cs * corner.y});
  return out;
}

inline double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return length(p - (a + t * ab));
}

/// Whether `p` lies inside (or on) a counter-clockwise convex polygon.
inline bool inside_convex(Vec2 p, const std::vector<Vec2>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (cross(v[(i + 1) % v.size()] - v[i], p - v[i]) < 0) return false;
  return true;
}

/// Distance from `p` to a shape; 0 when `p` is inside it.
inline double distance_to_shape(Vec2 p, const Shape& s) {
  if (s.kind == Shape::Kind::circle) return std::max(0.0, length(p - s.center) - s.radius_m);
  if (inside_convex(p, s.vertices)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.vertices.size(); ++i)
    best = std::min(best,
                    distance_to_segment(p, s.vertices[i], s.vertices[(i + 1) % s.vertices.size()]));
  return best;
}

/// Separating-axis test of two convex polygons (touching counts as overlap).
inline bool polygons_overlap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (const auto* poly : {&a, &b}) {
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Vec2 e = (*poly)[(i + 1) % poly->size()] - (*poly)[i];
      const Vec2 axis{-e.y, e.x};
      double a_min = 1e300, a_max = -1e300, b_min = 1e300, b_max = -1e300;
      for (const Vec2 v : a)
        a_min = std::min(a_min, dot(v, axis)), a_max = std::max(a_max, dot(v, axis));
      for (const Vec2 v : b)
        b_min = std::min(b_min, dot(v, axis)), b_max = std::max(b_max, dot(v, axis));
      if (a_max < b_min || b_max < a_min) return false;
    }
  }
  return true;
}

/// Whether two shapes overlap, or come closer than `margin_m`.
inline bool shapes_overlap(const Shape& a, const Shape& b, double margin_m = 0.0) {
  using K = Shape::Kind;
  if (a.kind == K::circle && b.kind == K::circle)
    return length(a.center - b.center) < a.radius_m + b.radius_m + margin_m;
  if (a.kind == K::circle) return distance_to_shape(a.center, b) < a.radius_m + margin_m;
  if (b.kind == K::circle) return distance_to_shape(b.center, a) < b.radius_m + margin_m;
  if (polygons_overlap(a.vertices, b.vertices)) return true;
  if (margin_m <= 0) return false;
  for (const Vec2 v : a.vertices)
    if (distance_to_shape(v, b) < margin_m) return true;
  for (const Vec2 v : b.vertices)
    if (distance_to_shape(v, a) < margin_m) return true;
  return false;
}

/// Cyrus-Beck clipping of the segment a + t (b - a), 0 <= t <= 1, against a convex
/// counter-clockwise polygon: the part inside is t in [enter, exit], empty when
/// enter > exit. `entered` says that the segment crosses an edge inwards at
/// `enter` (so a lies strictly outside the polygon).
struct Clip {
  double enter = 0.0, exit = 1.0;
  bool entered = false;
  bool empty() const { return enter > exit; }
};
inline Clip clip_segment(Vec2 a, Vec2 b, std::span<const Vec2> polygon) {
  Clip c;
  const Vec2 d = b - a;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 v = polygon[i], e = polygon[(i + 1) % n] - v;
    const Vec2 outward{e.y, -e.x};
    const double num = dot(outward, a - v), den = dot(outward, d);
    if (den == 0) {
      if (num > 0) return {1.0, 0.0, false};  // parallel to the edge, outside it
      continue;
    }
    const double t = -num / den;
    if (den < 0 && t > c.enter)
      c.enter = t, c.entered = true;
    else if (den > 0)
      c.exit = std::min(c.exit, t);
    if (c.empty()) return c;
  }
  return c;
}

/// Where the ray from a towards b first enters a shape from outside, as a
/// fraction of a-b in [0, 1]; -1 when it does not (a ray starting inside a
/// shape does not see it). The semantics of Box2D's b2Shape::RayCast: polygons
/// without their skin; a ray starting on a circle and heading in hits at 0.
inline double ray_entry(Vec2 a, Vec2 b, std::span<const Vec2> polygon) {
  const Clip c = clip_segment(a, b, polygon);
  return c.entered && !c.empty() ? c.enter : -1.0;
}
inline double ray_entry(Vec2 a, Vec2 b, const Shape& s) {
  const Vec2 d = b - a;
  if (s.kind == Shape::Kind::circle) {
    const Vec2 from_center = a - s.center;
    const double outside = dot(from_center, from_center) - s.radius_m * s.radius_m;
    const double along = dot(from_center, d), dd = dot(d, d);
    const double sigma = along * along - dd * outside;
    if (sigma < 0 || dd <= 0) return -1.0;
    const double t = -(along + std::sqrt(sigma));
    return t >= 0 && t <= dd ? t / dd : -1.0;
  }
  return ray_entry(a, b, std::span<const Vec2>(s.vertices));
}

/// Axis-aligned bounds of a shape: {min, max}.
inline std::pair<Vec2, Vec2> bounds(const Shape& s) {
  if (s.kind == Shape::Kind::circle)
    return {{s.center.x - s.radius_m, s.center.y - s.radius_m},
            {s.center.x + s.radius_m, s.center.y + s.radius_m}};
  Vec2 lo{1e300, 1e300}, hi{-1e300, -1e300};
  for (const Vec2 v : s.vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  return {lo, hi};
}

/// The narrowest extent of a shape (a convex polygon's minimum width, taken
/// perpendicular to its edges; a circle's diameter): "smaller than a robot?".
inline double min_width(const Shape& s) {
  if (s.kind == Shape::Kind::circle) return 2 * s.radius_m;
  double best = 1e300;
  for (std::size_t i = 0; i < s.vertices.size(); ++i) {
    const Vec2 e = s.vertices[(i + 1) % s.vertices.size()] - s.vertices[i];
    const double len = length(e);
    if (len <= 0) continue;
    const Vec2 n{-e.y / len, e.x / len};
    double lo = 1e300, hi = -1e300;
    for (const Vec2 v : s.vertices) lo = std::min(lo, dot(v, n)), hi = std::max(hi, dot(v, n));
    best = std::min(best, hi - lo);
  }
  return best;
}

}  // namespace endoswarm::sim
