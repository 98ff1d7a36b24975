// The behaviours that are not networks, and what the networks see: taxis input
// encodings, the target responses networks are trained towards, wander and the
// approach movement of the fixed action patterns. Motor values here are
// fractions of the body's maximum wheel speed.
#pragma once

#include <cstdint>
#include <random>
#include <span>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/glands.hpp"
#include "endoswarm/controller/interface.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {

/// Wheel commands as fractions of the maximum wheel speed.
struct WheelFractions {
  double left = 0.0;
  double right = 0.0;
};

/// Fills the taxis network's inputs from the perception; false (inputs
/// untouched) when its stimulus is absent, so the network does not act.
///   obstacle_avoid: nearness of the left and right sonar echo over range_m.
///   others: sin and cos of the target's bearing and its distance / range_m
///   (clamped to 1). Targets: separation/cohesion the nearest robot; seek_rubbish
///   rubbish; seek_power a charger; seek_bin the bin, else the nearest lit beacon.
bool taxis_inputs(Taxis taxis, const Perception& perception, double range_m,
                  std::span<double> inputs) noexcept;
/// taxis_inputs with the perception's nearest blobs already found.
bool taxis_inputs(Taxis taxis, const Perception& perception, const NearestBlobs& nearest,
                  double range_m, std::span<double> inputs) noexcept;

/// The response each network is trained to give at full hormone (c = 1).
WheelFractions target_response(Taxis taxis, std::span<const double> inputs) noexcept;

/// A uniform double in [0, 1) from 53 random bits (fully specified).
inline double uniform01(std::mt19937_64& rng) noexcept {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Wander: forward drive plus a random-walk turn, both scaled by
/// 1 / (1 + k * total hormone). `turn` is the walk's state (updated).
WheelFractions wander(const WanderParams& params, double total_concentration, double& turn,
                      std::mt19937_64& rng) noexcept;

/// Fixed-action-pattern approach: turn towards the target's bearing, slowing as
/// it gets near; faces the target before driving when it is far off to the
/// side; stops driving forward when the nearer sonar echo is within stop_sonar_m.
WheelFractions approach(const ApproachParams& params, double bearing_rad, double distance_m,
                        double nearest_sonar_m) noexcept;

/// Whether a robot in view within yield_m is nearer `target` than this robot
/// is (so this one waits rather than push past it); false when yield_m <= 0.
bool robot_nearer_target(const Perception& perception, const Blob& target,
                         double yield_m) noexcept;

}  // namespace endoswarm::controller
