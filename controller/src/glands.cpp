// Gland stimulation, hormone decay and the activation function of every gland.
#include "endoswarm/controller/glands.hpp"

#include <algorithm>
#include <cmath>

namespace endoswarm::controller {

double gland_stimulation(const GlandParams& gland, double activation,
                         double previous_concentration) noexcept {
  if (gland.stimulation == Stimulation::eq1) return gland.alpha * activation;
  return gland.alpha * activation / (1.0 + previous_concentration);
}

double next_concentration(const GlandParams& gland, double concentration,
                          double activation) noexcept {
  const double next =
      gland.beta * concentration + gland_stimulation(gland, activation, concentration);
  if (!(next > 0.0)) return 0.0;  // also catches NaN
  return next;
}

double eq6_steady_state(double alpha, double beta, double activation) noexcept {
  // c = beta c + alpha a / (1 + c)  <=>  c^2 + c - k = 0 with k = alpha a / (1 - beta).
  const double k = alpha * activation / (1.0 - beta);
  return (-1.0 + std::sqrt(1.0 + 4.0 * k)) / 2.0;
}

const Blob* nearest_blob(const Perception& perception, BlobKind kind) noexcept {
  const Blob* best = nullptr;
  const std::size_t count = std::min(perception.blob_count, max_blobs);
  for (std::size_t i = 0; i < count; ++i) {
    const Blob& b = perception.blobs[i];
    if (b.kind == kind && (!best || b.distance_m < best->distance_m)) best = &b;
  }
  return best;
}

NearestBlobs nearest_blobs(const Perception& perception) noexcept {
  NearestBlobs nearest;
  const std::size_t count = std::min(perception.blob_count, max_blobs);
  for (std::size_t i = 0; i < count; ++i) {
    const Blob& b = perception.blobs[i];
    const auto k = static_cast<std::size_t>(b.kind);
    if (k >= nearest.of.size()) continue;
    if (!nearest.of[k] || b.distance_m < nearest.of[k]->distance_m) nearest.of[k] = &b;
  }
  return nearest;
}

double nearness(double distance_m, double range_m) noexcept {
  return std::clamp(1.0 - distance_m / range_m, 0.0, 1.0);
}

double gland_activation(const ActivationSettings& s, const Perception& p,
                        const InternalState& state) noexcept {
  return gland_activation(s, p, nearest_blobs(p), state);
}

double gland_activation(const ActivationSettings& s, const Perception& p,
                        const NearestBlobs& nearest, const InternalState& state) noexcept {
  switch (s.function) {
    case ActivationFunction::sonar_proximity:
      // The closer echo sets the urgency: obstacles are dangerous at either sonar.
      return nearness(std::min(p.sonar_left_m, p.sonar_right_m), s.range_m);
    case ActivationFunction::robot_proximity: {
      const Blob* robot = nearest[BlobKind::robot];
      return robot ? nearness(robot->distance_m, s.range_m) : 0.0;
    }
    case ActivationFunction::sociability: {
      // A weak pull to neighbours in sight; a strong one when carrying and a
      // neighbour signals the bin (flocking towards it).
      const bool robot_seen = nearest[BlobKind::robot] != nullptr;
      const bool beacon_seen = nearest[BlobKind::beacon] != nullptr;
      double a = robot_seen ? s.baseline : 0.0;
      if (p.carrying && beacon_seen) a += s.beacon;
      return std::clamp(a, 0.0, 1.0);
    }
    case ActivationFunction::hunger: {
      // Only an empty gripper and rubbish in sight stimulate; the urge grows
      // from the baseline to 1 as time since the last pickup passes.
      if (p.carrying || !nearest[BlobKind::rubbish]) return 0.0;
      const double ramp = std::min(1.0, state.seconds_since_pickup / s.ramp_s);
      return s.baseline + (1.0 - s.baseline) * ramp;
    }
    case ActivationFunction::energy: {
      // Need = how far the battery is below the threshold, felt while a charger is in sight.
      if (!nearest[BlobKind::charger] || p.docked) return 0.0;
      if (p.battery_fraction >= s.below_fraction) return 0.0;
      return std::clamp(0.5 + 0.5 * (s.below_fraction - p.battery_fraction) / s.below_fraction, 0.0,
                        1.0);
    }
    case ActivationFunction::delivery:
      // Carrying, with the bin in sight (full) or only a lit beacon (partial).
      if (!p.carrying) return 0.0;
      if (nearest[BlobKind::bin]) return 1.0;
      return nearest[BlobKind::beacon] ? s.beacon : 0.0;
  }
  return 0.0;
}

}  // namespace endoswarm::controller
