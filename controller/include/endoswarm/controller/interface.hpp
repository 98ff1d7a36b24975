// The boundary between a robot's body (the simulator) and its neural-endocrine
// controller: plain, fixed-size value types, so that a tick allocates nothing and
// a snapshot is cheap to copy into a trace or a live frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace endoswarm::controller {

/// What a camera blob is.
enum class BlobKind : std::uint8_t { rubbish, bin, charger, robot, beacon };

/// One thing the camera sees.
struct Blob {
  BlobKind kind = BlobKind::rubbish;
  /// Bearing of the blob's centre relative to the robot's heading, radians;
  /// positive is to the robot's left (counter-clockwise), in [-pi, pi].
  double bearing_rad = 0.0;
  /// Distance from the robot's centre to the blob's centre, metres.
  double distance_m = 0.0;
};

/// Result of the last gripper or docking attempt as the body experienced it.
enum class AttemptOutcome : std::uint8_t { none, succeeded, failed };

/// Gripper command for this tick.
enum class GripperCommand : std::uint8_t { hold, close, open };

/// Most blobs a camera reports per tick; the simulator keeps the nearest.
inline constexpr std::size_t max_blobs = 24;

/// Everything a controller may know of the world in one control tick.
struct Perception {
  /// Ranges of the left and right front sonars, metres; equal to sonar_max_m when
  /// nothing is in range.
  double sonar_left_m = 5.0;
  double sonar_right_m = 5.0;
  /// Maximum sonar range, metres.
  double sonar_max_m = 5.0;
  /// Camera blobs, nearest first; only the first blob_count entries are valid.
  std::array<Blob, max_blobs> blobs{};
  std::size_t blob_count = 0;
  /// Battery charge as a fraction of capacity, [0, 1].
  double battery_fraction = 1.0;
  /// Whether the gripper holds a piece of rubbish.
  bool carrying = false;
  /// Whether the robot is docked at a charging station (charging).
  bool docked = false;
  /// Outcome of the gripper command issued on the previous tick (pickup or drop).
  AttemptOutcome last_gripper = AttemptOutcome::none;
  /// Outcome of the dock request issued on the previous tick.
  AttemptOutcome last_dock = AttemptOutcome::none;
};

/// What the controller asks the body to do this tick.
struct Action {
  /// Wheel surface speeds, metres per second, within the body's limits.
  double left_wheel_mps = 0.0;
  double right_wheel_mps = 0.0;
  GripperCommand gripper = GripperCommand::hold;
  /// Ask to dock at a charging station the robot is touching (recharge pattern).
  bool dock = false;
  /// Ask to leave the station (end of a recharge).
  bool undock = false;
  bool beacon_on = false;
};

/// Physical limits of the body the controller drives (from the scenario).
struct BodyLimits {
  /// Maximum wheel surface speed, metres per second.
  double max_wheel_speed_mps = 0.5;
  /// Distance between the two wheels, metres.
  double wheel_base_m = 0.33;
  /// Control tick length, seconds.
  double tick_s = 0.1;
};

}  // namespace endoswarm::controller
