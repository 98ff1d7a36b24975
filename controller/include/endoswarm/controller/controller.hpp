// The neural-endocrine controller of one robot: glands and hormones (eqs. 1-3,
// 6), one hormone-modulated network per taxis (eqs. 4-5), wander, the signal-bin
// reflex and the three fixed action patterns, coordinated as in section 3.2.2.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <string_view>
#include <vector>

#include "endoswarm/controller/interface.hpp"

namespace endoswarm::controller {

struct Params;
struct FapParams;
struct NearestBlobs;

/// Most glands a parameter file may declare (fixed so snapshots are flat).
inline constexpr std::size_t max_glands = 8;

/// The eleven behaviours of section 3.1.
enum class Behaviour : std::uint8_t {
  wander,
  signal_bin,
  obstacle_avoid,
  separation,
  cohesion,
  seek_rubbish,
  seek_power,
  seek_bin,
  pickup_rubbish,
  drop_rubbish,
  recharge,
};
inline constexpr std::size_t behaviour_count = 11;
/// A behaviour's position in per-behaviour arrays (Snapshot::behaviour_output, ...).
constexpr std::size_t index_of(Behaviour behaviour) noexcept {
  return static_cast<std::size_t>(behaviour);
}
std::string_view behaviour_name(Behaviour behaviour) noexcept;

/// The fixed action patterns, or none when the summed networks drive.
enum class Fap : std::uint8_t { none, pickup, drop, recharge };
/// "pickup", "drop", "recharge", or "networks" for Fap::none (trace column).
std::string_view fap_name(Fap fap) noexcept;

/// One behaviour's suggested wheel speeds, metres per second.
struct MotorOutput {
  double left_mps = 0.0;
  double right_mps = 0.0;
};

/// Read-only state after a tick: flat and trivially copyable.
struct Snapshot {
  std::size_t gland_count = 0;
  /// a_g(t) and c_g(t) for each gland, in parameter-file order.
  std::array<double, max_glands> activation{};
  std::array<double, max_glands> concentration{};
  /// Each behaviour's motor output this tick (zero for those that did not act).
  std::array<MotorOutput, behaviour_count> behaviour_output{};
  Fap active_fap = Fap::none;
  /// The fixed action pattern that ended on this tick, if any, and whether it
  /// succeeded: the simulator turns this into pickup/drop/recharge events.
  Fap ended_fap = Fap::none;
  bool ended_success = false;
  bool beacon_on = false;
};

/// What the simulator drives: one robot's controller, perception in, action out
/// (the neural-endocrine Controller, or the FsmController baseline of fsm.hpp).
class RobotController {
 public:
  virtual ~RobotController() = default;
  /// One control tick. Allocates nothing.
  virtual Action tick(const Perception& perception) = 0;
  /// The state after the last tick (traces, frames, metrics).
  virtual const Snapshot& snapshot() const noexcept = 0;
};

class Controller final : public RobotController {
 public:
  /// `seed` drives this robot's own random draws (wander, attempt success).
  Controller(std::shared_ptr<const Params> params, BodyLimits limits, std::uint64_t seed);

  /// One control tick: perception in, action out. Allocates nothing.
  Action tick(const Perception& perception) override;

  const Snapshot& snapshot() const noexcept override { return snapshot_; }
  const Params& params() const noexcept { return *params_; }

 private:
  // Phase of the active fixed action pattern.
  enum class FapPhase : std::uint8_t { approach, awaiting_outcome, charging };

  // Each takes the perception's nearest blob of every kind, found once per tick.
  void update_glands(const Perception& perception, const NearestBlobs& nearest);
  void start_fap_if_stimulated(const Perception& perception, const NearestBlobs& nearest);
  // Runs the active pattern; returns false when it ended this tick.
  bool step_fap(const Perception& perception, const NearestBlobs& nearest, Action& action,
                MotorOutput& motor);
  void end_fap(bool success);
  // The parameters of the running pattern (fap_ != none).
  const FapParams& active_fap_params() const noexcept;
  // The restless and look-around turn: a random direction, for `seconds`
  // (varied: 0.5 to 1.5 times it, drawn after the direction).
  void start_turn_in_place(double seconds, bool varied);
  void start_look_around();
  MotorOutput run_networks(const Perception& perception, const NearestBlobs& nearest);

  std::shared_ptr<const Params> params_;
  BodyLimits limits_;
  Snapshot snapshot_;
  std::mt19937_64 rng_;
  // Preallocated network inputs, outputs and Eigen scratch (sized once).
  std::vector<double> scratch_;
  std::array<double, max_glands> concentration_{};
  double wander_turn_ = 0.0;
  // Seconds the robot has stood still, and the direction of its restless spin.
  double still_s_ = 0.0;
  double restless_sign_ = 1.0;
  // Seconds left of the restless turn now under way (0 = none).
  double restless_left_s_ = 0.0;
  // That turn is the look-around after a pickup (it ends once the bin is seen).
  bool looking_around_ = false;
  // Seconds carrying with the bin out of view since the last look-around.
  double blind_carry_s_ = 0.0;
  // Held sonar nearness of obstacle avoid (TaxisParams::echo_hold).
  std::array<double, 2> held_echo_{};
  double seconds_since_pickup_ = 0.0;
  Fap fap_ = Fap::none;
  FapPhase fap_phase_ = FapPhase::approach;
  double fap_elapsed_s_ = 0.0;
  // Seconds left before each pattern (pickup, drop, recharge) may start again.
  std::array<double, 4> refractory_s_{};
  // Last seen bearing and distance of the pattern's target (used while it is out of sight).
  double fap_bearing_rad_ = 0.0;
  double fap_distance_m_ = 0.0;
};

}  // namespace endoswarm::controller
