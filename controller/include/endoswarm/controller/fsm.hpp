// The baseline the paper did not compare against: a plain finite-state-machine
// forager with the same sensors (Perception) and body (Action) as the
// neural-endocrine controller, and the same fixed-action-pattern reach, trigger
// distances, success probabilities, timeouts, approach and yield, look-around
// times and battery thresholds (read from the same Params), so that only the
// coordination differs. No glands, no networks, no positions or map.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <random>
#include <string_view>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/interface.hpp"

namespace endoswarm::controller {

struct Params;

enum class FsmState : std::uint8_t {
  search,            // wander, avoiding obstacles with the sonars
  approach_rubbish,  // steer to the nearest rubbish in sight
  grasp,             // gripper closed, waiting for the body's outcome
  look_around,       // carrying, bin and beacons out of view: turn in place to find one
  go_to_bin,         // carrying: steer to the bin, else to a lit beacon, else wander
  drop,              // gripper opened at the bin, waiting for the outcome
  seek_charger,      // battery low: steer to a charger in sight, else wander
  dock,              // dock requested, waiting for the outcome
  charge,            // docked until the battery is full
};
inline constexpr std::size_t fsm_state_count = 9;
std::string_view fsm_state_name(FsmState state) noexcept;

class FsmController final : public RobotController {
 public:
  /// Uses params' wander (speed, turn, look-around), approach, faps and recharge
  /// thresholds; `seed` drives the wander and look-around turns and the attempt
  /// success draws.
  FsmController(std::shared_ptr<const Params> params, BodyLimits limits, std::uint64_t seed);

  Action tick(const Perception& perception) override;
  const Snapshot& snapshot() const noexcept override { return snapshot_; }
  FsmState state() const noexcept { return state_; }

 private:
  void enter(FsmState next);
  // Steering towards `target`: beyond `final_m` at cruise speed with avoidance
  // of echoes well short of the target and of robots in view; within it the
  // patterns' approach, still turning from echoes well short of the target, and
  // waiting (no motion) for a robot in view nearer the target.
  // Fractions of the maximum wheel speed.
  void steer_to(const Blob& target, double final_m, const Perception& p, double& left,
                double& right);
  void wander(const Perception& p, double& left, double& right);
  // Sonar avoidance of echoes nearer than `ignore_beyond_m` (and, with
  // `robots`, of robots in view as echoes): adds its turn and brake to
  // (forward, turn); false when nothing is near.
  bool avoid(const Perception& p, double ignore_beyond_m, bool robots, double& forward,
             double& turn);

  std::shared_ptr<const Params> params_;
  BodyLimits limits_;
  std::mt19937_64 rng_;
  Snapshot snapshot_;
  FsmState state_ = FsmState::search;
  double state_s_ = 0.0;   // seconds in the current state
  double unseen_s_ = 0.0;  // seconds the current target has been out of sight
  double ignore_s_ = 0.0;  // after giving up on a target: seconds to wander before the next
  double blind_s_ = 0.0;    // seconds carrying with neither the bin nor a beacon in view
  double wander_turn_ = 0.0;
  double look_sign_ = 1.0;   // direction of the current look-around turn
  double avoid_sign_ = 1.0;  // direction of the current avoidance turn (kept while it lasts)
  bool avoiding_ = false;
  std::array<double, 2> held_echo_{};  // held nearness of the left and right echo
};

}  // namespace endoswarm::controller
