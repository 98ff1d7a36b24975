// Taxis input encodings, target responses, wander and the approach movement.
#include "endoswarm/controller/behaviours.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "endoswarm/controller/glands.hpp"

namespace endoswarm::controller {
namespace {

void encode_target(const Blob& target, double range_m, std::span<double> inputs) noexcept {
  inputs[0] = std::sin(target.bearing_rad);
  inputs[1] = std::cos(target.bearing_rad);
  inputs[2] = std::clamp(target.distance_m / range_m, 0.0, 1.0);
}

// Turn command (positive = left) steering towards a bearing given as sin, cos.
double steer_towards(double sin_b, double cos_b) noexcept {
  const double bearing = std::atan2(sin_b, cos_b);
  return std::clamp(1.5 * bearing / std::numbers::pi, -0.5, 0.5);
}

}  // namespace

bool taxis_inputs(Taxis taxis, const Perception& p, double range_m,
                  std::span<double> inputs) noexcept {
  return taxis_inputs(taxis, p, nearest_blobs(p), range_m, inputs);
}

bool taxis_inputs(Taxis taxis, const Perception& p, const NearestBlobs& nearest, double range_m,
                  std::span<double> inputs) noexcept {
  const Blob* target = nullptr;
  switch (taxis) {
    case Taxis::obstacle_avoid: {
      const double left = nearness(p.sonar_left_m, range_m);
      const double right = nearness(p.sonar_right_m, range_m);
      if (left <= 0.0 && right <= 0.0) return false;
      inputs[0] = left;
      inputs[1] = right;
      return true;
    }
    case Taxis::separation:
    case Taxis::cohesion:
      target = nearest[BlobKind::robot];
      break;
    case Taxis::seek_rubbish:
      target = nearest[BlobKind::rubbish];
      break;
    case Taxis::seek_power:
      target = nearest[BlobKind::charger];
      break;
    case Taxis::seek_bin:
      target = nearest[BlobKind::bin];
      if (!target) target = nearest[BlobKind::beacon];
      break;
  }
  if (!target) return false;
  encode_target(*target, range_m, inputs);
  return true;
}

WheelFractions target_response(Taxis taxis, std::span<const double> x) noexcept {
  switch (taxis) {
    case Taxis::obstacle_avoid: {
      // Turn away from the nearer echo and brake the nearer it is, but do not
      // drive backwards (no sonar looks behind); a small bias to the right breaks
      // the tie of a wall straight ahead.
      const double nearest = std::max(x[0], x[1]);
      const double turn = std::clamp(1.5 * (x[1] - x[0]) - 0.4 * nearest, -1.0, 1.0);
      const double forward = -0.45 * nearest;
      return {forward - turn, forward + turn};
    }
    case Taxis::separation: {
      // Retreat from the neighbour: the nearer, the faster.
      const double urgency = 1.0 - x[2];
      const double turn = -0.8 * x[0];
      const double forward = -0.6 * x[1];
      return {urgency * (forward - turn), urgency * (forward + turn)};
    }
    case Taxis::cohesion:
    case Taxis::seek_rubbish:
    case Taxis::seek_power:
    case Taxis::seek_bin: {
      // Attraction: cohesion fades to 0 at contact (x[2] = 0); the seek taxes
      // keep a floor and grow with distance ("the further away, the stronger").
      const double strength = taxis == Taxis::cohesion ? x[2] : 0.4 + 0.6 * x[2];
      const double turn = steer_towards(x[0], x[1]);
      const double forward = 0.5 * std::max(0.0, x[1]);
      return {strength * (forward - turn), strength * (forward + turn)};
    }
  }
  return {};
}

WheelFractions wander(const WanderParams& w, double total_concentration, double& turn,
                      std::mt19937_64& rng) noexcept {
  turn += w.turn_jitter_fraction * (2.0 * uniform01(rng) - 1.0);
  turn = std::clamp(turn, -w.turn_max_fraction, w.turn_max_fraction);
  const double damping = 1.0 / (1.0 + w.hormone_damping * std::max(0.0, total_concentration));
  return {damping * (w.forward_fraction - turn), damping * (w.forward_fraction + turn)};
}

WheelFractions approach(const ApproachParams& a, double bearing_rad, double distance_m,
                        double nearest_sonar_m) noexcept {
  const double turn = std::clamp(a.turn_gain * bearing_rad, -a.speed_fraction, a.speed_fraction);
  const double slow = std::clamp(distance_m / a.slow_m, 0.2, 1.0);
  const double facing = std::max(0.0, std::cos(bearing_rad));
  const double clearance =
      a.stop_sonar_m > 0.0
          ? std::clamp((nearest_sonar_m - a.stop_sonar_m) / a.stop_sonar_m, 0.0, 1.0)
          : 1.0;
  const double forward = a.speed_fraction * slow * facing * facing * clearance;
  return {forward - turn, forward + turn};
}

bool robot_nearer_target(const Perception& p, const Blob& target, double yield_m) noexcept {
  if (yield_m <= 0.0) return false;
  const double tx = target.distance_m * std::cos(target.bearing_rad);
  const double ty = target.distance_m * std::sin(target.bearing_rad);
  for (std::size_t b = 0; b < p.blob_count; ++b) {
    const Blob& other = p.blobs[b];
    if (other.kind != BlobKind::robot || other.distance_m > yield_m) continue;
    const double ox = other.distance_m * std::cos(other.bearing_rad);
    const double oy = other.distance_m * std::sin(other.bearing_rad);
    if (std::hypot(tx - ox, ty - oy) < target.distance_m) return true;
  }
  return false;
}

}  // namespace endoswarm::controller
